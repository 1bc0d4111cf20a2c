#!/usr/bin/python3
"""Pictures of `coagflow rates` results (matplotlib, Debian's python3-matplotlib):
  DIR/aggregation.png  beta(i, j) against the partner's size j, one line per
                       size bin i, with the 95 % intervals; the orthokinetic
                       reference (4/3) G d^3 for two singlets
  DIR/breakage.png     S(k) (all breakups, and erosion alone) against k, and
                       the fragments' sizes per parent bin
  DIR/rates_by_group.png (with several groups) alpha_11 and the breakup rate
                       against the first varied key
Folders of groups (DIR/<group>/) are drawn too. `coagflow rates` runs this
after writing its tables.

usage: scripts/plot_rates.py DIR [DIR ...]
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def num(x):
    return float(x) if x not in ("", None) else math.nan


def bin_mid(lo, hi):
    return math.sqrt(float(lo) * float(hi))


def errorbars(ax, x, table, value, lo, hi, **style):
    """The column `value` of the rows against x, with bars from `lo` to `hi`."""
    y = [num(r[value]) for r in table]
    err = [[v - num(r[lo]) for v, r in zip(y, table)], [num(r[hi]) - v for v, r in zip(y, table)]]
    ax.errorbar(x, y, yerr=err, **style)


def log_axes(ax, xlabel, ylabel, logy=True):
    ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which="both")


def save(fig, d, name):
    fig.tight_layout()
    fig.savefig(os.path.join(d, name), dpi=120)
    plt.close(fig)


def aggregation_figure(d):
    table = rows(os.path.join(d, "aggregation.csv"))
    with open(os.path.join(d, "rates.json")) as f:
        summary = json.load(f)
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    by_i = {}
    for r in table:
        if num(r["collisions"]) > 0:
            by_i.setdefault((r["i_smallest"], r["i_largest"]), []).append(r)
    for (lo, hi), rs in sorted(by_i.items(), key=lambda kv: int(kv[0][0])):
        x = [bin_mid(r["j_smallest"], r["j_largest"]) for r in rs]
        errorbars(ax, x, rs, "beta_m3_per_s", "beta_lo", "beta_hi", marker="o", ms=4, capsize=2,
                  label=f"i = {lo}" if lo == hi else f"i = {lo}–{hi}")
    if summary.get("smoluchowski"):
        ax.axhline(summary["smoluchowski"]["beta_11"], color="k", ls="--", lw=1,
                   label=r"$\frac{4}{3} G d^3$ (two singlets)")
    log_axes(ax, "partner size j (particles, bin centre)", r"$\beta(i, j)$ (m$^3$ s$^{-1}$)")
    ax.legend(fontsize=8)
    ax.set_title(f"{os.path.basename(os.path.abspath(d))}: aggregation kernel", fontsize=10)
    save(fig, d, "aggregation.png")


def breakage_figure(d):
    table = [r for r in rows(os.path.join(d, "breakage.csv")) if num(r["breakups"]) > 0]
    frags = rows(os.path.join(d, "fragments.csv"))
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.2))
    if table:
        x = [bin_mid(r["k_smallest"], r["k_largest"]) for r in table]
        for col, key, label in (("S", "S_per_s", "all breakups"), ("erosion", "erosion_per_s", "erosion")):
            errorbars(a, x, table, key, f"{col}_lo", f"{col}_hi", marker="o", ms=4, capsize=2, label=label)
        a.legend(fontsize=8)
    else:
        a.text(0.5, 0.5, "no breakup", ha="center", va="center", transform=a.transAxes)
    log_axes(a, "cluster size k (bin centre)", r"$S(k)$ (s$^{-1}$)", logy=bool(table))
    parents = {}
    for r in frags:
        parents.setdefault((r["k_smallest"], r["k_largest"]), []).append(r)
    for (lo, hi), rs in sorted(parents.items(), key=lambda kv: int(kv[0][0])):
        b.plot([bin_mid(r["fragment_smallest"], r["fragment_largest"]) / bin_mid(lo, hi) for r in rs],
               [num(r["fraction"]) for r in rs], marker="o", ms=4, label=f"k = {lo}–{hi}")
    log_axes(b, "fragment size / parent size (bin centres)", "fraction of the fragments", logy=False)
    if parents:
        b.legend(fontsize=7)
    fig.suptitle(f"{os.path.basename(os.path.abspath(d))}: breakage", fontsize=10)
    save(fig, d, "breakage.png")


def groups_figure(d):
    table = rows(os.path.join(d, "rates_by_group.csv"))
    key = next(iter(table[0]))
    try:
        table.sort(key=lambda r: float(r[key]))
    except ValueError:
        return
    x = [float(r[key]) for r in table]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.2))
    for ax, col, lo, hi, label in (
            (a, "alpha_11", "alpha_11_lo", "alpha_11_hi", r"$\alpha_{11} = \beta(1,1) / \frac{4}{3} G d^3$"),
            (b, "breakup_rate_per_cluster", "breakup_rate_lo", "breakup_rate_hi",
             "breakups per cluster and second (s$^{-1}$)")):
        errorbars(ax, x, table, col, lo, hi, marker="o", capsize=3)
        log_axes(ax, key, label)
    save(fig, d, "rates_by_group.png")


def draw(d):
    if os.path.exists(os.path.join(d, "aggregation.csv")):
        aggregation_figure(d)
        breakage_figure(d)
    if os.path.exists(os.path.join(d, "rates_by_group.csv")):
        groups_figure(d)
        for entry in sorted(os.listdir(d)):
            if os.path.exists(os.path.join(d, entry, "aggregation.csv")):
                draw(os.path.join(d, entry))


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for d in sys.argv[1:]:
        draw(d)


if __name__ == "__main__":
    main()
