#!/usr/bin/env python3
"""events.csv against the time series it must explain (docs/outputs.md).
With the clusters compared every particle step (output.events_check_steps = 1)
every time-series row falls on a check, so the events up to a row, added to
the first row, must give the row's cluster count (each event changes it by
its clusters after less before), its n_p (the sizes >= 2) and its n_w
(deposited less detached sizes). The scene, one-way for speed: 120 particles,
sixteen touching doublets, ten particles 2 nm above the adhesive lower wall,
gamma = 0.1 mJ m^-2 at G = 1e6, so that particles aggregate, clusters break
and particles deposit within the run. Then the same run stopped one step
before an event half-way through and resumed must write the same events.csv
to the byte. The run starts with clusters, so its first row is a census,
and `coagflow rates` must accept the record.

usage: events_reference.py COAGFLOW WORK_DIR
"""
import csv
import json
import os
import subprocess
import sys

from run_support import prepared_scene, run, timeseries_rows

REST = """surface_energy = 1e-4
[walls]
lower = "adhesive"
surface_energy = 1e-3
[flow]
shear_rate = 1e6
coupling = "one-way"
[time]
end_tGphi = 0.6
[output]
interval_tGphi = 0.005
snapshot_interval_tGphi = 100
events_check_steps = 1
progress = false
"""


def sizes(cell):
    return [int(s) for s in cell.split(";")] if cell else []


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    exe, work = sys.argv[1:]
    scene = prepared_scene(work, 120, 0.2, 125e-9, 10, 2e-9, seed=3, doublets=16, rest=REST)
    whole = run(exe, scene, os.path.join(work, "whole.run"))
    with open(os.path.join(whole, "events.csv")) as f:
        events = list(csv.DictReader(f))
    rows = [{k: float(r[k]) for k in ("step", "n_clusters", "n_p", "n_w")} for r in timeseries_rows(whole)]
    failures = []
    kinds = {}
    for e in events:
        kinds[e["kind"]] = kinds.get(e["kind"], 0) + 1
    state = dict(rows[0])
    # The run starts from touching doublets and particles on the wall: the
    # first row is the census of what the first check found, the first
    # time-series row's clusters.
    census = events[0] if events and events[0]["kind"] == "census" else None
    if census is None:
        failures.append("no census row first, though the run starts with doublets")
    else:
        on_wall, clustered = sizes(census["sizes_before"]), sizes(census["sizes_after"])
        told = {"n_clusters": 120 - sum(clustered) + len(clustered), "n_p": sum(clustered), "n_w": sum(on_wall)}
        if int(census["step"]) != 0 or any(told[k] != rows[0][k] for k in told):
            failures.append(f"census {census} says {told}, the first row {rows[0]}")
    at = 1 if census else 0
    for r in rows[1:]:
        while at < len(events) and int(events[at]["step"]) <= r["step"]:
            e = events[at]
            before, after = sizes(e["sizes_before"]), sizes(e["sizes_after"])
            if e["kind"] in ("aggregation", "breakage", "erosion"):
                if sum(before) != sum(after):
                    failures.append(f"step {e['step']}: {e['kind']} {before} -> {after} changes the particle count")
                state["n_clusters"] += len(after) - len(before)
                state["n_p"] += sum(s for s in after if s >= 2) - sum(s for s in before if s >= 2)
            elif e["kind"] == "deposition":
                state["n_w"] += sum(before)
            elif e["kind"] == "detachment":
                state["n_w"] -= sum(before)
            else:
                failures.append(f"step {e['step']}: unknown kind {e['kind']}")
            at += 1
        for column in ("n_clusters", "n_p", "n_w"):
            if state[column] != r[column]:
                failures.append(f"step {int(r['step'])}: {column} from the events {state[column]:g}, "
                                f"the time series {r[column]:g}")
        if len(failures) > 5:
            break
    print(f"{len(events)} events ({', '.join(f'{k} {v}' for k, v in sorted(kinds.items()))}) "
          f"explain {len(rows)} rows")
    if kinds.get("aggregation", 0) < 5 or kinds.get("deposition", 0) < 1 or \
            kinds.get("breakage", 0) + kinds.get("erosion", 0) < 1:
        failures.append("the run must aggregate, break and deposit for the test to show anything")
    # coagflow rates replays the same record from the census and checks it
    # against every row itself.
    done = subprocess.run([exe, "rates", whole, "--no-plots"], capture_output=True, text=True)
    if done.returncode != 0:
        failures.append(f"coagflow rates on the run exited {done.returncode}: {done.stderr.strip()}")

    # Stopped one step before an event in the middle of the run, so that the
    # resumed run finds it only by comparing with the tables the checkpoint kept.
    stop = int(events[len(events) // 2]["step"]) - 1
    split = run(exe, scene, os.path.join(work, "split.run"), sets=[f"time.max_steps={stop}"])
    env = dict(os.environ, OMP_NUM_THREADS="2", OMP_PROC_BIND="false")
    done = subprocess.run([exe, "resume", split, "--set", "time.max_steps=0"], env=env, capture_output=True,
                          text=True)
    if done.returncode != 0:
        sys.exit(f"resume exited {done.returncode}:\n{done.stderr}")
    with open(os.path.join(whole, "events.csv")) as a, open(os.path.join(split, "events.csv")) as b:
        if a.read() != b.read():
            failures.append(f"the run stopped at step {stop} and resumed wrote another events.csv than the whole run")
    with open(os.path.join(whole, "summary.json")) as a, open(os.path.join(split, "summary.json")) as b:
        counts = json.load(a)["events"], json.load(b)["events"]
    if counts != (len(events), len(events)):
        failures.append(f"summary.json counts {counts[0]} and {counts[1]} events, events.csv has {len(events)} rows")
    for line in failures:
        print("FAIL:", line)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
