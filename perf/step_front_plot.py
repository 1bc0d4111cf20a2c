#!/usr/bin/env python3
"""The particle step's speed-accuracy front of the implicit-stiff `fast`
knobs, with the stick-or-slip law explicit at the caps and scaled to them
(perf/RESULTS.md §4.12): cost ratio against `accurate` and the largest
relative error of steady <R_g>, steady n_p and t_c, per step.

  perf/step_front_plot.py OUT.png

reads the run folders of §4.11-4.12 (runs/paper_front, runs/slip,
runs/sa_now, runs/sa_slip; measures of perf/run_errors.py).
"""
import os, sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_errors import errors, load_run  # noqa: E402

# (title, reference, accurate run for the cost, seed spread run, [(label, {dt: folder})])
SCENES = [
    ("(b) N = 5000, G = 1e5", "runs/paper_front/ref", "runs/paper_front/ref", None,
     [("explicit capped force", {1e-9: "runs/paper_front/fast", 2e-9: "runs/paper_front/fast_dt_2e-9"}),
      ("scaled to the caps", {1e-9: "runs/slip/fast", 2e-9: "runs/slip/fast_dt_2e-9",
                              4e-9: "runs/slip/fast_dt_4e-9", 8e-9: "runs/slip/fast_dt_8e-9"})]),
    ("(a) N = 300, G = 1e6", "runs/sa_now/ref", "runs/sa_now/base", "runs/sa_now/ref_seed2",
     [("explicit capped force", {1e-9: "runs/sa_now/preset_fast"}),
      ("scaled to the caps", {1e-9: "runs/sa_slip/fast_dt_1e-9", 2e-9: "runs/sa_slip/preset_fast",
                              4e-9: "runs/sa_slip/fast_dt_4e-9", 8e-9: "runs/sa_slip/fast_dt_8e-9"})]),
]


def worst(e):
    return max(x for x in (e["rg_s"], e["np_s"], e["tc"] or 0.0))


def main(out):
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for ax, (title, ref, base, spread, series) in zip(axes, SCENES):
        r, b = load_run(ref), load_run(base)
        for label, runs in series:
            dts = sorted(runs)
            pts = [(b["cpu"] / load_run(runs[dt])["cpu"], 100 * worst(errors(load_run(runs[dt]), r))) for dt in dts]
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=label)
            for dt, (x, y) in zip(dts, pts):
                ax.annotate(f"{dt:g} s", (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7)
        if spread:
            ax.axhline(100 * worst(errors(load_run(spread), r)), color="grey", ls=":", label="seed spread (worst)")
        ax.axhline(5, color="grey", ls="--", lw=0.8, label="5 %")
        ax.axvline(20, color="k", lw=0.6)
        ax.set_xscale("log")
        ax.set_xlabel("accurate CPU / run CPU")
        ax.set_ylabel("largest error: steady ⟨R_g⟩, steady n_p, t_c (%)")
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "perf/step_front.png")
