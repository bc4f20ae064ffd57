#!/usr/bin/env python3
"""Before/after decode speed: runs two builds of uvc_image_speed alternately and prints the median
of each figure over the rounds (a ratio measured in one run on a shared machine).

usage: image_speed_ab.py BEFORE_EXE AFTER_EXE ROUNDS [uvc_image_speed args ...]
Checks that both builds write the same files and decode them to the same values (hashes)."""
import json
import statistics
import subprocess
import sys

before, after, rounds, args = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]
rows = {}  # (image, bound) -> exe -> [row]
for r in range(rounds):
    for exe in (before, after) if r % 2 == 0 else (after, before):
        out = subprocess.run([exe] + args, check=True, capture_output=True, text=True).stdout
        for line in out.splitlines():
            d = json.loads(line)
            rows.setdefault((d["image"], d["bound"]), {}).setdefault(exe, []).append(d)
keys = ["uvc1_cpu", "uvc1_wall", "uvc2_cpu", "uvc2_wall", "png_cpu", "png_raw_cpu"]
print("| image | bound | b/px | uvc 1 thread Mpx/CPU-s before -> after | 2 threads Mpx/CPU-s | 2 threads Mpx/s (wall) "
      "| libpng + oct Mpx/CPU-s | libpng alone Mpx/CPU-s | after: libpng+oct / uvc 1 thread | same bytes |")
print("|---|---|---|---|---|---|---|---|---|---|")
for (image, bound), by in rows.items():
    b, a = by[before], by[after]
    med = lambda rs, k: statistics.median(x.get(k, 0) for x in rs)
    same = all(x["file"] == b[0]["file"] and x["decoded"] == b[0]["decoded"] and x["same_bytes_2_7"] for x in a + b)
    png = statistics.median([x["png_cpu"] for x in a + b])
    raw = statistics.median([x.get("png_raw_cpu", 0) for x in a + b])
    print(f"| {image} | {bound} | {b[0]['bpp']:.3f} | {med(b, 'uvc1_cpu'):.1f} -> {med(a, 'uvc1_cpu'):.1f} "
          f"| {med(b, 'uvc2_cpu'):.1f} -> {med(a, 'uvc2_cpu'):.1f} | {med(b, 'uvc2_wall'):.1f} -> {med(a, 'uvc2_wall'):.1f} "
          f"| {png:.1f} | {raw:.1f} | {png / med(a, 'uvc1_cpu'):.2f} | {'yes' if same else 'NO'} |")
