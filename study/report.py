#!/usr/bin/python3
"""Every number and figure of the paper-scale study, from its run folders.

    /usr/bin/python3 study/report.py [-o study/report] [--figures docs/figures]

Reads each sweep folder of study/SWEEPS (study/<sweep>/<point>/ with
scene.toml, summary.json and timeseries.csv, and <point>.cpu, the point's CPU
seconds) and writes into the output folder:
  - numbers.json: per sweep, per parameter set (the varied values but the
    seed), each quantity as mean, seed spread (sample standard deviation,
    0 for one seed), min, max and the seeds it has; the numerics check; the
    fit of log t_c against log G; the CPU time per sweep;
  - tables.md: the same as Markdown tables;
  - the numerics check's and the finite-size figures;
and into docs/figures/ the paper's figures (study/paper_figures.py) with
seed error bars, each one the study has points for.
Only finished points count (summary.json says "finished"); a sweep without
any draws nothing. The numerics check compares the `fast` runs against the
`accurate` ones of study/numerics: relative RMS difference of <R_g>(t),
n_p(t) and eta_r(t) over the run, of the steady values and of t_c, beside
the same differences between two seeds of `accurate`; the same for the
`fast_fluid25` runs (25 fluid steps per shear time).
"""
import argparse
import csv
import json
import math
import os
import re
import statistics
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import plot_paper  # noqa: E402  (Fig. 8's snapshot picture, the same as for the CPU-sized runs)
import paper_figures  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))  # the study folder (--study for another)
# Two-sided 95 % quantiles of Student's t for 1 ... 30 degrees of freedom.
T95 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
       2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042]
QUANTITIES = {  # name: (what, function of a run)
    "Rg_over_Rp": ("steady <R_g>/R_p (z-average)", lambda r: steady(r, "Rg_z") / r["Rp"]),
    "eta_r": ("steady eta_r (upper wall, window means)", lambda r: steady(r, "eta_r_window")),
    "eta_r_bulk": ("steady eta_r (bulk stress)", lambda r: steady(r, "eta_r_bulk")),
    "n_p_over_N": ("steady n_p / N", lambda r: steady(r, "n_p") / r["N"]),
    "n_w_over_N": ("steady n_w / N", lambda r: steady(r, "n_w") / r["N"]),
    "tGphi_c_N100": ("t G phi at n_p = N/100", lambda r: r["summary"]["tGphi_c"]["N/100"]),
    "tGphi_c_N3": ("t G phi at n_p = N/3", lambda r: r["summary"]["tGphi_c"]["N/3"]),
    "tGphi_f_N100": ("t G phi at n_w = N/100", lambda r: r["summary"]["tGphi_f"]["N/100"]),
    "tGphi_f_N3": ("t G phi at n_w = N/3", lambda r: r["summary"]["tGphi_f"]["N/3"]),
    "cpu_h": ("CPU hours", lambda r: r["cpu_s"] / 3600 if r["cpu_s"] else None),
    "dt_ns": ("particle step, ns", lambda r: r["scene"]["time"]["dt"] * 1e9),
}


def steady(run, key):
    value = run["summary"]["steady"].get(key, {}).get("mean")
    return math.nan if value is None else value


def read_point(folder):
    try:
        with open(os.path.join(folder, "summary.json")) as f:
            summary = json.load(f)
        with open(os.path.join(folder, "scene.toml"), "rb") as f:
            scene = tomllib.load(f)
    except FileNotFoundError:
        return None
    if summary.get("status") != "finished":
        return None
    with open(os.path.join(folder, "timeseries.csv")) as f:
        rows = list(csv.DictReader(f))
    ts = {k: np.array([float(r[k]) if r[k] != "" else math.nan for r in rows]) for k in rows[0]}
    cpu = None
    if os.path.exists(folder + ".cpu"):
        with open(folder + ".cpu") as f:
            cpu = sum(float(x) for x in f.read().split())
    return {"name": os.path.basename(folder), "dir": folder, "scene": scene, "summary": summary, "ts": ts,
            "cpu_s": cpu, "N": scene["scene"]["n_particles"], "seed": scene["scene"]["seed"],
            "G": scene["flow"]["shear_rate"], "phi": scene["scene"]["volume_fraction"],
            "Rp": scene["particles"]["radius"], "gamma": scene["particles"]["surface_energy"],
            "psi": scene["particles"]["surface_potential"], "wall": scene["walls"]["lower"],
            "gamma_w": scene["walls"]["surface_energy"]}


