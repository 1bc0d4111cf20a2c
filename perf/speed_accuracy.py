#!/usr/bin/env python3
"""Error table and Pareto plot of the speed-accuracy study (perf/speed_accuracy.sh).

Usage: speed_accuracy.py OUTDIR   (reads OUTDIR/runs.tsv and OUTDIR/<run>/)
Writes OUTDIR/table.md and OUTDIR/pareto.png.

Errors are against the run `ref`, with the measures of perf/run_errors.py
(<R_g>(t), n_p(t), steady <R_g> and n_p, t_c, steady eta_r).
`ref_seed2` (same settings, another seed) gives the chaotic seed-to-seed spread
that any variant is judged against: the trajectories diverge, so errors below
that spread are not distinguishable from noise.
All runs are two-way coupled except `one_way` and `preset_fast_one_way`;
`base` carries the accurate preset's numerics, `preset_fast` the fast
preset's, and both are also compared with each other (the presets' claim).
Precision runs (`float*` from FLOAT_EXE, `mixed*` from MIXED_EXE) are also compared with their double
twin at the same knobs (float vs base, float_ref vs ref, float_fast vs
preset_fast), which isolates the rounding error; `tol_float_floor` is double
at the implicit tolerance that a float build raises 1e-10 to (16 float
epsilons), so float vs tol_float_floor leaves only the rounding.
"""
import math, sys, os

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_errors import errors, eta_err, load_run, pct, steady_eta, t_crit  # noqa: E402

out = sys.argv[1]


def load(name):
    return load_run(os.path.join(out, name))


runs = [l.rstrip("\n").split("\t") for l in open(os.path.join(out, "runs.tsv")) if l.strip()]
data = {name: load(name) for name, *_ in runs}
ref = data["ref"]
base_cost = None
table = []
for name, knob, cpu, _sets in runs:
    d = data[name]
    cost = float(cpu) / d["t_end_us"]
    if name == "base":
        base_cost = cost
    e = errors(d, ref) if name != "ref" else None
    table.append((name, knob, cost, e, d))
spread = errors(data["ref_seed2"], ref)

lines = ["| run | knob changed | CPU s / sim µs | vs base | ⟨R_g⟩(t) RMS rel | n_p(t) RMS / N | steady ⟨R_g⟩ | steady n_p | t_c(N/100) | steady η_r | range tGφ | status |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|"]
for name, knob, cost, e, d in table:
    st = "ok" if d["status"] == "finished" else d["status"][:40]
    if e is None:
        eta = f"η_r {steady_eta(d):.3f}" if d["eta"] else "–"
        lines.append(f"| {name} | {knob} | {cost:.2f} | {base_cost / cost:.2f}× | – | – | – | – | – | {eta} | 0–{d['t'][-1]:.2f} | {st} |")
        continue
    lines.append(f"| {name} | {knob} | {cost:.2f} | {base_cost / cost:.2f}× | {pct(e['rg_t'])} | {pct(e['np_t'])} | "
                 f"{pct(e['rg_s'])} | {pct(e['np_s'])} | {pct(e['tc'])} | "
                 f"{pct(eta_err(d, ref)) if d['eta'] and ref['eta'] else '–'} | 0–{e['t_max']:.2f} | {st} |")
r = ref
lines.append("")
lines.append(f"Reference (`ref`): steady ⟨R_g⟩ = {sum(r['rg'][-int(0.3*len(r['rg'])):]) / int(0.3*len(r['rg'])):.4g} m, "
             f"t_c(N/100) at tGφ = {t_crit(r, r['N'] / 100, r['t'][-1])}, final n_p = {r['np'][-1]:.0f} of {r['N']}. "
             f"Seed spread (`ref_seed2` vs `ref`): ⟨R_g⟩(t) {pct(spread['rg_t'])}, n_p(t) {pct(spread['np_t'])}, "
             f"steady ⟨R_g⟩ {pct(spread['rg_s'])}, steady n_p {pct(spread['np_s'])}, t_c {pct(spread['tc'])}.")
