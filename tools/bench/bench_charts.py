#!/usr/bin/env python3
"""Charts of a uvc bench report folder: reads bench.json and/or stability.json, writes PNGs.

    /usr/bin/python3 tools/bench/bench_charts.py REPORT_DIR [--quiet]

uvc bench runs this itself after writing its tables. Needs matplotlib (Debian: python3-matplotlib);
exits with status 3 when it is missing, so the caller can say so and keep the tables.

Sweep charts (bench.json):
  decode_speed_vs_error.png  decode throughput against mean error, 1 thread and all threads
  encode_speed_vs_error.png  the same for encoding
  rate_vs_max_error.png      bits per vector against max error
Stability charts (stability.json):
  stability_max_error.png       max error against bit depth per method, one line per set
  stability_sf_closed_form.png  spherical Fibonacci: closed-form inverse against the exact nearest point
  stability_float_mapping.png   the mapping in float against double, by depth (13 window bits)
  stability_window_bits.png     caps shrinking to zero: max error against window bits
Layout charts (images.json, clouds.json from uvc bench --images / --clouds):
  images_rate_vs_max_error.png  bits per pixel against max error, one panel per image
  clouds_rate_vs_max_error.png  bits per normal against max error, one panel per cloud
"""
import json
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
except ImportError:
    sys.stderr.write("bench_charts.py: matplotlib is not installed for %s (Debian: apt install python3-matplotlib)\n" % sys.executable)
    sys.exit(3)

QUIET = "--quiet" in sys.argv

# one look per family, the same in every chart
STYLE = {
    "uvc-oct": dict(color="#1f77b4", marker="o", label="uvc oct (windows + mapping)"),
    "uvc-sf": dict(color="#d62728", marker="s", label="uvc sf (windows + mapping)"),
    "uvc-oct-w": dict(color="#9ecae1", marker="o", label="uvc oct, other window bits"),
    "uvc-sf-w": dict(color="#fc9272", marker="s", label="uvc sf, other window bits"),
    "uvc-nomap-oct": dict(color="#1f77b4", marker="o", fill="none", label="oct per vector (no windows)"),
    "uvc-nomap-sf": dict(color="#d62728", marker="s", fill="none", label="sf per vector (no windows)"),
    "uvc-orderfree": dict(color="#ff7f0e", marker="h", label="uvc order-free, error-bounded (--max-error)"),
    "meshopt": dict(color="#2ca02c", marker="^", label="meshoptimizer oct filter"),
    "draco": dict(color="#9467bd", marker="D", label="Draco normals (octahedral)"),
    "zfp": dict(color="#8c564b", marker="v", label="zfp fixed-rate"),
    "zfp-sorted": dict(color="#c49c94", marker="v", label="zfp fixed-rate, Morton-sorted"),
    "lz4": dict(color="#7f7f7f", marker="P", label="LZ4 (lossless)"),
    "zstd": dict(color="#17becf", marker="X", label="zstd (lossless)"),
    "paper": dict(color="black", marker="*", label="paper's Table 1 (i5-6300HQ, 4 cores)"),
}


def say(*a):
    if not QUIET:
        print(*a)


def style_key(r):
    f = r["family"]
    if f == "uvc":
        return ("uvc-oct" if r["quantizer"] == "oct" else "uvc-sf") + ("-w" if "-w" in r["method"] else "")
    if f == "uvc-nomap":
        return "uvc-nomap-" + r["quantizer"]
    if f == "zfp" and "sorted" in r["method"]:
        return "zfp-sorted"
    return f


def pareto(points, better_x_smaller=True, better_y_larger=True):
    """Non-dominated points of (x, y, label) with x to minimize and y to maximize (or minimize)."""
    pts = sorted(points, key=lambda p: (p[0], -p[1] if better_y_larger else p[1]))
    front, best = [], None
    for p in pts:
        y = p[1]
        if best is None or (y > best if better_y_larger else y < best):
            front.append(p)
            best = y
    return front