def read_sweep(name):
    folder = os.path.join(HERE, name)
    if not os.path.isdir(folder):
        return []
    runs = [read_point(os.path.join(folder, d)) for d in sorted(os.listdir(folder))
            if os.path.isdir(os.path.join(folder, d))]
    return [r for r in runs if r is not None]


# A figure's points below G = 1e5 run at a larger step (study/README.md) from
# a sweep file of their own, X_lowG.toml beside X.toml: the report counts
# them as X's points.
LOW_G = "_lowG"


def read_study_sweep(name):
    return read_sweep(name) + read_sweep(name + LOW_G)


def parameter_key(run):
    """The point's name without its seed: the runs that are seeds of one point."""
    return re.sub(r"(^|_)seed=\d+", "", run["name"]).strip("_") or "base"


def spread(values):
    values = [v for v in values if v is not None and math.isfinite(v)]
    if not values:
        return None
    return {"mean": statistics.fmean(values), "spread": statistics.stdev(values) if len(values) > 1 else 0.0,
            "min": min(values), "max": max(values), "seeds": len(values)}


def group(runs):
    """{parameter key: {"runs": [...], quantity: spread}} over the seeds of each point."""
    out = {}
    for r in runs:
        out.setdefault(parameter_key(r), {"runs": []})["runs"].append(r)
    for g in out.values():
        for q, (_, f) in QUANTITIES.items():
            g[q] = spread([f(r) for r in g["runs"]])
    return out


def on_grid(run, column, grid):
    t, v = run["ts"]["tGphi"], run["ts"][column]
    ok = np.isfinite(v)
    return np.interp(grid, t[ok], v[ok]) if ok.sum() > 1 else np.full_like(grid, math.nan)


def relative_rms(a, b):
    scale = np.sqrt(np.nanmean(b ** 2))
    return float(np.sqrt(np.nanmean((a - b) ** 2)) / scale) if scale > 0 else math.nan


def compare(test, ref):
    """Relative differences of test against ref: time series (RMS) and steady values."""
    end = min(test["ts"]["tGphi"][-1], ref["ts"]["tGphi"][-1])
    grid = np.linspace(0.05 * end, end, 200)
    out = {f"{c}(t)": relative_rms(on_grid(test, c, grid), on_grid(ref, c, grid)) for c in ("Rg_z", "n_p", "eta_r_window")}
    for q in ("Rg_over_Rp", "eta_r", "n_p_over_N", "tGphi_c_N100", "tGphi_c_N3"):
        a, b = QUANTITIES[q][1](test), QUANTITIES[q][1](ref)
        out[q] = None if a is None or b is None or not b else (a - b) / b
    return out


# study/numerics/<variant>, each against accurate: the study's numerics at
# the implicit tolerances it took (1e-2, then 1e-1) and with 25 fluid steps
# per shear time.
NUMERICS_VARIANTS = ("fast", "fast_tol1e-1", "fast_fluid25", "fast_dt2e-9")
# The same check at Rp = 400 nm (Figs. 2-3 and 7): against numerics/accurate_400.
NUMERICS_400 = ("accurate_400", ("fast_400", "fast_400_tol1e-1", "fast_400_dt2e-9"))
# The step of the low-G points (G < 1e5), 2e-9 and 4e-9 s, at G = 1e5 and
# Rp = 400 nm, gamma = 0.3 mJ m^-2: against fig02_03's point there (1e-9 s,
# three seeds).
STEP_CHECK_400 = (("fig02_03", "shear_rate=100000.0_surface_energy=0.0003"),
                  ("fast_400_G1e5_dt2e-9", "fast_400_G1e5_dt4e-9"))


