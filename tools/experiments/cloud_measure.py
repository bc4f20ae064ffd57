#!/usr/bin/env python3
"""docs/cloud-codec.md's table: the cloud codec (uvc_cloud_bench) against Draco's sequential coder on the
acceptance check's generated surfel scan (../shared/acceptance/lib/pc.py), and positions against zstd / xz.

    cloud_measure.py BENCH PC_LIB_DIR WORK_DIR [--threads N]

Needs numpy and plyfile (pc.py's), draco_encoder / draco_decoder, zstd and xz on PATH.
"""
import os
import re
import subprocess
import sys
import time

bench, lib, work = sys.argv[1:4]
threads = sys.argv[sys.argv.index("--threads") + 1] if "--threads" in sys.argv else "1"
sys.path.insert(0, lib)
import numpy as np  # noqa: E402
import pc  # noqa: E402

scan, pn, pos = pc.make_files(work)
v = pc.read_ply(scan)
n = len(v["x"])
P = np.stack([v["x"], v["y"], v["z"]], 1).astype("<f4")
N = np.stack([v["nx"], v["ny"], v["nz"]], 1).astype("<f4")
fp, fn = os.path.join(work, "pos.f32"), os.path.join(work, "nrm.f32")
P.tofile(fp)
N.tofile(fn)


def user_time(cmd):
    t = os.times()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    u = os.times()
    return (u.children_user - t.children_user) + (u.children_system - t.children_system)


def bench_rows(args):
    out = subprocess.run([bench, fp, fn, "--threads", threads] + args, check=True, capture_output=True, text=True).stdout
    rows = []
    for line in out.splitlines():
        m = re.match(r"bound (\S+) (\S+)\s+normals (\S+) b/pt \(max (\S+), declared \S+\) positions (\S+) b/pt .* enc (\S+) s dec (\S+) s \(cpu (\S+) (\S+)\) (\S+)", line)
        if m:
            rows.append(m.groups())
    return rows


print(f"cloud: {n} points ({scan})")
print("| qn | Draco b/normal | Draco max | order | uvc b/normal | uvc max | ratio |")
print("|---|---|---|---|---|---|---|")
for qn in (8, 10, 12):
    dbits, derr = pc.draco_normals(work, qn)
    for b, order, nb, emax, _, _, _, _, _, ok in bench_rows([f"{derr}"]):
        print(f"| {qn} | {dbits:.2f} | {derr:.4f} | {order} | {float(nb):.3f} | {float(emax):.4f} | {float(nb) / dbits:.3f} |{'' if ok == 'ok' else ' MISMATCH'}")

# positions, lossless: against zstd -19 and xz -9e on the raw float32 arrays (input order)
raw = P.tobytes()
zs = len(subprocess.run(["zstd", "-19", "-c"], input=raw, capture_output=True, check=True).stdout)
xz = len(subprocess.run(["xz", "-9e", "-c"], input=raw, capture_output=True, check=True).stdout)
rows = bench_rows(["0.5"])
print(f"\npositions lossless (b/point): raw 96, zstd -19 {zs * 8 / n:.2f}, xz -9e {xz * 8 / n:.2f}; "
      + ", ".join(f"uvc {r[1]} {float(r[4]):.2f}" for r in rows))

# positions on Draco's qp14 grid: Draco's measured max error as the bound
for cl in ("0", "7"):
    out = os.path.join(work, f"pos14-cl{cl}.drc")
    subprocess.run(["draco_encoder", "-point_cloud", "-i", pos, "-o", out, "-cl", cl, "-qp", "14"], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    print(f"Draco -qp 14 -cl {cl}: positions {os.path.getsize(out) * 8 / n:.2f} b/point")
back = os.path.join(work, "pos14.ply")
subprocess.run(["draco_decoder", "-i", os.path.join(work, "pos14-cl0.drc"), "-o", back], check=True, stdout=subprocess.DEVNULL)
b = pc.read_ply(back)
perr = max(float(np.abs(v[c].astype(np.float64) - b[c].astype(np.float64)).max()) for c in "xyz")
rows = bench_rows(["0.5", "--position-error", repr(perr)])
print(f"uvc --position-error {perr:.6g} (Draco qp14's max): " + ", ".join(f"{r[1]} {float(r[4]):.2f} b/point" for r in rows))

# speed: Draco's encoder and decoder (whole processes, PLY parsing included) against the codec's calls
drc = os.path.join(work, "speed.drc")
te = min(user_time(["draco_encoder", "-point_cloud", "-i", pn, "-o", drc, "-cl", "0", "-qp", "14", "-qn", "10"]) for _ in range(3))
td = min(user_time(["draco_decoder", "-i", drc, "-o", os.path.join(work, "speed.ply")]) for _ in range(3))
rows = [bench_rows(["0.2346"]) for _ in range(3)]
for k, order in enumerate(("reordered", "keep")):
    enc = min(float(r[k][5]) for r in rows)
    dec = min(float(r[k][6]) for r in rows)
    cenc = min(float(r[k][7]) for r in rows)
    cdec = min(float(r[k][8]) for r in rows)
    print(f"speed {order}: uvc encode {enc:.3f} s (CPU {cenc:.3f} s), decode {dec:.3f} s (CPU {cdec:.3f} s) "
          f"({threads} thread(s), best of 3, calls only); "
          f"Draco -cl 0 -qn 10 encode {te:.3f} s, decode {td:.3f} s (CPU time of the processes, best of 3)")
