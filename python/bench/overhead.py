"""What uvcodec costs on top of libuvc, for encode and decode of the same vectors, two ways:

* inside each call: the time of the whole Python call against the time its libuvc calls took
  within it (measured in C++ around them, uvcodec._core._c_seconds), so that the machine's noise
  hits both sides of each pair alike;
* against a C++ caller: the same C calls with the same allocations timed in C++
  (uvcodec._core._time_encode / _time_decode), runs alternating with the Python calls.

Medians of --runs runs. Usage: python python/bench/overhead.py --count 1000000 --runs 51
"""
import argparse
import statistics
import time

import numpy as np

import uvcodec
from uvcodec import _core


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--count", type=int, default=1_000_000, help="vectors (default 10^6)")
    ap.add_argument("--runs", type=int, default=51, help="timed runs of each; medians are reported")
    ap.add_argument("--threads", type=int, default=1, help="OpenMP threads of each call (default 1; 0: all)")
    ap.add_argument("--max-error", type=float, default=None, help="the order-free codec at this bound (degrees) instead of oct16")
    a = ap.parse_args()
    v = np.random.default_rng(1).standard_normal((a.count, 3))
    v = (v / np.linalg.norm(v, axis=1, keepdims=True)).astype(np.float32)
    options = uvcodec._encode_options(a.max_error, "oct", 16, None, True, False, None, False, a.threads)
    data = uvcodec.encode(v, max_error=a.max_error, threads=a.threads)
    buf = np.frombuffer(data, np.uint8)
    calls = {
        "encode": (lambda: uvcodec.encode(v, max_error=a.max_error, threads=a.threads), lambda: _core._time_encode(v, options, 1)),
        "decode": (lambda: uvcodec.decode(data, threads=a.threads), lambda: _core._time_decode(buf, a.threads, 1)),
    }
    codec = f"order-free {a.max_error} deg" if a.max_error else "oct16"
    print(f"{a.count} vectors, {codec}, {a.threads or 'all'} thread(s), medians of {a.runs} runs")
    for name, (python_call, cpp_call) in calls.items():
        whole, inner, cpp = [], [], []
        for _ in range(a.runs):
            _core._c_seconds()
            t0 = time.perf_counter()
            python_call()
            whole.append(time.perf_counter() - t0)
            inner.append(_core._c_seconds())
            cpp += cpp_call()
        own = statistics.median(w - i for w, i in zip(whole, inner))
        mi, mc, mw = statistics.median(inner), statistics.median(cpp), statistics.median(whole)
        print(f"{name}: the Python call {mw * 1e3:.3f} ms, its libuvc calls {mi * 1e3:.3f} ms, the module's own time "
              f"{own * 1e3:.3f} ms = {100 * own / mi:.2f}% of them; the same C calls from C++ {mc * 1e3:.3f} ms "
              f"(Python / C++ {mw / mc:.4f})")


if __name__ == "__main__":
    main()