def reference_runs(reference):
    """A numerics/<name> sweep, or (sweep, parameter key): the seeds of one study point."""
    if isinstance(reference, tuple):
        sweep, key = reference
        return sorted((r for r in read_sweep(sweep) if parameter_key(r) == key), key=lambda r: r["seed"])
    return read_sweep(f"numerics/{reference}")


def numerics_check(reference="accurate", variant_names=NUMERICS_VARIANTS):
    accurate = reference_runs(reference)
    by_seed = {r["seed"]: r for r in accurate}
    result = {"accurate_seed_spread": compare(accurate[1], accurate[0]) if len(accurate) >= 2 else None,
              "accurate_seed3_spread": compare(accurate[2], accurate[0]) if len(accurate) >= 3 else None,
              "cpu_s": {"accurate": [r["cpu_s"] for r in accurate]}}
    variants = {}
    for variant in variant_names:
        runs = read_sweep(f"numerics/{variant}")
        variants[variant] = runs
        result[f"{variant}_vs_accurate"] = {f"seed {r['seed']}": compare(r, by_seed[r["seed"]])
                                            for r in runs if r["seed"] in by_seed}
        result["cpu_s"][variant] = [r["cpu_s"] for r in runs]
        if runs and accurate and all(r["cpu_s"] for r in runs + accurate):
            result[f"cpu_ratio_accurate_over_{variant}"] = (statistics.fmean(r["cpu_s"] for r in accurate)
                                                            / statistics.fmean(r["cpu_s"] for r in runs))
    return result, variants, accurate


def slope_fit(points):
    """Least squares of log10 t_c on log10 G over (G, t_c) pairs: slope and its 95 % interval."""
    pts = [(g, t) for g, t in points if t and t > 0]
    if len(pts) < 3 or len({g for g, _ in pts}) < 2:
        return None
    x, y = np.log10([p[0] for p in pts]), np.log10([p[1] for p in pts])
    A = np.vstack([x, np.ones_like(x)]).T
    coef, res, *_ = np.linalg.lstsq(A, y, rcond=None)
    dof = len(x) - 2
    s2 = float(np.sum((y - A @ coef) ** 2)) / dof
    se = math.sqrt(s2 / float(np.sum((x - x.mean()) ** 2)))
    t = T95[dof - 1] if dof <= 30 else 1.96
    return {"slope": float(coef[0]), "ci95": [float(coef[0] - t * se), float(coef[0] + t * se)], "points": len(pts)}


def figure_views(sweeps):
    """What each figure draws: its own sweep, and the points other sweeps run
    for the same scenes (docs in the sweep files): Fig. 7's psi = 0 row is
    fig02_03 at gamma = 0.3 mJ m^-2 with fig07_psi0; Fig. 4's Rp = 125 nm is
    fig05 at phi = 0.09 and its 400 nm fig02_03 at gamma = 0.1 mJ m^-2."""
    def part(name, keep=lambda r: True):
        return {f"{name}/{k}": g for k, g in sweeps.get(name, {}).items() if keep(g["runs"][0])}
    views = dict(sweeps)
    views["fig07"] = part("fig07") | part("fig07_psi0") | part("fig02_03", lambda r: abs(r["gamma"] - 3e-4) < 1e-9)
    views["fig04"] = (part("fig04") | part("fig05", lambda r: abs(r["phi"] - 0.09) < 1e-9)
                      | part("fig02_03", lambda r: abs(r["gamma"] - 1e-4) < 1e-9))
    return {k: v for k, v in views.items() if v}


