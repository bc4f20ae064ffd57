"""Python threads: the GIL is released while the library works, and 8 threads calling at once get what
one thread gets."""
import multiprocessing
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


def test_the_gil_is_released_during_encode_and_decode():
    v = unit_vectors(400000, seed=49)
    data = uvcodec.encode(v, quantizer="sf", bits=22)
    for call in (lambda: uvcodec.encode(v, quantizer="sf", bits=22, precise=True, threads=1),
                 lambda: [uvcodec.decode(data, threads=1) for _ in range(5)]):
        span = []

        def worker():
            t0 = time.perf_counter()
            call()
            span.extend([t0, time.perf_counter()])

        t = threading.Thread(target=worker)
        samples = []
        t.start()
        while t.is_alive():  # this thread runs Python code: it can only while the worker does not hold the GIL
            samples.append(time.perf_counter())
        t.join()
        t0, t1 = span
        inside = np.array([s for s in samples if t0 <= s <= t1])
        gaps = np.diff(np.concatenate([[t0], inside, [t1]]))
        assert gaps.max() < 0.5 * (t1 - t0), f"the main thread stalled {gaps.max():.3f} s of a {t1 - t0:.3f} s call"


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