open(os.path.join(out, "table.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for name, knob, cost, e, d in table:
        if e is None:
            ax.axvline(cost, color="grey", ls=":", lw=1)
            ax.annotate("ref (dt 5e-11)", (cost, 0.3), rotation=90, fontsize=7, color="grey")
            continue
        err = max(x for x in (e["rg_s"], e["np_s"], e["tc"] if e["tc"] is not None else 0.0) if not math.isnan(x))
        ax.scatter(cost, max(err, 1e-4), color="C3" if name == "ref_seed2" else ("C2" if name.startswith("preset") else
                                                                                 ("C1" if name.startswith("float") else
                                                                                  ("C4" if name.startswith("mixed") else "C0"))))
        ax.annotate(name, (cost, max(err, 1e-4)), fontsize=7, xytext=(3, 3), textcoords="offset points")
    s_err = max(x for x in (spread["rg_s"], spread["np_s"], spread["tc"] or 0.0) if not math.isnan(x))
    ax.axhline(s_err, color="C3", ls="--", lw=1, label=f"seed-to-seed spread ({100 * s_err:.0f}%)")
    ax.axhline(0.05, color="k", ls=":", lw=1, label="5%")
    ax.set_xscale("log"); ax.set_yscale("log")
    ax.set_xlabel("CPU s per simulated µs (1 OpenMP thread)")
    ax.set_ylabel("max rel. error: steady ⟨R_g⟩, steady n_p, t_c(N/100)")
    ref_scene = load("ref")["s"]
    ax.set_title(f"coagflow speed–accuracy, N={ref_scene['n_particles']}, "
                 f"{os.environ.get('SCENE_TITLE', 'φ=0.09, G=1e6, γ=1e-4, two-way')}")
    ax.legend(fontsize=8)
    fig.tight_layout(); fig.savefig(os.path.join(out, "pareto.png"), dpi=120)
except ImportError as exc:
    print("no matplotlib:", exc)

# The presets against each other: `base` is the accurate preset's numerics
# on the study scene, `preset_fast*` the fast presets'.
c = {name: cost for name, _k, cost, _e, _d in table}
if "base" in data:
    for fast in ("preset_fast", "preset_fast_one_way"):
        if fast not in data:
            continue
        for label in ("base", "ref"):
            e = errors(data[fast], data[label])
            eta = eta_err(data[fast], data[label])
            msg = (f"{fast} vs {label}: {c['base'] / c[fast]:.2f}× cheaper than accurate (base); "
                   f"⟨R_g⟩(t) {pct(e['rg_t'])}, n_p(t) {pct(e['np_t'])}, steady ⟨R_g⟩ {pct(e['rg_s'])}, "
                   f"steady n_p {pct(e['np_s'])}, t_c {pct(e['tc'])}, steady η_r {pct(eta)}")
            print(msg); open(os.path.join(out, "table.md"), "a").write("\n" + msg + "\n")

# The presets' cost ratio from the alternating runs (ratios.tsv: rounds of
# base, then each preset): the median over the rounds of base / preset in
# the same round, which the machine's drift over minutes does not bias.
ratio_file = os.path.join(out, "ratios.tsv")
if os.path.exists(ratio_file):
    rounds, by = [], {}
    for line in open(ratio_file):
        if not line.strip():
            continue
        name, cpu = line.split("\t")
        if name == "base":
            rounds.append({})
        if rounds:
            rounds[-1][name] = float(cpu)
        by.setdefault(name, []).append(float(cpu))

    def median(xs):
        xs = sorted(xs)
        k = len(xs)
        return 0.5 * (xs[(k - 1) // 2] + xs[k // 2])

    parts = [f"{k} {', '.join(f'{x:.2f}' for x in v)}" for k, v in by.items()]
    ratios = []
    for k in by:
        if k == "base":
            continue
        rs = [r["base"] / r[k] for r in rounds if "base" in r and k in r]
        if rs:
            ratios.append(f"base/{k} = {median(rs):.2f}× (per round: {', '.join(f'{x:.2f}' for x in rs)})")
    msg = ("Side by side (alternating runs, CPU s per run, in order): " + "; ".join(parts) +
           ". Median over the rounds of the cost ratio: " + "; ".join(ratios))
    print(msg); open(os.path.join(out, "table.md"), "a").write("\n" + msg + "\n")

# Precision: each float run against its double twin (same knobs, same seed).
# tol_float_floor: double at the implicit tolerance a float build is raised to.
TWINS = [("float", "base"), ("float", "tol_float_floor"), ("tol_float_floor", "base"),
         ("float_ref", "ref"), ("float_fast", "preset_fast"),
         ("mixed", "base"), ("mixed", "tol_float_floor"), ("mixed_ref", "ref"), ("mixed_fast", "preset_fast"),
         ("mixed", "float"), ("mixed_fast", "float_fast")]
for fl, dbl in TWINS:
    if fl not in data or dbl not in data:
        continue
    e = errors(data[fl], data[dbl])
    msg = (f"{fl} vs {dbl}: cost {c[fl]:.2f} vs {c[dbl]:.2f} CPU s/µs (cost ratio {dbl}/{fl} = {c[dbl] / c[fl]:.2f}); "
           f"⟨R_g⟩(t) {pct(e['rg_t'])}, n_p(t) {pct(e['np_t'])}, steady ⟨R_g⟩ {pct(e['rg_s'])}, "
           f"steady n_p {pct(e['np_s'])}, t_c {pct(e['tc'])}, range tGφ 0–{e['t_max']:.2f}, status {data[fl]['status']}")
    print(msg); open(os.path.join(out, "table.md"), "a").write("\n" + msg + "\n")
