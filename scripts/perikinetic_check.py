#!/usr/bin/python3
"""Singlet collisions of a perikinetic run against Smoluchowski (docs/physics.md §10).

For particles that diffuse freely (Stokes-Einstein D = kT / (6 pi eta Rp),
no hydrodynamic interaction, no forces) and stick on contact, two singlets
collide at the rate per pair
    beta(t) = 4 pi D12 Rc [1 + Rc / sqrt(pi D12 t)],  D12 = 2 D, Rc = 2 Rp,
(Smoluchowski 1917; 4 pi D12 Rc = 8 kT / (3 eta)), from an initially
uniform pair distribution. The expected number of singlet-singlet
collisions is the sum over the intervals between events.csv's rows of
N1 (N1 - 1) / 2 / V times the integral of beta, with the run's own N1(t);
the observed number is the rows `aggregation 1;1`. Prints both, their
ratio and its Poisson standard error; exit 1 if the ratio is more than
10 % from 1.

usage: scripts/perikinetic_check.py RUN_DIR
"""
import csv
import json
import math
import os
import sys


def singlet_replay(run, n, rc, d12, t_end):
    """Replays a run's events.csv from n free singles and returns
    (exposure, weighted, observed): the singlet pairs' exposure
    sum N1 (N1 - 1) / 2 dt (s), the same with Smoluchowski's transient factor
    1 + Rc / sqrt(pi D12 t) integrated exactly over each interval, and the
    singlet-singlet collisions (rows `aggregation 1;1`)."""
    def transient(t1, t2):
        return (t2 - t1) + 2 * rc / math.sqrt(math.pi * d12) * (math.sqrt(t2) - math.sqrt(t1))

    singles, t_last, exposure, weighted, observed = n, 0.0, 0.0, 0.0, 0

    def expose(t):
        nonlocal exposure, weighted, t_last
        pairs = singles * (singles - 1) / 2
        exposure += pairs * (t - t_last)
        weighted += pairs * transient(t_last, t)
        t_last = t

    with open(os.path.join(run, "events.csv")) as f:
        for e in csv.DictReader(f):
            expose(float(e["t"]))
            before = [int(x) for x in e["sizes_before"].split(";")] if e["sizes_before"] else []
            after = [int(x) for x in e["sizes_after"].split(";")] if e["sizes_after"] else []
            if e["kind"] == "aggregation" and sorted(before)[:2] == [1, 1]:
                observed += 1
            if e["kind"] in ("aggregation", "breakage", "erosion"):
                singles += after.count(1) - before.count(1)
    expose(t_end)
    return exposure, weighted, observed


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    run = sys.argv[1]
    with open(os.path.join(run, "summary.json")) as f:
        s = json.load(f)
    scene = s["scene"]
    n, volume = s["n_particles"], s["box_m"] ** 3
    rp, eta = scene["particles"]["radius"], scene["flow"]["viscosity"]
    kt = 1.380649e-23 * scene["brownian"]["temperature"]
    t_end = s["steps"] * scene["time"]["dt"]
    d12 = 2 * kt / (6 * math.pi * eta * rp)
    rc = 2 * rp
    beta0 = 4 * math.pi * d12 * rc
    _, weighted, observed = singlet_replay(run, n, rc, d12, t_end)
    expected = beta0 / volume * weighted
    ratio = observed / expected
    print(f"{run}: t = {t_end:.3g} s, singlet collisions {observed}, Smoluchowski {expected:.1f} "
          f"(steady rate alone {n * (n - 1) / 2 / volume * beta0 * t_end:.1f}); "
          f"ratio {ratio:.3f} +- {ratio / math.sqrt(max(observed, 1)):.3f}")
    sys.exit(0 if abs(ratio - 1) <= 0.10 else 1)


if __name__ == "__main__":
    main()