def figures(out, sweeps, variants, accurate):
    if accurate:
        fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
        for runs, style, label in [(accurate, "-", "accurate")] + [(variants[v], s, v) for v, s in
                                                                   zip(NUMERICS_VARIANTS, ("--", "-.", ":", (0, (5, 1, 1, 1))))]:
            for r in runs:
                for a, col, scale in ((ax[0], "Rg_z", 1 / r["Rp"]), (ax[1], "n_p", 1 / r["N"]), (ax[2], "eta_r_window", 1)):
                    a.plot(r["ts"]["tGphi"], r["ts"][col] * scale, linestyle=style, label=f"{label}, seed {r['seed']}")
        for a, lab in zip(ax, ("⟨R_g⟩ / R_p", "n_p / N", "η_r (wall)")):
            a.set_xlabel("t G φ")
            a.set_ylabel(lab)
        ax[0].legend(fontsize=7)
        fig.suptitle("numerics: the study's fast (100 fluid steps per shear time; implicit tolerance 1e-2 and 1e-1),"
                     " fast_fluid25 and fast_dt2e-9 against accurate"
                     " (N = 5000, G = 1e6, R_p = 125 nm)", fontsize=10)
        paper_figures.save(fig, out, "numerics_fast_vs_accurate.png")
    fs = sweeps.get("finite_size", {}) | sweeps.get("finite_size_large", {})
    if fs:
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for g in sorted(fs.values(), key=lambda g: g["runs"][0]["N"]):
            for r in g["runs"]:
                ax.plot(r["ts"]["tGphi"], r["ts"]["Rg_z"] / r["Rp"], label=f"N = {r['N']}, seed {r['seed']}")
        ax.set_xlabel("t G φ")
        ax.set_ylabel("⟨R_g⟩ / R_p")
        ax.legend(fontsize=7)
        ax.set_title("finite size: the base case at G = 1e5")
        paper_figures.save(fig, out, "finite_size_rg.png")


