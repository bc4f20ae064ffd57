"""Python threads: the GIL is released while the library works, and 8 threads calling at once get what
one thread gets."""
import multiprocessing
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import uvcodec
from conftest import unit_vectors


def test_eight_threads_at_once():
    sets = [unit_vectors(100000, seed=40 + i) for i in range(8)]
    options = [dict(), dict(quantizer="sf"), dict(max_error=0.1), dict(bits=22, precise=True)] * 2
    work = [lambda i=i: (uvcodec.encode(sets[i], return_permutation=True, **options[i])) for i in range(8)]
    expected = [w() for w in work]
    barrier = threading.Barrier(8)

    def run(i):
        barrier.wait()  # all eight start together
        data, perm = work[i]()
        return data, perm, uvcodec.decode(data, threads=1 + i % 3), uvcodec.info(data), uvcodec.file_order(data, sets[i])

    with ThreadPoolExecutor(8) as pool:
        got = list(pool.map(run, range(8)))
    for (data, perm), (d, p, back, inf, order) in zip(expected, got):
        assert d == data and np.array_equal(p, perm) and np.array_equal(order, perm)
        assert np.array_equal(back, uvcodec.decode(data)) and inf == uvcodec.info(data)


def steps_during(call):
    """How many loop steps a second Python thread made while call() ran in this test's worker thread.

    The switch interval is set far beyond any call, so the interpreter never takes the GIL from a
    thread: threads trade it only where one gives it up (the counter at each sleep(0), the module
    around its C calls). A call that keeps the GIL leaves the counter no step at all, exactly."""
    count, steps = [0], []
    go, stop = threading.Event(), threading.Event()

    def counter():
        go.wait()
        while not stop.is_set():
            count[0] += 1
            time.sleep(0)  # gives the GIL up, so the worker gets it back when its call returns

    def worker():
        go.set()
        before = count[0]
        call()
        steps.append(count[0] - before)
        stop.set()

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e6)
    try:
        threads = [threading.Thread(target=counter), threading.Thread(target=worker)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    finally:
        sys.setswitchinterval(interval)
    return steps[0]


def test_the_gil_is_released_during_encode_and_decode():
    v = unit_vectors(400000, seed=49)
    data = uvcodec.encode(v, quantizer="sf", bits=22)
    assert steps_during(lambda: uvcodec.encode(v, quantizer="sf", bits=22, precise=True, threads=1)) > 0
    assert steps_during(lambda: [uvcodec.decode(data, threads=1) for _ in range(5)]) > 0
    assert steps_during(lambda: uvcodec.file_order(data, v, threads=1)) > 0


def test_the_gil_is_released_for_images_and_clouds():
    h, w = 600, 800
    y, x = np.mgrid[0:h, 0:w] / 100.0
    n = np.stack([0.3 * np.sin(7 * x), 0.3 * np.cos(5 * y), np.ones_like(x)], -1).astype(np.float32)
    img = uvcodec.encode_image(n, max_error=0.02)
    assert steps_during(lambda: uvcodec.encode_image(n, max_error=0.02, threads=1)) > 0
    assert steps_during(lambda: uvcodec.decode_image(img, threads=1)) > 0
    p = unit_vectors(50000, seed=47)
    cloud = uvcodec.encode_cloud(p, p, attributes={"red": np.zeros(len(p), np.uint8)})
    assert steps_during(lambda: uvcodec.encode_cloud(p, p, attributes={"red": np.zeros(len(p), np.uint8)}, threads=1)) > 0
    assert steps_during(lambda: uvcodec.decode_cloud(cloud, threads=1)) > 0


def test_eight_threads_encode_images_and_clouds_at_once():
    maps = [np.random.default_rng(60 + i).standard_normal((120, 160, 3)).astype(np.float32) for i in range(4)]
    clouds = [unit_vectors(30000, seed=70 + i) for i in range(4)]
    work = [lambda i=i: uvcodec.encode_image(maps[i], max_error=0.1 * (i + 1)) for i in range(4)] + \
           [lambda i=i: uvcodec.encode_cloud(clouds[i], clouds[i], max_error=0.1 * (i + 1)) for i in range(4)]
    expected = [w() for w in work]
    barrier = threading.Barrier(8)

    def run(i):
        barrier.wait()
        data = work[i]()
        return data, (uvcodec.decode_image(data) if i < 4 else uvcodec.decode_cloud(data)), uvcodec.info(data)

    with ThreadPoolExecutor(8) as pool:
        got = list(pool.map(run, range(8)))
    for i, (data, (d, back, inf)) in enumerate(zip(expected, got)):
        assert d == data and inf == uvcodec.info(data)
        ref = uvcodec.decode_image(data) if i < 4 else tuple(uvcodec.decode_cloud(data).values())
        assert all(np.array_equal(a, b) for a, b in zip(back if i < 4 else back.values(), ref))


def test_the_step_count_sees_a_call_that_keeps_the_gil():
    # The measure above can fail: sorting a list is a C call that keeps the GIL.
    items = list(np.random.default_rng(48).permutation(1_000_000).tolist())
    assert steps_during(lambda: sorted(items)) == 0


def child_calls(args):
    v, data = args
    return uvcodec.encode(v), uvcodec.decode(data), uvcodec.info(data), uvcodec.file_order(data, v)


def test_children_forked_after_threaded_calls():
    # libgomp cannot start threads in a child forked after it ran some: the module runs such a child's
    # calls on one thread instead of hanging.
    v = unit_vectors(200000, seed=50)
    data = uvcodec.encode(v, threads=2)
    uvcodec.decode(data, threads=2)
    with multiprocessing.get_context("fork").Pool(2) as pool:
        got = pool.map_async(child_calls, [(v, data)] * 2).get(timeout=120)
    for d, back, inf, order in got:
        assert d == data and np.array_equal(back, uvcodec.decode(data)) and inf == uvcodec.info(data)
        assert np.array_equal(order, uvcodec.file_order(data, v))
