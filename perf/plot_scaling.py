#!/usr/bin/python3
"""Table, fitted exponent and PNG of perf/scaling.sh's scaling.csv, on the
CPU time per particle-step (cpu_ns). alpha: least-squares slope of
log(CPU time per step) against log(N) over 1e4 <= N <= 1e6 (linear cost:
alpha = 1).   plot_scaling.py CSV PNG"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def fit(points):
    xs = [math.log(n) for n, _ in points]
    ys = [math.log(c * n) for n, c in points]  # time per step = cost per particle-step * N
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else float("nan")


def main():
    rows = list(csv.DictReader(open(sys.argv[1])))
    series = {}
    for r in rows:
        series.setdefault((r["coupling"], int(r["threads"])), []).append((int(r["N"]), float(r["cpu_ns"])))
    print("%-8s %7s %9s %14s" % ("coupling", "threads", "N", "CPU ns/p-step"))
    for (coupling, threads), pts in sorted(series.items()):
        for n, c in sorted(pts):
            print("%-8s %7d %9d %14.1f" % (coupling, threads, n, c))
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for (coupling, threads), pts in sorted(series.items()):
        pts = sorted(pts)
        sel = [p for p in pts if 1e4 <= p[0] <= 1e6]
        alpha = fit(sel) if len(sel) >= 2 else float("nan")
        label = "%s, %d thread%s" % (coupling, threads, "s" if threads > 1 else "")
        if not math.isnan(alpha):
            label += ", alpha = %.3f (1e4-%.0e)" % (alpha, sel[-1][0])
            print("fitted exponent %s %d threads: alpha = %.3f over N = %s" % (coupling, threads, alpha,
                                                                            [p[0] for p in sel]))
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=label)
    ax.set_xlabel("particles N")
    ax.set_ylabel("CPU time per particle-step (ns)")
    ax.set_title("coagflow full model, phi = 0.09")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)
    print("plot:", sys.argv[2])


if __name__ == "__main__":
    main()