def scatter_family(ax, rows, key, x, y):
    st = STYLE[key]
    xs = [x(r) for r in rows]
    ys = [y(r) for r in rows]
    face = "none" if st.get("fill") == "none" else st["color"]
    ax.scatter(xs, ys, marker=st["marker"], s=42, facecolors=face, edgecolors=st["color"], linewidths=1.2, label=st["label"], zorder=3)


def lossless_floor(rows, field):
    errs = [r[field] for r in rows if r[field] > 0]
    return (min(errs) / 10.0) if errs else 1e-6


def speed_chart(j, out, kind):
    rows = [r for r in j["rows"] if r.get("timed_count", 0) > 0]
    if not rows:
        return None
    meta = j["meta"]
    nt = meta.get("threads_nt", 1)
    floor = lossless_floor(rows, "mean_error_deg")
    fig, axes = plt.subplots(1, 2, figsize=(15, 6.8), sharey=True)
    for ax, suffix, title in ((axes[0], "1t", "one thread"), (axes[1], "nt", "all %d threads" % nt)):
        field = "%s_mvps_%s" % (kind, suffix)
        groups = {}
        for r in rows:
            groups.setdefault(style_key(r), []).append(r)
        ex = lambda r: r["mean_error_deg"] if r["mean_error_deg"] > 0 else floor
        for key in STYLE:
            if key in groups:
                scatter_family(ax, groups[key], key, ex, lambda r: r[field])
        # the paper's points: 10^7 vectors on 4 cores (an other machine: for orientation only)
        if suffix == "nt":
            pp = [p for p in j.get("paper", []) if p.get("%s_mvps" % kind)]
            ax.scatter([p["mean_error_deg"] for p in pp], [p["%s_mvps" % kind] for p in pp], marker="*", s=120, color="black",
                       label=STYLE["paper"]["label"], zorder=4)
            for p in pp:
                ax.annotate(p["method"] + " (paper)", (p["mean_error_deg"], p["%s_mvps" % kind]), fontsize=7, xytext=(4, -9),
                            textcoords="offset points", color="black")
        mc = [r.get("memcpy_mvps_" + suffix, 0) for r in rows if r.get("memcpy_mvps_" + suffix, 0) > 0]
        if mc:
            m = sorted(mc)[len(mc) // 2]
            ax.axhline(m, color="gray", ls="--", lw=1)
            ax.annotate("memcpy of the input (median %.0f M vectors/s)" % m, (0.01, m), xycoords=("axes fraction", "data"), fontsize=8,
                        color="gray", xytext=(0, 3), textcoords="offset points")
        # the front of the lossy methods (the lossless ones, at error 0 and 90+ bits, would dominate it)
        front = pareto([(ex(r), r[field], r["method"]) for r in rows if r[field] > 0 and r["mean_error_deg"] > 0], better_y_larger=True)
        if front:
            fx, fy = [p[0] for p in front], [p[1] for p in front]
            ax.step(fx, fy, where="post", color="orange", lw=2, alpha=0.7, zorder=2, label="Pareto front of the lossy methods (faster and more accurate)")
            for p in front:
                ax.annotate(p[2], (p[0], p[1]), fontsize=7, xytext=(4, 4), textcoords="offset points")
        ax.axvline(floor * 1.5, color="lightgray", lw=0.8)
        ax.annotate("lossless:\nerror 0", (floor, 0.0), xycoords=("data", "axes fraction"), fontsize=7, color="gray", xytext=(-8, 4),
                    textcoords="offset points")
        for r in rows:
            if r["mean_error_deg"] == 0 and r[field] > 0:
                ax.annotate(r["method"], (floor, r[field]), fontsize=7, xytext=(5, -3), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("mean angular error (degrees, log scale)")
        ax.set_title("%s, %s" % (kind, title))
        ax.grid(True, which="both", alpha=0.25)
    axes[0].set_ylabel("%s throughput (million vectors per second, log scale)" % kind)
    handles, labels = axes[1].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=5, fontsize=8, frameon=False)
    src = "%s unit vectors" % ("{:,}".format(meta["count"]) + (" uniform random" if meta["source"] == "uniform" else " from " + os.path.basename(meta["source"])))
    fig.suptitle("uvc bench: %s speed against accuracy (%s; speeds on %s of them, medians of %d runs)\n%s"
                 % (kind, src, "{:,}".format(meta["timed_count"]), meta["runs"], meta.get("machine", "")), fontsize=11)
    fig.tight_layout(rect=(0, 0.08, 1, 0.93))
    path = os.path.join(out, "%s_speed_vs_error.png" % kind)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def rate_chart(j, out):
    rows = j["rows"]
    if not rows:
        return None
    meta = j["meta"]
    floor = lossless_floor(rows, "max_error_deg")
    fig, ax = plt.subplots(figsize=(12, 7.5))
    groups = {}
    for r in rows:
        groups.setdefault(style_key(r), []).append(r)
    ey = lambda r: r["max_error_deg"] if r["max_error_deg"] > 0 else floor
    for key in STYLE:
        if key not in groups:
            continue
        g = sorted(groups[key], key=lambda r: r["bits_per_vector"])
        scatter_family(ax, g, key, lambda r: r["bits_per_vector"], ey)
        if key in ("uvc-oct", "uvc-sf", "uvc-nomap-oct", "uvc-nomap-sf", "uvc-orderfree", "draco", "zfp", "meshopt"):
            ax.plot([r["bits_per_vector"] for r in g], [ey(r) for r in g], color=STYLE[key]["color"], lw=0.8,
                    ls=":" if "nomap" in key else "-", alpha=0.6)
    pp = j.get("paper", [])
    ax.scatter([p["bits_per_vector"] for p in pp], [p["max_error_deg"] for p in pp], marker="*", s=140, color="black",
               label="paper's Table 1 (with mapping; Lin30: zfp)", zorder=4)
    ax.scatter([p["bits_per_vector"] for p in pp if p["mapping"]], [p["max_error_nomap_deg"] for p in pp if p["mapping"]], marker="*", s=140,
               facecolors="none", edgecolors="black", label="paper's Table 1, no mapping", zorder=4)
    for p in pp:
        ax.annotate(p["method"] + " (paper)", (p["bits_per_vector"], p["max_error_deg"]), fontsize=7, xytext=(5, -3), textcoords="offset points")
    front = pareto([(r["bits_per_vector"], ey(r), r["method"]) for r in rows], better_y_larger=False)
    ax.step([p[0] for p in front], [p[1] for p in front], where="post", color="orange", lw=2, alpha=0.7, zorder=2,
            label="Pareto front (fewer bits and smaller max error)")
    for p in front:
        ax.annotate(p[2], (p[0], p[1]), fontsize=7, xytext=(4, 4), textcoords="offset points")
    ax.axhline(floor * 1.5, color="lightgray", lw=0.8)
    ax.annotate("lossless (error 0) below this line", (0.01, floor * 1.5), xycoords=("axes fraction", "data"), fontsize=8, color="gray",
                xytext=(0, -11), textcoords="offset points")
    ax.set_yscale("log")
    ax.set_xlabel("bits per vector (the whole file: headers, tables, framing; float32 xyz is 96)")
    ax.set_ylabel("max angular error (degrees, log scale)")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=8, loc="upper right", ncol=2)
    src = "{:,}".format(meta["count"]) + (" uniform random unit vectors" if meta["source"] == "uniform" else " vectors from " + os.path.basename(meta["source"]))
    ax.set_title("uvc bench: rate against distortion (%s)" % src)
    fig.tight_layout()
    path = os.path.join(out, "rate_vs_max_error.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# ---- stability -------------------------------------------------------------------------------

PANELS = [
    ("uvc-oct", "uvc oct, windows + mapping (shipped)"),
    ("uvc-sf", "uvc sf, windows + mapping (shipped)"),
    ("uvc-oct-nomap", "uvc oct, no windows"),
    ("uvc-sf-nomap", "uvc sf, no windows"),
    ("uvc-oct-map-float", "oct, mapping in float (uvc's form), 13 window bits"),
    ("uvc-oct-map-eq19-float", "oct, mapping in float (Eq. 19 as written), 13 w.b."),
    ("uvc-sf-map-eq19-float", "sf, mapping in float (Eq. 19 as written), 13 w.b."),
    ("sf-closed-form-float", "sf per vector, closed form with a float basis"),
    ("sf-closed-form", "sf per vector, closed-form inverse (double)"),
    ("meshopt", "meshoptimizer oct filter (K = bits/2)"),
    ("draco", "Draco normals (q = bits/2)"),
    ("zfp", "zfp fixed-rate (bits/3 per scalar)"),
]


def stability_max_chart(j, out):
    rows = j["rows"]
    fams = set(r["family"] for r in rows)
    panels = [p for p in PANELS if p[0] in fams]
    if not panels:
        return None
    sets = [s["name"] for s in j["sets"]]
    cmap = plt.get_cmap("tab20")
    colors = {s: ("black" if s == "uniform" else cmap(i % 20)) for i, s in enumerate(sets)}
    cols = 4
    nrows = int(math.ceil(len(panels) / cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(18, 4.1 * nrows + 1.2), sharex=True, sharey=True, squeeze=False)
    for k, (fam, title) in enumerate(panels):
        ax = axes[k // cols][k % cols]
        fails = {}
        for s in sets:
            rs = sorted([r for r in rows if r["family"] == fam and r["set"] == s], key=lambda r: r["bits"])
            if not rs:
                continue
            xs = [r["bits"] for r in rs]
            ys = [max(r["max_error_deg"], 1e-7) for r in rs]
            ax.plot(xs, ys, color=colors[s], lw=2.4 if s == "uniform" else 1.1, alpha=1 if s == "uniform" else 0.85, zorder=3 if s == "uniform" else 2)
            bad = [r for r in rs if r["status"] != "ok"]
            if bad:
                ax.scatter([r["bits"] for r in bad], [max(r["max_error_deg"], 1e-7) for r in bad], marker="x", color="red", s=30, zorder=4)
                fails[s] = min(r["bits"] for r in bad)
        if fails:
            first = sorted(fails.items(), key=lambda kv: kv[1])[:3]
            sub = "breaks: " + ", ".join("%s from %d" % (s, b) for s, b in first) + (" ..." if len(fails) > 3 else "")
        else:
            sub = "no set worse than 1.5x uniform"
        # a precision floor: the uniform error stops falling (2 bits should halve it) and stays
        u = sorted([(r["bits"], r["max_error_deg"]) for r in rows if r["family"] == fam and r["set"] == "uniform"])
        for i, (b0, e0) in enumerate(u):
            nxt = [e for b, e in u[i + 1:] if b - b0 >= 2 and (b - b0) % 2 == 0][:1]
            if nxt and 0 < e0 < 90 and nxt[0] / e0 > 2 ** (-0.5) and u[-1][1] > 0.5 * e0:
                floor_text = "error floors at %.2g deg from %d bits" % (e0, b0)
                sub = floor_text if not fails else sub + "\n" + floor_text
                break
        ax.set_title(title + "\n" + sub, fontsize=9)
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.25)
        if k % cols == 0:
            ax.set_ylabel("max angular error (degrees, log)")
        if k // cols == nrows - 1:
            ax.set_xlabel("bits per vector (nominal depth)")
    for k in range(len(panels), nrows * cols):
        axes[k // cols][k % cols].axis("off")
    handles = [Line2D([0], [0], color=colors[s], lw=2.4 if s == "uniform" else 1.2, label=s) for s in sets]
    handles.append(Line2D([0], [0], marker="x", color="red", lw=0, label="worse than 1.5x its uniform max, or no direction"))
    fig.legend(handles=handles, loc="lower center", ncol=8, fontsize=8, frameon=False)
    fig.suptitle("uvc bench --stability: max error against bit depth, per method and set (%s vectors per set; red x: where it breaks)"
                 % "{:,}".format(j["meta"]["count_per_set"]), fontsize=12)
    fig.tight_layout(rect=(0, 0.06, 1, 0.96))
    path = os.path.join(out, "stability_max_error.png")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def sf_chart(j, out):
    rows = j.get("sf_closed_form", [])
    if not rows:
        return None
    fig, (a, b) = plt.subplots(1, 2, figsize=(14, 5.8))
    xs = [r["bits"] for r in rows]
    a.plot(xs, [r["max_error_exact_deg"] for r in rows], "o-", color="black", lw=2, label="exact nearest point (SfQuantizer::encode)")
    a.plot(xs, [r["closed_form_double"]["max_error_deg"] for r in rows], "s--", color="#1f77b4", label="closed form, double (uvc)")
    a.plot(xs, [r["closed_form_float"]["max_error_deg"] for r in rows], "^-", color="#d62728", label="closed form, float basis (published code)")
    a.set_yscale("log")
    a.set_xlabel("points: 2^bits")
    a.set_ylabel("max angular error over the samples (degrees, log)")
    a.set_title("max error (uniform, pole and near-pole samples)")
    a.grid(True, which="both", alpha=0.25)
    a.legend(fontsize=8)
    for key, style, col, lab in (("closed_form_double", "s--", "#1f77b4", "closed form, double: misses"),
                                 ("closed_form_float", "^-", "#d62728", "closed form, float basis: misses")):
        b.plot(xs, [max(r[key]["misses"] / r["samples"], 1e-6) for r in rows], style, color=col, label=lab)
    b.plot(xs, [max(r["closed_form_float"]["over_90_deg"] / r["samples"], 1e-6) for r in rows], "v:", color="#ff9896",
           label="closed form, float basis: answers > 90 degrees off")
    b.set_yscale("log")
    b.set_ylim(5e-7, 1.5)
    b.axhline(1e-6, color="lightgray", lw=0.8)
    b.annotate("none (drawn at 1e-6)", (xs[0], 1.1e-6), fontsize=7, color="gray")
    b.set_xlabel("points: 2^bits")
    b.set_ylabel("fraction of samples (log)")
    b.set_title("how often the closed form misses the nearest point")
    b.grid(True, which="both", alpha=0.25)
    b.legend(fontsize=8)
    fig.suptitle("spherical Fibonacci: the closed-form inverse of Keinert et al. against the exact nearest point, 2^%d to 2^%d points" % (xs[0], xs[-1]))
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    path = os.path.join(out, "stability_sf_closed_form.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def float_chart(j, out):
    rows = [r for r in j["rows"] if r["set"] == "uniform"]
    variants = [("-map-double", "double (uvc's form) = the library", "black", "o-"), ("-map-float", "float (uvc's form)", "#1f77b4", "s--"),
                ("-map-eq19-double", "double (Eq. 19 as written)", "#2ca02c", "^:"), ("-map-eq19-float", "float (Eq. 19 as written)", "#d62728", "v-")]
    if not any(r["family"].endswith("-map-float") for r in rows):
        return None
    fig, axes = plt.subplots(1, 2, figsize=(14, 5.8), sharey=True)
    for ax, q in zip(axes, ("oct", "sf")):
        for suf, lab, col, sty in variants:
            rs = sorted([r for r in rows if r["family"] == "uvc-" + q + suf], key=lambda r: r["bits"])
            if rs:
                ax.plot([r["bits"] for r in rs], [r["max_error_deg"] for r in rs], sty, color=col, label=lab)
        rs = sorted([r for r in rows if r["family"] == "uvc-" + q + "-nomap"], key=lambda r: r["bits"])
        ax.plot([r["bits"] for r in rs], [r["max_error_deg"] for r in rs], ":", color="gray", label="no mapping (per-vector quantizer)")
        ax.set_yscale("log")
        ax.set_xlabel("bits per vector")
        ax.set_title("%s, 13 window bits, uniform vectors" % q)
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("max angular error (degrees, log)")
    fig.suptitle("the uniform mapping in float against double (quantizer in double in every case; %s vectors)" % "{:,}".format(j["meta"]["count_per_set"]))
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    path = os.path.join(out, "stability_float_mapping.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def window_chart(j, out):
    rows = j.get("window_bits", [])
    if not rows:
        return None
    depths = sorted(set(r["bits"] for r in rows))
    fig, axes = plt.subplots(2, len(depths), figsize=(5.2 * len(depths), 8.5), squeeze=False)
    looks = {"library (double)": ("black", "o-", 2.0), "float (uvc's form)": ("#1f77b4", "s--", 1.2), "double (Eq. 19 as written)": ("#2ca02c", "^:", 1.2),
             "float (Eq. 19 as written)": ("#d62728", "v-", 1.2)}
    for i, q in enumerate(("oct", "sf")):
        for k, d in enumerate(depths):
            ax = axes[i][k]
            for v, (col, sty, lw) in looks.items():
                rs = sorted([r for r in rows if r["quantizer"] == q and r["bits"] == d and r["variant"] == v], key=lambda r: r["window_bits"])
                if rs:
                    ax.plot([r["window_bits"] for r in rs], [r["max_error_deg"] for r in rs], sty, color=col, lw=lw, label=v, ms=4)
            rs = sorted([r for r in rows if r["quantizer"] == q and r["bits"] == d and "declared_max_error_deg" in r], key=lambda r: r["window_bits"])
            ax.plot([r["window_bits"] for r in rs], [r["declared_max_error_deg"] for r in rs], color="orange", lw=3, alpha=0.4,
                    label="declared bound (uvc_inspect)")
            ax.set_yscale("log")
            ax.set_title("%s%d" % (q, d))
            ax.grid(True, which="both", alpha=0.25)
            if i == 1:
                ax.set_xlabel("window bits (more bits: smaller caps)")
            if k == 0:
                ax.set_ylabel("max angular error (degrees, log)")
    axes[0][0].legend(fontsize=8)
    fig.suptitle("caps shrinking to zero: max error against window bits, uniform vectors (%s)" % "{:,}".format(j["meta"]["count_per_set"]))
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    path = os.path.join(out, "stability_window_bits.png")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def layout_chart(j, out, name, field, ylabel):
    """Bits against max error, one panel per input, one series per method (the layouts' reports)."""
    rows = j.get("rows", [])
    inputs = list(dict.fromkeys(r["input"] for r in rows))
    if not inputs:
        return None
    fig, axes = plt.subplots(1, len(inputs), figsize=(5.5 * len(inputs), 4.2), squeeze=False)
    for ax, name_in in zip(axes[0], inputs):
        series = {}
        for r in rows:
            if r["input"] == name_in and r.get("max_error_deg", -1) >= 0:
                series.setdefault(r["method"], []).append((r["max_error_deg"], r[field]))
        for i, (method, pts) in enumerate(series.items()):
            pts.sort()
            colour = "C%d" % (i % 10)
            if all(p[0] < 1e-9 for p in pts):  # lossless (float noise only): a level, not a point on the log axis
                ax.axhline(pts[0][1], color=colour, ls=":", lw=1.2, label=method + " (lossless)")
            else:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o" if i < 10 else "s", color=colour, ls="-" if i < 10 else "--", label=method)
        ax.set_xscale("log")
        ax.set_xlabel("max error (degrees, measured)")
        ax.set_ylabel(ylabel)
        ax.set_title(name_in, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = os.path.join(out, name + "_rate_vs_max_error.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if len(args) != 1:
        sys.stderr.write(__doc__)
        return 2
    out = args[0]
    written = []
    bench = os.path.join(out, "bench.json")
    if os.path.exists(bench):
        j = json.load(open(bench))
        written += [speed_chart(j, out, "decode"), speed_chart(j, out, "encode"), rate_chart(j, out)]
    stab = os.path.join(out, "stability.json")
    if os.path.exists(stab):
        j = json.load(open(stab))
        written += [stability_max_chart(j, out), sf_chart(j, out), float_chart(j, out), window_chart(j, out)]
    for name, field, ylabel in (("images", "bits_per_pixel", "bits per pixel (whole file)"), ("clouds", "bits_per_normal", "bits per normal")):
        path = os.path.join(out, name + ".json")
        if os.path.exists(path):
            written.append(layout_chart(json.load(open(path)), out, name, field, ylabel))
    written = [w for w in written if w]
    if not written:
        sys.stderr.write("bench_charts.py: no bench.json, stability.json, images.json or clouds.json in %s\n" % out)
        return 1
    for w in written:
        say("wrote", w)
    return 0


if __name__ == "__main__":
    sys.exit(main())
