#!/usr/bin/env python3
"""summary.json recomputed independently from timeseries.csv (docs/outputs.md):
  - t_c(n_crit), t_f(n_crit) with output.crossing_check_steps = 0: the first
    row's t at which n_p (n_w) >= n_crit, n_crit = N/3 and N/100, null if
    never; tGphi_* = t G phi; crossing_step = t / dt;
  - steady: over the rows with t >= t_end (1 - output.steady_window), the
    mean, the population standard deviation and the count of the finite
    values of each column; window_tGphi = [t_from G phi, t_end G phi].
The run is two-way (so eta_r has values) and coagulates and fouls within it.
The time series holds 10 significant digits, the summary full doubles: they
must agree to 1e-8 relative.
Then the times resolved finer than the rows: the same run checking the counts
every particle step (crossing_check_steps = 1) gives each time at or before
the row-resolved one, and exactly the first row at or over n_crit of a third
run that writes a row every step (to just past the last crossing).

usage: summary_reference.py COAGFLOW WORK_DIR
"""
import json
import math
import os
import sys
import tomllib

from run_support import prepared_scene, run, timeseries_rows

N, PHI, R = 120, 0.2, 125e-9
# Ten particles 2 nm above the adhesive wall: van der Waals draws them onto
# it within the run, so that n_w crosses N/100 after t = 0; sixteen touching
# pairs put n_p at 32, below N/3 = 40, which the clusters' growth crosses
# within the run.
REST = """surface_energy = 1e-3
[walls]
lower = "adhesive"
surface_energy = 1e-3
[flow]
shear_rate = 1e6
coupling = "two-way"
[time]
end_tGphi = 0.6
[output]
interval_tGphi = 0.01
snapshot_interval_tGphi = 100
steady_window = 0.4
progress = false
"""
STEADY = ["Rg_z", "Rg_n", "eta_r", "eta_r_window", "n_p", "n_w", "n_clusters", "largest_cluster",
          "fractal_dimension", "asphericity"]


def close(a, b, rel=1e-8):
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= rel * max(abs(a), abs(b)) + 1e-300


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    exe, work = sys.argv[1:]
    scene = prepared_scene(work, N, PHI, R, 10, 2e-9, seed=2, doublets=16, rest=REST)
    run_dir = run(exe, scene, os.path.join(work, "summary.run"), sets=["output.crossing_check_steps=0"])
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(run_dir, "scene.toml"), "rb") as f:
        resolved = tomllib.load(f)
    rows = [{k: (float(v) if v != "" else math.nan) for k, v in r.items()} for r in timeseries_rows(run_dir)]

    n = resolved["scene"]["n_particles"]
    g_phi = resolved["flow"]["shear_rate"] * resolved["scene"]["volume_fraction"]
    window = resolved["output"]["steady_window"]
    dt = resolved["time"]["dt"]
    failures = []

    def expect(what, got, want):
        if not close(got, want):
            failures.append(f"{what}: summary.json has {got}, timeseries.csv gives {want}")

    def first_time(column, crit):
        return next((r["t"] for r in rows if r[column] >= crit), None)

    crossed = []  # the thresholds crossed after t = 0
    for key, column in (("c", "n_p"), ("f", "n_w")):
        for label, crit in (("N/3", n / 3.0), ("N/100", n / 100.0)):
            t = first_time(column, crit)
            if t is not None and t > 0:
                crossed.append(f"t_{key}[{label}]")
            expect(f"t_{key}[{label}]", summary[f"t_{key}"][label], t)
            expect(f"tGphi_{key}[{label}]", summary[f"tGphi_{key}"][label], None if t is None else t * g_phi)
            step = summary["crossing_step"][column][label]
            expect(f"crossing_step.{column}[{label}]", None if step is None else step * dt, t)

    t_end = rows[-1]["t"]
    t_from = t_end * (1 - window)
    expect("steady.window_tGphi[0]", summary["steady"]["window_tGphi"][0], t_from * g_phi)
    expect("steady.window_tGphi[1]", summary["steady"]["window_tGphi"][1], t_end * g_phi)
    finite_columns = 0
    for column in STEADY:
        values = [r[column] for r in rows if r["t"] >= t_from and math.isfinite(r[column])]
        got = summary["steady"][column]
        if got["samples"] != len(values):
            failures.append(f"steady.{column}.samples: {got['samples']}, timeseries.csv has {len(values)}")
        if not values:
            expect(f"steady.{column}.mean", got["mean"], None)
            continue
        finite_columns += 1
        mean = sum(values) / len(values)
        std = math.sqrt(max(0.0, sum((v - mean) ** 2 for v in values) / len(values)))
        expect(f"steady.{column}.mean", got["mean"], mean)
        # The summary's one-pass variance loses digits where the spread is
        # small against the mean: compare the spread on the mean's scale.
        if abs(got["std"] - std) > 1e-6 * max(abs(mean), std):
            failures.append(f"steady.{column}.std: summary.json has {got['std']}, timeseries.csv gives {std}")
    print(f"{len(rows)} rows, crossed after t = 0: {', '.join(crossed) or 'none'}; "
          f"{finite_columns} steady columns with values")
    if not {"t_c[N/3]", "t_f[N/100]"} <= set(crossed) or finite_columns < 8:
        failures.append("the run must cross n_p >= N/3 and n_w >= N/100 after t = 0 and fill the steady columns")
    failures += finer_times(exe, scene, work, summary, n, g_phi, dt)
    for line in failures:
        print("FAIL:", line)
    sys.exit(1 if failures else 0)


