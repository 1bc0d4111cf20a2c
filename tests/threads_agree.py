#!/usr/bin/env python3
"""What the thread count changes (docs/determinism.md):
  - an explicit one-way run at 1, 2 and 4 threads ends in the same bits
    (every checkpoint array) with the same counts in every time-series row;
  - implicit and two-way runs, run twice at 4 threads, end in the same bits;
  - an implicit run at 1 and at 4 threads agrees to round-off, not to the
    bit (its dot products are parallel sums): the positions differ by less
    than 1e-9 particle radii after the run;
  - a Brownian run (brownian.enabled, implicit) keeps the same contract:
    the same bits twice at 4 threads, round-off between 1 and 4 threads,
    and stopped half-way and resumed it ends in the uninterrupted run's bits
    (its random numbers are keyed by seed, step and ids, not drawn from a
    generator's state).
The scene coagulates and fouls (contacts form and break, particles hold to
the adhesive wall). The time series' sums (kinetic energy, R_g) are
diagnostics summed per thread and are not compared; the counts are.

usage: threads_agree.py COAGFLOW WORK_DIR
"""
import os
import subprocess
import sys

import numpy as np

from run_support import STICKY_R, checkpoint_arrays, checkpoint_differences, run, sticky_fouling_scene, \
    timeseries_rows

EXPLICIT = ['flow.coupling="one-way"', 'time.integrator="explicit"', "time.dt=2.5e-11", "time.end_tGphi=0.1"]
IMPLICIT = ['flow.coupling="one-way"', "time.end_tGphi=0.1"]
TWO_WAY = ['flow.coupling="two-way"', "time.end_tGphi=0.04"]
BROWNIAN = IMPLICIT + ["brownian.enabled=true", "brownian.temperature=3000"]
COUNTS = ["step", "t", "n_clusters", "n_p", "n_w", "largest_cluster", "neighbor_rebuilds", "wall_contacts",
          "cg_iterations"]


def counts(run_dir):
    return [[row[c] for c in COUNTS] for row in timeseries_rows(run_dir)]


def same_bits(a, b):
    differ = checkpoint_differences(a, b)
    if counts(a) != counts(b):
        differ.append("timeseries counts")
    return differ


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    exe, work = sys.argv[1:]
    scene = sticky_fouling_scene(work)
    failures = []

    def expect_same(what, a, b):
        differ = same_bits(a, b)
        print(f"{what}: " + ("same bits" if not differ else "DIFFERENT in " + ", ".join(differ)))
        if differ:
            failures.append(what)

    runs = {t: run(exe, scene, os.path.join(work, f"explicit.{t}"), t, EXPLICIT) for t in (1, 2, 4)}
    expect_same("explicit, 1 against 2 threads", runs[1], runs[2])
    expect_same("explicit, 1 against 4 threads", runs[1], runs[4])
    for name, sets in (("implicit", IMPLICIT), ("two-way", TWO_WAY)):
        a = run(exe, scene, os.path.join(work, f"{name}.4a"), 4, sets)
        b = run(exe, scene, os.path.join(work, f"{name}.4b"), 4, sets)
        expect_same(f"{name}, twice at 4 threads", a, b)
    one = run(exe, scene, os.path.join(work, "implicit.1"), 1, IMPLICIT)
    four = os.path.join(work, "implicit.4a")
    x1, x4 = checkpoint_arrays(one)["real/particles/x"], checkpoint_arrays(four)["real/particles/x"]
    worst = float(np.max(np.abs(x1 - x4))) / STICKY_R
    print(f"implicit, 1 against 4 threads: positions differ by at most {worst:.2e} R")
    if not worst < 1e-9:
        failures.append("implicit across thread counts beyond round-off")
    a = run(exe, scene, os.path.join(work, "brownian.4a"), 4, BROWNIAN)
    b = run(exe, scene, os.path.join(work, "brownian.4b"), 4, BROWNIAN)
    expect_same("brownian, twice at 4 threads", a, b)
    x1 = checkpoint_arrays(run(exe, scene, os.path.join(work, "brownian.1"), 1, BROWNIAN))["real/particles/x"]
    x4 = checkpoint_arrays(a)["real/particles/x"]
    worst = float(np.max(np.abs(x1 - x4))) / STICKY_R
    print(f"brownian, 1 against 4 threads: positions differ by at most {worst:.2e} R")
    if not worst < 1e-9:
        failures.append("brownian across thread counts beyond round-off")
    quiet = checkpoint_arrays(os.path.join(work, "implicit.4a"))["real/particles/x"]
    if not float(np.max(np.abs(x4 - quiet))) / STICKY_R > 1e-6:
        failures.append("the Brownian run did not move the particles off the quiet run's paths")
    steps = int(timeseries_rows(a)[-1]["step"])
    split = run(exe, scene, os.path.join(work, "brownian.split"), 4, BROWNIAN + [f"time.max_steps={steps // 2}"])
    env = dict(os.environ, OMP_NUM_THREADS="4", OMP_PROC_BIND="false")
    done = subprocess.run([exe, "resume", split, "--set", "time.max_steps=0"], env=env, capture_output=True, text=True)
    if done.returncode != 0:
        failures.append(f"resume of the Brownian run exited {done.returncode}: {done.stderr.strip()}")
    else:
        expect_same("brownian, stopped half-way and resumed against uninterrupted", a, split)
    last = timeseries_rows(runs[1])[-1]
    if float(last["n_p"]) == 0 or float(last["n_w"]) == 0:
        failures.append("the scene must end with clusters and particles on the wall")
    for line in failures:
        print("FAIL:", line)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