def table(name, groups):
    cols = [q for q in QUANTITIES if any(g[q] for g in groups.values())]
    lines = [f"### {name}", "", "| point | seeds | " + " | ".join(cols) + " |", "|---|---|" + "---|" * len(cols)]
    def natural(item):  # numbers in the name compare as numbers
        parts = re.split(r"([0-9]+(?:\.[0-9]*)?(?:e[-+]?[0-9]+)?)", item[0])
        return [(0, float(x), "") if i % 2 else (1, 0.0, x) for i, x in enumerate(parts)]
    for key, g in sorted(groups.items(), key=natural):
        cells = []
        for q in cols:
            s = g[q]
            cells.append("–" if not s else f"{s['mean']:.4g} ± {s['spread']:.2g}")
        lines.append(f"| {key} | {len(g['runs'])} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def numerics_table(numerics, variant_names=NUMERICS_VARIANTS, title="Numerics: against accurate", reference="accurate"):
    """Relative differences against the reference, in %, beside its seed-to-seed difference."""
    cols = ["Rg_z(t)", "n_p(t)", "eta_r_window(t)", "Rg_over_Rp", "n_p_over_N", "eta_r", "tGphi_c_N100"]
    lines = [f"## {title} (relative difference, %; (t): RMS over the run)", "",
             "| run | " + " | ".join(cols) + f" | {reference} CPU / its CPU |", "|---|" + "---|" * (len(cols) + 1)]
    rows = [(f"{v}, {seed}", c, numerics.get(f"cpu_ratio_accurate_over_{v}")) for v in variant_names
            for seed, c in numerics.get(f"{v}_vs_accurate", {}).items()]
    if numerics.get("accurate_seed_spread"):
        rows.append((f"{reference} seed 2 against seed 1", numerics["accurate_seed_spread"], None))
    if numerics.get("accurate_seed3_spread"):
        rows.append((f"{reference} seed 3 against seed 1", numerics["accurate_seed3_spread"], None))
    for name, c, ratio in rows:
        cells = ["–" if c.get(k) is None else f"{100 * c[k]:.1f}" if k.endswith("(t)") else f"{100 * c[k]:+.1f}"
                 for k in cols]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {'–' if ratio is None else f'{ratio:.1f}'} |")
    return "\n".join(lines) + "\n\n"


def main():
    global HERE
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-o", "--out", default=None, help="output folder (default STUDY/report)")
    ap.add_argument("--study", default=None, help="the study folder (default: this script's)")
    ap.add_argument("--figures", default=None, help="the paper's figures (default: docs/figures beside STUDY)")
    args = ap.parse_args()
    HERE = os.path.abspath(args.study or HERE)
    args.out = args.out or os.path.join(HERE, "report")
    args.figures = args.figures or os.path.join(HERE, "..", "docs", "figures")
    os.makedirs(args.out, exist_ok=True)
    os.makedirs(args.figures, exist_ok=True)
    with open(os.path.join(HERE, "SWEEPS")) as f:
        names = [w[:-len(".toml")] for line in f if not line.startswith("#") for w in line.split()]
    numerics, variants, accurate = numerics_check()
    numerics_400, variants_400, accurate_400 = numerics_check(*NUMERICS_400)
    step_400, step_variants_400, _ = numerics_check(*STEP_CHECK_400)
    sweeps = {n: group(read_study_sweep(n)) for n in names if not n.startswith("numerics/") and not n.endswith(LOW_G)}
    sweeps = {n: g for n, g in sweeps.items() if g}
    numbers = {"numerics": numerics, "sweeps": {}, "cpu_hours": {}}
    for n, groups in sweeps.items():
        numbers["sweeps"][n] = {k: {q: g[q] for q in QUANTITIES} for k, g in groups.items()}
        numbers["cpu_hours"][n] = sum(r["cpu_s"] or 0 for g in groups.values() for r in g["runs"]) / 3600
    numbers["cpu_hours"]["numerics"] = sum(r["cpu_s"] or 0 for r in sum(variants.values(), accurate)
                                           + sum(variants_400.values(), accurate_400)
                                           + sum(step_variants_400.values(), [])) / 3600
    numbers["numerics_400"] = numerics_400
    numbers["step_check_400_G1e5"] = step_400
    figure_sets = figure_views(sweeps)
    if figure_sets.get("fig07"):
        f7 = figure_sets["fig07"]
        for psi in sorted({r["psi"] for g in f7.values() for r in g["runs"]}):
            pts = [(r["G"], r["summary"]["t_c"]["N/100"]) for g in f7.values() for r in g["runs"] if r["psi"] == psi]
            numbers.setdefault("t_c_slope_vs_G", {})[f"psi={psi:g}"] = slope_fit(pts)
    # Fig. 8: the final states of the kept snapshots (fig08_09_10*.keep_snapshots),
    # the lowest and the highest G that have one; their counts go to numbers.json.
    if figure_sets.get("fig08_09_10"):
        pictured = [r for g in figure_sets["fig08_09_10"].values() for r in g["runs"]
                    if os.path.exists(os.path.join(r["dir"], "snapshots.h5"))]
        plot_paper.fig08(pictured, args.figures, numbers)
    with open(os.path.join(args.out, "numbers.json"), "w") as f:
        json.dump(numbers, f, indent=1, sort_keys=True)
    with open(os.path.join(args.out, "tables.md"), "w") as f:
        f.write("# The paper-scale study: numbers (written by study/report.py)\n\n")
        f.write(numerics_table(numerics, title="Numerics at Rp = 125 nm: against accurate"))
        f.write(numerics_table(numerics_400, NUMERICS_400[1], "Numerics at Rp = 400 nm: against accurate_400"))
        f.write(numerics_table(step_400, STEP_CHECK_400[1], "The step of the low-G points, at G = 1e5 and Rp = 400 nm:"
                               " against 1e-9 s (fig02_03, gamma = 0.3 mJ m^-2)", reference="1e-9 s"))
        f.write("## CPU hours per sweep (a figure's X_lowG points counted in X)\n\n"
                + "".join(f"- {n}: {h:.2f}\n" for n, h in numbers["cpu_hours"].items())
                + f"- **all finished points: {sum(numbers['cpu_hours'].values()):.2f}**\n")
        f.write("\n## Points (mean ± seed spread)\n\n")
        for n, groups in sweeps.items():
            f.write(table(n, groups) + "\n")
    figures(args.out, figure_sets, variants, accurate)
    paper_figures.draw(figure_sets, args.figures, numbers.get("t_c_slope_vs_G", {}))
    print(f"wrote {args.out}: {sum(len(g) for g in sweeps.values())} parameter sets in {len(sweeps)} sweeps")


if __name__ == "__main__":
    main()
