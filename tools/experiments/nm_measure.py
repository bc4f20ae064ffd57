#!/usr/bin/env python3
"""Measure the image codec against the normal-map peers, per image, in one run.

usage: nm_measure.py BENCH_EXE[,BENCH_EXE...] NM_LIB_DIR WORK_DIR [bench key=value ...] [IMAGE.png|IMAGE.exr ...]

NM_LIB_DIR holds nm.py (the acceptance check's generated images and peer measures); WORK_DIR gets
the images and raw files. Needs numpy, imagecodecs and OpenEXR (a venv). Prints one table row per
image and bound: our bits per pixel, the peer's, the ratio, the max error, and speeds.
Further images (e.g. uvc-datagen normal-map output) are measured the same way: PNGs as 8-bit tangent
maps, EXRs as half world-space passes (channels N.x N.y N.z, else R G B; background where |n| <= 1e-3).
Several bench builds (comma-separated) are measured row after row in the same run, against the
same peer figures: a before/after comparison on a noisy machine.
"""
import json
import os
import subprocess
import sys
import time

import numpy as np


def best_time(f, repeat=3, clock=time.process_time):
    """Median time of f: process CPU time (all threads) by default, steadier than wall time on a shared machine."""
    t = []
    for _ in range(repeat):
        t0 = clock()
        f()
        t.append(clock() - t0)
    return sorted(t)[len(t) // 2]


def main():
    exes, lib, work = sys.argv[1].split(","), sys.argv[2], sys.argv[3]
    extra_keys = [a for a in sys.argv[4:] if "=" in a]
    extra_images = [a for a in sys.argv[4:] if "=" not in a]
    sys.path.insert(0, lib)
    import imagecodecs
    import nm

    os.makedirs(work, exist_ok=True)
    paths = nm.make_images(work)
    for p in extra_images:
        paths[os.path.splitext(os.path.basename(p))[0]] = p
    images = []
    for name, path in paths.items():
        if path.endswith(".png"):
            n, valid = nm.reference(path)
        else:
            a, names, _ = nm.read_exr(path)
            chans = ("N.x", "N.y", "N.z") if "N.x" in names else ("R", "G", "B")
            src = a[..., [names.index(c) for c in chans]]
            valid = np.linalg.norm(src, axis=-1) > 1e-3
            n = nm.normalize(src)
        h, w = n.shape[:2]
        raw = {"w": w, "h": h, "xyz": os.path.join(work, name + ".f32")}
        if path.endswith(".png"):
            rgb = nm.read_png(path)[..., :3]
            np.ascontiguousarray(rgb.astype("<u2")).tofile(os.path.join(work, name + ".u16"))
            raw.update(type="u8", ints=os.path.join(work, name + ".u16"),
                       lossless=nm.source_lossless_bits_per_pixel(path))
            n.astype("<f4").tofile(raw["xyz"])
        else:
            np.where(valid[..., None], src, 0).astype("<f4").tofile(raw["xyz"])
            valid.astype(np.uint8).tofile(os.path.join(work, name + ".mask"))
            raw.update(type="f16", mask=os.path.join(work, name + ".mask"), lossless=None)
        images.append((name, n, raw))

    print("| image | bound deg | build | ours b/px | peer | peer b/px | ratio | declared max deg | measured max deg | "
          "enc Mpx/CPU-s | dec Mpx/CPU-s | dec Mpx/s 2 threads | oct12 JXL-7 enc Mpx/CPU-s | oct8 PNG dec Mpx/CPU-s | "
          "oct8 PNG dec Mpx/s | source lossless b/px |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, n, raw in images:
        px = raw["w"] * raw["h"]
        o8 = np.ascontiguousarray(nm.oct_codes(n, 8))
        o12 = np.ascontiguousarray(nm.oct_codes(n, 12))
        png8 = imagecodecs.png_encode(o8, level=9)
        jxl12 = imagecodecs.jpegxl_encode(o12, lossless=True, effort=7, bitspersample=12)
        jxl_enc = px / best_time(lambda: imagecodecs.jpegxl_encode(o12, lossless=True, effort=7, bitspersample=12), 1) / 1e6
        png_dec = px / best_time(lambda: imagecodecs.png_decode(png8), 9) / 1e6
        png_dec_wall = px / best_time(lambda: imagecodecs.png_decode(png8), 9, time.perf_counter) / 1e6
        peers = {0.94: ("oct8 PNG-9", len(png8) * 8 / px), 0.06: ("oct12 JXL-7", len(jxl12) * 8 / px)}
        bounds = [0.94, 0.5, 0.06] if raw["type"] == "u8" else [0.94, 0.06]
        for e in bounds + (["lossless"] if raw["type"] == "u8" else []):
            for exe in exes:
                cmd = [exe, str(raw["w"]), str(raw["h"]), raw["xyz"], str(e if e != "lossless" else 0.5), raw["type"]]
                if "mask" in raw: cmd.append("mask=" + raw["mask"])
                if "ints" in raw: cmd.append("ints=" + raw["ints"])
                if e == "lossless": cmd.append("lossless=1")
                cmd += ["repeat=5"] + extra_keys
                res = subprocess.run(cmd, capture_output=True, text=True)
                if res.returncode not in (0, 3):
                    print(f"| {name} | {e} | {os.path.basename(exe)} | FAILED: {res.stderr.strip()} |")
                    continue
                r = json.loads(res.stdout)
                # Decoding on two threads, wall time (the median of 5), right after the one-thread run.
                res2 = subprocess.run(cmd + ["threads=2"], capture_output=True, text=True)
                dec2 = json.loads(res2.stdout)["decode_mpx_s"] if res2.returncode in (0, 3) else float("nan")
                pname, pbpp = peers[0.94 if e in (0.94, 0.5) else 0.06]
                src = f"{raw['lossless']:.3f}" if raw["lossless"] else "-"
                flag = "" if res.returncode == 0 else " (CHECK FAILED)"
                print(f"| {name} | {e} | {os.path.basename(exe)} | {r['bpp']:.3f} | {pname} | {pbpp:.3f} | {r['bpp'] / pbpp:.3f} | "
                      f"{r['declared_max_deg']:.4f} | {r['measured_max_deg']:.4f}{flag} | {r['encode_cpu_mpx_s']:.1f} | "
                      f"{r['decode_cpu_mpx_s']:.1f} | {dec2:.1f} | {jxl_enc:.2f} | {png_dec:.1f} | {png_dec_wall:.1f} | {src} |")
                sys.stdout.flush()


if __name__ == "__main__":
    main()
