#!/usr/bin/env python3
"""The study's points, cheapest first: one line a point, "SWEEP OUT NAME COST",
COST the point's particle-steps N * end_tGphi / (G phi dt) (the cost of a run
goes about as that; clusters add to it).

usage: queue.py COAGFLOW SWEEP.toml...
The names come from `COAGFLOW sweep SWEEP --list` (their order is the grid's
over the [vary] keys in sorted order, as the TOML reader gives them, the
first key fastest; "zip" mode: all keys together), the values from the sweep
file and its base scene.
"""
import itertools
import os
import re
import subprocess
import sys
import tomllib


def scene_value(scene, dotted, default):
    section, key = dotted.split(".")
    return scene.get(section, {}).get(key, default)


def named_values(name, keys):
    """The values a point's folder name gives its keys (key=value joined by _)."""
    shorts = [k.split(".", 1)[1] for k in keys]
    pattern = "_".join(f"{re.escape(short)}=(.*)" for short in shorts)
    match = re.fullmatch(pattern, name)
    if not match:
        return None
    out = []
    for text in match.groups():
        try:
            out.append(float(text))
        except ValueError:
            out.append(text)
    return out


def points(coagflow, sweep):
    with open(sweep, "rb") as f:
        plan = tomllib.load(f)
    with open(os.path.join(os.path.dirname(sweep), plan["base"]), "rb") as f:
        base = tomllib.load(f)
    names = subprocess.run([coagflow, "sweep", sweep, "--list"], check=True, capture_output=True,
                           text=True).stdout.split()
    vary = plan.get("vary", {})
    keys = sorted(vary)
    columns = [vary[k] for k in keys]
    if plan.get("mode", "grid") == "zip":
        combos = list(zip(*columns))
    else:  # the first key varies fastest
        combos = [tuple(reversed(c)) for c in itertools.product(*reversed(columns))]
    if len(combos) != len(names):
        sys.exit(f"{sweep}: {len(names)} points listed, {len(combos)} in the file")
    for name, combo in zip(names, combos):
        if named_values(name, keys) != [str(v) if isinstance(v, str) else float(v) for v in combo]:
            sys.exit(f"{sweep}: point {name} is not {dict(zip(keys, combo))}: the enumeration differs from coagflow's")
        values = dict(plan.get("set", {}))
        values.update(zip(keys, combo))
        get = lambda k, d: values.get(k, scene_value(base, k, d))
        n = get("scene.n_particles", 5000)
        cost = n * get("time.end_tGphi", 3.57) / (get("flow.shear_rate", 1e5) * get("scene.volume_fraction", 0.09)
                                                   * get("time.dt", 1e-10))
        yield name, cost


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    coagflow, sweeps = sys.argv[1], sys.argv[2:]
    queue = [(cost, sweep, name) for sweep in sweeps for name, cost in points(coagflow, sweep)]
    for cost, sweep, name in sorted(queue, key=lambda q: q[0]):
        print(sweep, sweep[:-len(".toml")], name, f"{cost:.4g}")


if __name__ == "__main__":
    main()
