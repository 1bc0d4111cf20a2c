#!/usr/bin/env python3
"""Fouling measures of a run against a reference run (the adhesive-wall point of
perf/paper_front.sh): n_w(t) (RMS of (n_w - n_w,ref)/N over the reference's
output rows), steady n_w, ⟨R_g⟩ and n_p (means over the last 30 % of the
common tGφ range), t_f (first tGφ at which n_w reaches N/100 and N/3) and the
CPU-time ratio.

  perf/fouling_point.py REF_RUN RUN     (run folders with timeseries.csv, summary.json, cpu_s)
"""
import csv, json, math, os, sys


def load(run):
    rows = list(csv.DictReader(open(os.path.join(run, "timeseries.csv"))))
    col = lambda k: [float(r[k]) for r in rows]
    d = {"t": col("tGphi"), "n_w": col("n_w"), "n_p": col("n_p"), "rg": col("Rg_z")}
    d["N"] = json.load(open(os.path.join(run, "summary.json")))["n_particles"]
    cpu = os.path.join(run, "cpu_s")
    d["cpu"] = float(open(cpu).read()) if os.path.exists(cpu) else float("nan")
    return d


def at(t, ts, ys):  # linear interpolation
    for i in range(1, len(ts)):
        if ts[i] >= t:
            w = (t - ts[i - 1]) / (ts[i] - ts[i - 1]) if ts[i] > ts[i - 1] else 0.0
            return ys[i - 1] + w * (ys[i] - ys[i - 1])
    return ys[-1]


def first_reaching(d, level):
    for t, n in zip(d["t"], d["n_w"]):
        if n >= level:
            return t
    return None


def steady(d, key, t_max):
    vals = [y for t, y in zip(d["t"], d[key]) if 0.7 * t_max <= t <= t_max]
    return sum(vals) / len(vals)


def rel(a, b):
    return "–" if a is None or b is None or b == 0 else f"{100 * (a - b) / b:+.1f} %"


ref, run = load(sys.argv[1]), load(sys.argv[2])
t_max = min(ref["t"][-1], run["t"][-1])
rows = [i for i, t in enumerate(ref["t"]) if t <= t_max + 1e-9]
N = ref["N"]
rms_nw = math.sqrt(sum(((at(ref["t"][i], run["t"], run["n_w"]) - ref["n_w"][i]) / N) ** 2 for i in rows) / len(rows))
print(f"tGphi range 0-{t_max:.2f}, N = {N}; cost ratio ref/run = {ref['cpu'] / run['cpu']:.2f}x "
      f"({ref['cpu']:.0f} s / {run['cpu']:.0f} s CPU)")
print(f"n_w(t) RMS / N: {100 * rms_nw:.2f} %")
for key, name in (("n_w", "steady n_w"), ("n_p", "steady n_p"), ("rg", "steady Rg")):
    a, b = steady(run, key, t_max), steady(ref, key, t_max)
    print(f"{name}: {a:.4g} against {b:.4g} ({rel(a, b)})")
for frac, label in ((0.01, "N/100"), (1 / 3, "N/3")):
    a, b = first_reaching(run, frac * N), first_reaching(ref, frac * N)
    fmt = lambda x: "not reached" if x is None else f"{x:.3f}"
    print(f"t_f({label}) in tGphi: {fmt(a)} against {fmt(b)} ({rel(a, b)})")
