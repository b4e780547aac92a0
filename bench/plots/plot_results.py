#!/usr/bin/env python3
"""Plots of a `qs bench` run: reads results.json, writes PNG files next to it.

    plot_results.py RESULTS.json OUTDIR

Prints the name of every PNG it wrote (relative to OUTDIR), one per line, for report.md.
Needs matplotlib (bench/plots/venv.sh makes a virtual environment with it).
"""
import json
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.stderr.write("plot_results.py: matplotlib is not installed in this Python\n")
    sys.exit(3)


def load(path):
    with open(path) as f:
        res = json.load(f)
    rows = {}
    for r in res["rows"]:
        rows[(r["dataset"], r["representation"], r["metric"])] = r
    datasets = [d["name"] for d in res["datasets"]]
    variants = [v["name"] for v in res["variants"]]
    return res, rows, datasets, variants


def subtitle(res):
    o, m = res["options"], res["machine"]
    return "qs bench %s, scale %g, %s, %d cores, %s" % (o["mode"], o["scale"], m["cpu"], m["cores"], m["date"])


def grouped_bars(ax, rows, datasets, variants, metric, with_range=False):
    """One group of bars per dataset, one bar per variant; missing values leave a gap."""
    n = len(variants)
    width = 0.8 / max(n, 1)
    cmap = plt.get_cmap("tab20")
    drawn = False
    for i, v in enumerate(variants):
        xs, ys, lo, hi = [], [], [], []
        for j, d in enumerate(datasets):
            r = rows.get((d, v, metric))
            if r is None or not r["value"] or r["value"] <= 0:
                continue
            xs.append(j - 0.4 + width * (i + 0.5))
            ys.append(r["value"])
            lo.append(r["value"] - r.get("min", r["value"]))
            hi.append(r.get("max", r["value"]) - r["value"])
        if not xs:
            continue
        drawn = True
        kw = {}
        if with_range:
            kw = {"yerr": [lo, hi], "capsize": 1.5, "error_kw": {"elinewidth": 0.6}}
        ax.bar(xs, ys, width, label=v, color=cmap(i % 20), **kw)
    ax.set_xticks(range(len(datasets)))
    ax.set_xticklabels(datasets, rotation=20, ha="right")
    ax.set_yscale("log")
    ax.grid(axis="y", which="both", alpha=0.3)
    return drawn


def save(fig, outdir, name, written):
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, name), dpi=110)
    plt.close(fig)
    written.append(name)


def two_panels(rows, datasets, variants, panels, title, outdir, name, written):
    """Two grouped bar charts, one above the other, for two metrics."""
    fig, axes = plt.subplots(2, 1, figsize=(15, 9), sharex=True)
    for ax, (metric, label) in zip(axes, panels):
        grouped_bars(ax, rows, datasets, variants, metric)
        ax.set_ylabel(label)
    axes[0].set_title(title, fontsize=10)
    axes[0].legend(ncol=6, fontsize=8, loc="upper left")
    save(fig, outdir, name, written)


def main():
    if len(sys.argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    res, rows, datasets, variants = load(sys.argv[1])
    outdir = sys.argv[2]
    written = []
    sub = subtitle(res)

    two_panels(rows, datasets, variants,
               (("memory_bpv", "bits per voxel in memory (log)"), ("file_bpv", "bits per voxel of the file (log)")),
               "Size per dataset and representation\n" + sub, outdir, "bpv.png", written)

    if any(k[2] == "build_s" for k in rows):
        fig, ax = plt.subplots(figsize=(15, 5.5))
        grouped_bars(ax, rows, datasets, variants, "build_s", with_range=True)
        ax.set_ylabel("build time [s] (median, min-max; log)")
        ax.set_title("Construction time\n" + sub, fontsize=10)
        ax.legend(ncol=6, fontsize=8, loc="upper left")
        save(fig, outdir, "build_time.png", written)

    if any(k[2] == "point_random_ns" for k in rows):
        queried = [v for v in variants if any((d, v, "point_random_ns") in rows for d in datasets)]
        two_panels(rows, datasets, queried,
                   (("point_random_ns", "ns per random point query (log)"),
                    ("point_coherent_ns", "ns per coherent point query (log)")),
                   "Point queries (median batch; the same points for every representation)\n" + sub,
                   outdir, "query_ns.png", written)

    lossy = [v for v in ("quadstack", "quadstack-e1", "quadstack-e2") if v in variants]
    if len(lossy) > 1:
        fig, axes = plt.subplots(1, 2, figsize=(13, 5.5))
        for d in datasets:
            pts = []
            for v in lossy:
                b = rows.get((d, v, "file_bpv"))
                e = rows.get((d, v, "max_voxel_error"))
                m = rows.get((d, v, "mean_voxel_error"))
                if b is None:
                    continue
                if v == "quadstack":
                    pts.append((0.0, 0.0, b["value"]))
                elif e is not None and m is not None:
                    pts.append((e["value"], m["value"], b["value"]))
            if len(pts) < 2:
                continue
            axes[0].plot([p[0] for p in pts], [p[2] for p in pts], marker="o", label=d)
            axes[1].plot([p[1] for p in pts], [p[2] for p in pts], marker="o", label=d)
        axes[0].set_xlabel("largest voxel error [voxels]")
        axes[1].set_xlabel("mean voxel error [voxels]")
        for ax in axes:
            ax.set_ylabel("file bpv (log)")
            ax.set_yscale("log")
            ax.grid(which="both", alpha=0.3)
        axes[0].legend(fontsize=8)
        fig.suptitle("QuadStack: size against error (lossless, E = 1, E = 2)\n" + sub, fontsize=10)
        save(fig, outdir, "size_vs_error.png", written)

    for name in written:
        print(name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
