#!/usr/bin/python3
"""The perikinetic-to-orthokinetic crossover (docs/physics.md §10) from a sweep
over flow.shear_rate of sticky Brownian spheres (examples/brownian/peclet_crossover.toml)
and its `coagflow rates` folder:
  left:  beta(1,1) over Smoluchowski's perikinetic 8kT/(3 eta) against
         Pe = 6 pi eta Rp^3 G / kT, with the two limits - the perikinetic
         rate with its transient, 1 + 2 Rc / sqrt(pi D12 T) averaged over the
         run's T, and the orthokinetic (4/3) G d^3, (2 / (3 pi)) Pe in these
         units - and their sum;
  right: the characteristic coagulation time 1/(n0 beta(1,1)) in
         Smoluchowski half-lives, with the two limits' times and their sum's.
  OUT.csv also holds t_c (n_p reaches N/100) of the runs and the time the
  two rates give for it (n beta t = 1/100).
Writes OUT.png and OUT.csv (one row per shear rate).

usage: scripts/plot_peclet.py SWEEP_DIR RATES_DIR OUT.png
"""
import csv
import glob
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from perikinetic_check import singlet_replay  # noqa: E402  (this folder is on sys.path)

K_B = 1.380649e-23


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    sweep, rates, out = sys.argv[1:]
    runs = {}  # shear rate -> [(run folder, summary)]
    for path in sorted(glob.glob(os.path.join(sweep, "*", "summary.json"))):
        with open(path) as f:
            s = json.load(f)
        if s["status"] == "finished":
            runs.setdefault(float(s["scene"]["flow"]["shear_rate"]), []).append((os.path.dirname(path), s))
    if not runs:
        sys.exit(f"{sweep}: no finished runs")
    scene = next(iter(runs.values()))[0][1]["scene"]
    R, eta = scene["particles"]["radius"], scene["flow"]["viscosity"]
    phi, kT = scene["scene"]["volume_fraction"], K_B * scene["brownian"]["temperature"]
    n0 = phi / (4 / 3 * math.pi * R ** 3)
    beta_p = 8 * kT / (3 * eta)
    half_life = 3 * eta / (4 * kT * n0)
    d12, rc = 2 * kT / (6 * math.pi * eta * R), 2 * R

    def peclet(G):
        return 6 * math.pi * eta * R ** 3 * G / kT

    def beta_o(G):
        return 4 / 3 * G * (2 * R) ** 3

    def t_limit(G):
        # n0 (beta_p (t + 2 Rc sqrt(t / (pi D12))) + beta_o t) = 1/100, for t.
        a, b = n0 * (beta_p + beta_o(G)), n0 * beta_p * 2 * rc / math.sqrt(math.pi * d12)
        s = (-b + math.sqrt(b * b + 4 * a * 0.01)) / (2 * a)
        return s * s

    def transient_factor(run_dir, summary):
        """Smoluchowski's 1 + Rc / sqrt(pi D12 t) averaged over the run with
        its singlet pairs' exposure as weight: the perikinetic rate that run
        should show."""
        T = summary["steps"] * summary["scene"]["time"]["dt"]
        exposure, weighted, _ = singlet_replay(run_dir, summary["n_particles"], rc, d12, T)
        return weighted / exposure

    with open(os.path.join(rates, "rates_by_group.csv")) as f:
        groups = {float(r["flow.shear_rate"]): r for r in csv.DictReader(f)}
    table = []
    for G in sorted(runs):
        T = max(r["steps"] * r["scene"]["time"]["dt"] for _, r in runs[G])
        g = groups.get(G)
        tcs = [r["t_c"]["N/100"] for _, r in runs[G] if r["t_c"]["N/100"] is not None]
        table.append({
            "shear_rate": G, "Pe": peclet(G), "runs": len(runs[G]), "t_end_s": T,
            "beta_11_over_peri": float(g["beta_11"]) / beta_p if g else math.nan,
            "lo": float(g["beta_11_lo"]) / beta_p if g else math.nan,
            "hi": float(g["beta_11_hi"]) / beta_p if g else math.nan,
            "collisions": int(g["aggregations"]) if g else 0,
            "peri_with_transient": sum(transient_factor(d, r) for d, r in runs[G]) / len(runs[G]),
            "ortho": beta_o(G) / beta_p,
            "t_c_over_half_life": sum(tcs) / len(tcs) / half_life if tcs else math.nan,
            "t_c_spread": (max(tcs) - min(tcs)) / 2 / half_life if len(tcs) > 1 else 0.0,
            "t_c_limits_over_half_life": t_limit(G) / half_life,
        })
        table[-1]["measured_over_sum"] = table[-1]["beta_11_over_peri"] / (table[-1]["peri_with_transient"] +
                                                                          table[-1]["ortho"])
    with open(os.path.splitext(out)[0] + ".csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0]))
        w.writeheader()
        for row in table:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})

    # Pe = 0 drawn at the left edge of the log axis.
    pe_min = min(r["Pe"] for r in table if r["Pe"] > 0) / 3
    x = [r["Pe"] if r["Pe"] > 0 else pe_min for r in table]
    half = 0.5  # 1/(n0 8kT/3eta) = t_1/2 / 2: the steady perikinetic time in half-lives
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    a1.errorbar(x, [r["beta_11_over_peri"] for r in table],
                yerr=[[r["beta_11_over_peri"] - r["lo"] for r in table], [r["hi"] - r["beta_11_over_peri"] for r in table]],
                fmt="o", color="k", capsize=3, label="measured beta(1,1) (95 %)")
    a1.plot(x, [r["peri_with_transient"] for r in table], "--", color="tab:blue", label="perikinetic, with transient")
    a1.plot(x, [max(r["ortho"], 1e-3) for r in table], ":", color="tab:red", label="orthokinetic (4/3) G d^3")
    a1.plot(x, [r["peri_with_transient"] + r["ortho"] for r in table], "-", color="0.5", label="sum")
    a1.set_xscale("log")
    a1.set_yscale("log")
    a1.set_ylim(0.5, None)
    a1.set_xlabel("Pe = 6 pi eta Rp^3 G / kT  (leftmost: G = 0)")
    a1.set_ylabel("beta(1,1) / (8 kT / 3 eta)")
    a1.legend(fontsize=8)
    # The characteristic coagulation time 1/(n0 beta(1,1)), in half-lives,
    # against the limits' times (the crossing times of N/100 are set by the
    # placement here: the runs stop long before N/3).
    ratio = [r["beta_11_over_peri"] for r in table]
    a2.errorbar(x, [half / rr for rr in ratio],
                yerr=[[half / r["beta_11_over_peri"] - half / r["hi"] for r in table],
                      [half / r["lo"] - half / r["beta_11_over_peri"] for r in table]],
                fmt="o", color="k", capsize=3, label="measured 1/(n0 beta(1,1))")
    a2.plot(x, [half / r["peri_with_transient"] for r in table], "--", color="tab:blue", label="perikinetic alone")
    a2.plot(x, [half / max(r["ortho"], 1e-3) for r in table], ":", color="tab:red", label="orthokinetic alone")
    a2.plot(x, [half / (r["peri_with_transient"] + r["ortho"]) for r in table], "-", color="0.5", label="sum of the rates")
    a2.set_xscale("log")
    a2.set_yscale("log")
    a2.set_ylim(None, 1)
    a2.set_xlabel("Pe  (leftmost: G = 0)")
    a2.set_ylabel("1/(n0 beta(1,1)) / Smoluchowski half-life")
    a2.legend(fontsize=8)
    fig.suptitle(f"Rp = {R * 1e9:.0f} nm, phi = {phi}, sticky, no lubrication or DLVO", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out} and {os.path.splitext(out)[0]}.csv")


if __name__ == "__main__":
    main()
