#!/usr/bin/python3
"""eta_r against phi from the runs of examples/viscosity_vs_phi.sh, beside
Einstein, Batchelor-Green and Krieger-Dougherty (docs/viscosity.md).

    examples/plot_viscosity_vs_phi.py OUT.png RUN_DIR... [--extra LABEL=RUN_DIR ...]
                                      [--series LABEL=RUN_DIR,RUN_DIR,... ...]

Every RUN_DIR holding a summary.json is one point (phi from its N, R and
box): the upper-wall measure (steady eta_r_window) and the bulk one (steady
eta_r_bulk), with the rows' std as error bars. --extra adds single runs
with a label of their own (e.g. a larger box, tangential lubrication);
--series adds another set of runs (e.g. another lubrication window), its
upper-wall measure as open markers on a thin line.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def point(run_dir):
    s = json.load(open(os.path.join(run_dir, "summary.json")))
    R = s["scene"]["particles"]["radius"]
    phi = s["n_particles"] * 4 / 3 * math.pi * R**3 / s["box_m"] ** 3
    w, b = s["steady"]["eta_r_window"], s["steady"].get("eta_r_bulk")
    return phi, w["mean"], w["std"], (b or {}).get("mean"), (b or {}).get("std"), eps_out(s)


def eps_out(summary):
    """The lubrication window's outer edge of a run, in R."""
    return summary["scene"]["lubrication"]["eps_out"]


def main(argv):
    out, rest = argv[0], argv[1:]
    runs, extras, series = [], [], []
    i = 0
    while i < len(rest):
        if rest[i] in ("--extra", "--series"):
            label, d = rest[i + 1].rsplit("=", 1)
            (extras if rest[i] == "--extra" else series).append((label, d))
            i += 2
        else:
            runs.append(rest[i])
            i += 1
    pts = sorted(point(d) for d in runs if os.path.exists(os.path.join(d, "summary.json")))
    phi = np.linspace(0, 0.32, 200)
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    ax.plot(phi, 1 + 2.5 * phi, "k-", lw=1, label="Einstein 1 + 2.5φ")
    ax.plot(phi[phi <= 0.16], (1 + 2.5 * phi + 5.2 * phi**2)[phi <= 0.16], "k--", lw=1,
            label="Batchelor–Green 1 + 2.5φ + 5.2φ²")
    ax.plot(phi, (1 - phi / 0.64) ** (-2.5 * 0.64), "k:", lw=1.5, label="Krieger–Dougherty φm = 0.64")
    ax.fill_between(phi, 0.9 * (1 - phi / 0.64) ** -1.6, 1.1 * (1 - phi / 0.64) ** -1.6,
                    where=phi >= 0.1, color="0.85", label="KD ± 10 %")
    x = [p[0] for p in pts]
    windows = sorted({p[5] for p in pts})
    window = f", ε_out = {windows[0]:g}" if len(windows) == 1 else ""
    ax.errorbar(x, [p[1] for p in pts], yerr=[p[2] for p in pts], fmt="o", ms=5, color="C0",
                label=f"upper wall (eta_r_window){window}")
    ax.errorbar(x, [p[3] for p in pts], yerr=[p[4] for p in pts], fmt="x", ms=7, color="C3",
                label=f"bulk stress (eta_r_bulk){window}")
    for k, (label, dirs) in enumerate(series):
        sp = sorted(point(d) for d in dirs.split(","))
        ax.errorbar([p[0] for p in sp], [p[1] for p in sp], yerr=[p[2] for p in sp], fmt="o-",
                    ms=5, lw=0.7, mfc="none", color=f"C{k + 1}", label=label)
    for k, (label, d) in enumerate(extras):
        p = point(d)
        ax.errorbar([p[0]], [p[1]], yerr=[p[2]], fmt="sD^v"[k % 4], ms=6, color=f"C{k + 4}", label=label)
    ax.set_xlabel("φ")
    ax.set_ylabel("η_r")
    ax.set_xlim(0, 0.32)
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title("Non-adhesive spheres in two-way shear, G = 1e6 s⁻¹, R = 125 nm", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=130)


if __name__ == "__main__":
    main(sys.argv[1:])
