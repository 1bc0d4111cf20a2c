#!/usr/bin/python3
"""What of the study is left, and what it would cost on this machine.

    /usr/bin/python3 study/remaining.py [COAGFLOW] [-o study/report/remaining.md]

For every sweep of study/SWEEPS: the points finished and their CPU hours
(FILE/<point>.cpu), and the points not finished with an estimate of their
CPU hours. A point's cost goes about as its particle-steps
N * end_tGphi / (G phi dt) (study/queue.py); the estimate takes the CPU seconds
per particle-step of the finished point of the same figure (X and X_lowG
together) nearest in G, or of the whole study where the figure has none. Below
the shear rates run the clusters grow larger, so the estimate is a floor.
"""
import argparse
import importlib.util
import json
import math
import os
import statistics
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
# study/queue.py by its path: on sys.path its name would shadow Python's own queue module.
_spec = importlib.util.spec_from_file_location("study_queue", os.path.join(HERE, "queue.py"))
study_queue = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(study_queue)

LOW_G = "_lowG"


def figure_of(sweep):
    return sweep[:-len(LOW_G)] if sweep.endswith(LOW_G) else sweep


def point_state(folder):
    """(finished, CPU seconds or None) of one point folder."""
    cpu = None
    if os.path.exists(folder + ".cpu"):
        with open(folder + ".cpu") as f:
            cpu = sum(float(x) for x in f.read().split())
    try:
        with open(os.path.join(folder, "summary.json")) as f:
            finished = json.load(f).get("status") == "finished"
    except FileNotFoundError:
        finished = False
    return finished, cpu


def shear_rate(sweep_file, name):
    """The point's G: from its name where the sweep varies it, else from the sweep's [set] or its base scene."""
    for part in name.split("_"):
        if part.startswith("rate="):
            return float(part[len("rate="):])
    with open(sweep_file, "rb") as f:
        plan = tomllib.load(f)
    if "flow.shear_rate" in plan.get("set", {}):
        return float(plan["set"]["flow.shear_rate"])
    with open(os.path.join(os.path.dirname(sweep_file), plan["base"]), "rb") as f:
        return float(tomllib.load(f).get("flow", {}).get("shear_rate", math.nan))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("coagflow", nargs="?", default=os.path.join(HERE, "..", "build", "openmp", "coagflow"))
    ap.add_argument("-o", "--out", default=os.path.join(HERE, "report", "remaining.md"))
    args = ap.parse_args()
    with open(os.path.join(HERE, "SWEEPS")) as f:
        sweeps = [w[:-len(".toml")] for line in f if not line.startswith("#") for w in line.split()]
    rows = []  # (sweep, name, G, particle-steps, finished, cpu_s)
    for sweep in sweeps:
        sweep_file = os.path.join(HERE, sweep + ".toml")
        for name, cost in study_queue.points(args.coagflow, sweep_file):
            finished, cpu = point_state(os.path.join(HERE, sweep, name))
            rows.append((sweep, name, shear_rate(sweep_file, name), cost, finished, cpu))
    rates = {}  # figure: [(G, CPU s per particle-step)]
    for sweep, _, G, cost, finished, cpu in rows:
        if finished and cpu:
            rates.setdefault(figure_of(sweep), []).append((G, cpu / cost))
    overall = statistics.median(r for rs in rates.values() for _, r in rs) if rates else math.nan

    def rate_for(sweep, G):
        known = rates.get(figure_of(sweep))
        if not known:
            return overall
        with_G = [(g, r) for g, r in known if g > 0]
        if not with_G or not G > 0:
            return statistics.median(r for _, r in known)
        nearest = min(abs(math.log(g / G)) for g, _ in with_G)
        return statistics.median(r for g, r in with_G if abs(abs(math.log(g / G)) - nearest) < 1e-9)

    lines = ["# The study: what is finished and what is left (written by study/remaining.py)", "",
             "CPU hours on this machine (one OpenMP thread a point). \"Left\": the points not finished, their cost",
             "estimated from the CPU seconds per particle-step of the same figure's finished point nearest in G",
             "(a floor below the shear rates run: larger clusters cost more a step).", "",
             "| sweep | finished | their CPU-h | left | estimated CPU-h left | left, by G (points: CPU-h) |",
             "|---|---:|---:|---:|---:|---|"]
    total_done = total_left = 0.0
    for sweep in sweeps:
        mine = [r for r in rows if r[0] == sweep]
        done = [r for r in mine if r[4]]
        left = [r for r in mine if not r[4]]
        done_h = sum(r[5] or 0 for r in done) / 3600
        by_G = {}
        for _, _, G, cost, _, _ in left:
            n, h = by_G.get(G, (0, 0.0))
            by_G[G] = (n + 1, h + cost * rate_for(sweep, G) / 3600)
        left_h = sum(h for _, h in by_G.values())
        total_done += done_h
        total_left += left_h
        detail = ", ".join(f"{G:g} ({n}: {h:.2f})" for G, (n, h) in sorted(by_G.items(), key=lambda item: -item[0]))
        lines.append(f"| {sweep} | {len(done)} | {done_h:.2f} | {len(left)} | {left_h:.2f} | {detail or '–'} |")
    lines += ["", f"In all: {total_done:.1f} CPU-h finished, about {total_left:.0f} CPU-h left"
              f" (about {total_left / 2:.0f} h of this 2-core machine)."]
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {args.out}: {total_done:.1f} CPU-h finished, about {total_left:.0f} left")


if __name__ == "__main__":
    main()