def finer_times(exe, scene, work, two_way_rows, n, g_phi, dt):
    """The times checked every step against rows every step (one-way: a
    two-way run writes rows only between fluid steps) and against the rows'
    in the two-way run."""
    failures = []
    names = [(f"t_{key}", column, label) for key, column in (("c", "n_p"), ("f", "n_w")) for label in ("N/3", "N/100")]

    def summary_of(run_dir):
        with open(os.path.join(run_dir, "summary.json")) as f:
            return json.load(f)

    two_way = summary_of(run(exe, scene, os.path.join(work, "two_way_every_step.run"),
                             sets=["output.crossing_check_steps=1"]))
    one_way = summary_of(run(exe, scene, os.path.join(work, "one_way_every_step.run"),
                             sets=["output.crossing_check_steps=1", 'flow.coupling="one-way"']))
    if one_way["crossing_check_steps"] != 1:
        failures.append(f"crossing_check_steps: summary.json says {one_way['crossing_check_steps']}, the run set 1")
    t_last = max(one_way[name][label] or 0.0 for name, _, label in names)
    rows_dir = run(exe, scene, os.path.join(work, "one_way_rows_every_step.run"),
                   sets=["output.crossing_check_steps=0", 'flow.coupling="one-way"',
                         f"output.interval_tGphi={dt * g_phi!r}", f"time.end_tGphi={(t_last + 3 * dt) * g_phi!r}"])
    rows = [{k: float(v) for k, v in r.items() if k in ("t", "n_p", "n_w")} for r in timeseries_rows(rows_dir)]
    finer = 0
    for name, column, label in names:
        crit = n / (3.0 if label == "N/3" else 100.0)
        got, want = one_way[name][label], next((r["t"] for r in rows if r[column] >= crit), None)
        if (got is None) != (want is None) or (got is not None and abs(got - want) > 1e-9 * dt):
            failures.append(f"one-way {name}[{label}] checked every step: {got}; the first row of a row every step: {want}")
        elif got is not None and one_way["crossing_step"][column][label] != round(got / dt):
            failures.append(f"crossing_step.{column}[{label}] = {one_way['crossing_step'][column][label]}, t / dt = {got / dt}")
        got, coarse = two_way[name][label], two_way_rows[name][label]
        if (got is None) != (coarse is None) or (got is not None and got > coarse * (1 + 1e-12)):
            failures.append(f"two-way {name}[{label}] checked every step ({got}) is not at or before the rows' {coarse}")
        elif got is not None:
            finer += got < coarse * (1 - 1e-12)
    print(f"checked every step: one-way equal to a row every step's, two-way {finer} of 4 times before the rows'")
    if finer == 0:
        failures.append("no two-way time came out finer than the output interval: the test shows nothing")
    return failures


if __name__ == "__main__":
    main()
