"""What uvcodec costs on top of libuvc: encode and decode of the same vectors timed through the
module and as the same C calls, with the same allocations, timed in C++ inside the extension
(uvcodec._core._time_encode / _time_decode). Runs alternate, medians are reported.

    python python/bench/overhead.py --count 1000000 --runs 51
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
    ap.add_argument("--runs", type=int, default=51, help="timed runs of each; the median is reported")
    ap.add_argument("--threads", type=int, default=1, help="OpenMP threads of each call (default 1; 0: all)")
    ap.add_argument("--max-error", type=float, default=None, help="the order-free codec at this bound (degrees) instead of oct16")
    a = ap.parse_args()
    v = np.random.default_rng(1).standard_normal((a.count, 3))
    v = (v / np.linalg.norm(v, axis=1, keepdims=True)).astype(np.float32)
    options = uvcodec._encode_options(a.max_error, "oct", 16, None, True, False, None, False, a.threads)
    data = uvcodec.encode(v, max_error=a.max_error, threads=a.threads)
    buf = np.frombuffer(data, np.uint8)

    def timed(f):
        t0 = time.perf_counter()
        f()
        return time.perf_counter() - t0

    py_enc, c_enc, py_dec, c_dec = [], [], [], []
    for _ in range(a.runs):
        py_enc.append(timed(lambda: uvcodec.encode(v, max_error=a.max_error, threads=a.threads)))
        c_enc += _core._time_encode(v, options, 1)
        py_dec.append(timed(lambda: uvcodec.decode(data, threads=a.threads)))
        c_dec += _core._time_decode(buf, a.threads, 1)
    codec = f"order-free {a.max_error} deg" if a.max_error else "oct16"
    print(f"{a.count} vectors, {codec}, {a.threads or 'all'} thread(s), medians of {a.runs} alternating runs")
    for name, py, c in (("encode", py_enc, c_enc), ("decode", py_dec, c_dec)):
        mp, mc = statistics.median(py), statistics.median(c)
        print(f"{name}: median python {mp * 1e3:.3f} ms, C {mc * 1e3:.3f} ms, ratio {mp / mc:.4f} (overhead {100 * (mp / mc - 1):+.2f}%); "
              f"fastest python {min(py) * 1e3:.3f} ms, C {min(c) * 1e3:.3f} ms, ratio {min(py) / min(c):.4f}")


if __name__ == "__main__":
    main()
