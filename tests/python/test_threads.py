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
