#!/usr/bin/env python3
"""Markdown report of a qs_bench_gl CSV (bench/gpu/run.sh): per family, view and mode
QuadStack GL against dense GL, then the medians and the targets.

    report.py gl.csv [log.txt] > report.md

ms/frame is the median of the timed frames (dispatch to completion, no readback).
Rays per second count every pixel as a ray, or only the pixels where the QuadStack
image shows something. The paper's figures (Graciano et al. 2020, GTX 970,
1280 x 720) are 11.7 to 51 ms per frame.
"""
import csv
import statistics
import sys

PAPER_MAX_MS = 51.0


def main(argv):
    if len(argv) < 2:
        sys.stderr.write(__doc__)
        return 2
    rows = list(csv.DictReader(open(argv[1], newline="")))
    if not rows:
        sys.stderr.write(f"report.py: {argv[1]} has no rows\n")
        return 2
    head = []
    if len(argv) > 2:
        head = [l.rstrip("\n")[2:] for l in open(argv[2]) if l.startswith("# ")]
    out = ["# QuadStack GL against dense GL", ""]
    out += [f"- {h}" for h in head]
    r0 = rows[0]
    out += [f"- image {r0['width']} x {r0['height']}", ""]
    out += ["| family | dims | view | mode | QuadStack ms | dense ms | QuadStack / dense | QuadStack Mrays/s, every pixel | QuadStack Mrays/s, pixels shown | differing pixels |",
            "|---|---|---:|---|---:|---:|---:|---:|---:|---:|"]
    fams = []
    for r in rows:
        if r["family"] not in fams:
            fams.append(r["family"])
        qs, dn = float(r["qs_ms"]), float(r["dense_ms"])
        hit = int(r.get("hit_pixels") or 0)
        out.append(f"| {r['family']} | {r['w']}x{r['h']}x{r['d']} | {r['view']} | {r['mode']} | {qs:.2f} | {dn:.2f} | "
                   f"{qs / dn:.2f} | {float(r['qs_mrays']):.2f} | {hit / (qs * 1e3):.2f} | {r['differing_pixels']} |")
    out += ["", "## Per family (medians over the views)", "",
            "| family | mode | QuadStack ms | dense ms | QuadStack / dense | slowest QuadStack frame ms | within the paper's 51 ms |",
            "|---|---|---:|---:|---:|---:|---|"]
    for f in fams:
        for mode in ("surface", "composite"):
            sel = [r for r in rows if r["family"] == f and r["mode"] == mode]
            if not sel:
                continue
            q = statistics.median(float(r["qs_ms"]) for r in sel)
            d = statistics.median(float(r["dense_ms"]) for r in sel)
            worst = max(float(r["qs_ms"]) for r in sel)
            out.append(f"| {f} | {mode} | {q:.2f} | {d:.2f} | {q / d:.2f} | {worst:.2f} | {'yes' if worst <= PAPER_MAX_MS else 'no'} |")
    t2 = [r for r in rows if r["family"] == "terrain2" and r["mode"] == "surface"]
    if t2:
        best = max(int(r.get("hit_pixels") or 0) / (float(r["qs_ms"]) * 1e6) for r in t2)
        med = statistics.median(int(r.get("hit_pixels") or 0) / (float(r["qs_ms"]) * 1e6) for r in t2)
        out += ["", f"terrain2 surface (first hit), rays that hit: median {med:.3f} G rays/s over the views, best {best:.3f} (target 1 G rays/s)."]
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
