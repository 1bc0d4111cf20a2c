#!/usr/bin/env python3
"""The host and the device layout of the kernels (core/layout.hpp) give the
same bits: the same scenes run by a device-layout build and by a host-layout
build end in identical checkpoints (every particle, contact and fluid array,
compared as bytes) and identical time series (every column but the
wall-clock steps_per_s).

Where the bits must agree, and why:
  - the pair forces are summed in neighbour-row order, the contact laws are
    the same functions, and a vector lane computes what one particle at a
    time computes: explicit runs agree on any thread count;
  - the implicit solve's dot products are parallel sums, whose grouping
    follows the thread partition of each kernel's calls (blocks of eight
    particles against one): on one thread they are sums in index order, so
    implicit and two-way runs agree on one thread.

usage: layouts_agree.py DEVICE_LAYOUT_COAGFLOW HOST_LAYOUT_COAGFLOW WORK_DIR
"""
import csv
import os
import sys

from run_support import checkpoint_differences, run, sticky_fouling_scene, timeseries_rows

# name, OpenMP threads, --set overrides
RUNS = [
    ("explicit_one_way", 2, ['flow.coupling="one-way"', 'time.integrator="explicit"', "time.dt=2.5e-11",
                             "time.end_tGphi=0.15"]),
    ("explicit_tangential_lubrication", 2,
     ['flow.coupling="one-way"', 'time.integrator="explicit"', "time.dt=2e-11", "lubrication.tangential=true",
      "time.end_tGphi=0.05"]),
    ("implicit_one_way", 1, ['flow.coupling="one-way"', "time.end_tGphi=0.15"]),
    ("implicit_two_way", 1, ['flow.coupling="two-way"', "time.end_tGphi=0.05"]),
    ("implicit_stiff_one_way", 1, ['flow.coupling="one-way"', 'time.integrator="implicit-stiff"', "time.dt=1e-9",
                                   "time.end_tGphi=0.15"]),
]


def series(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    wall_clock = rows[0].index("steps_per_s")
    return [[cell for c, cell in enumerate(row) if c != wall_clock] for row in rows]


def differences(device_dir, host_dir):
    found = checkpoint_differences(device_dir, host_dir)
    sd, sh = series(f"{device_dir}/timeseries.csv"), series(f"{host_dir}/timeseries.csv")
    if sd != sh:
        first = next((i for i, (a, b) in enumerate(zip(sd, sh)) if a != b), min(len(sd), len(sh)))
        found.append(f"timeseries.csv differs from row {first}")
    return found


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    device_exe, host_exe, work = sys.argv[1:]
    if not os.access(host_exe, os.X_OK):
        sys.exit(f"no host-layout build at {host_exe}: build the openmp preset first")
    scene = sticky_fouling_scene(work)
    failures = 0
    contacts = 0
    for name, threads, sets in RUNS:
        dev_dir, host_dir = os.path.join(work, name + ".device"), os.path.join(work, name + ".host")
        run(device_exe, scene, dev_dir, threads, sets)
        run(host_exe, scene, host_dir, threads, sets)
        found = differences(dev_dir, host_dir)
        last = timeseries_rows(host_dir)[-1]
        print(f"{name} ({threads} thread(s), step {last['step']}, n_p {last['n_p']}, n_w {last['n_w']}): "
              + ("same bits" if not found else "DIFFERENT"))
        for line in found:
            print("   ", line)
        failures += bool(found)
        contacts += float(last["n_p"]) > 0 and float(last["n_w"]) > 0
    print(f"the layouts agree in {len(RUNS) - failures} of {len(RUNS)} runs")
    if contacts < len(RUNS):
        print("FAIL: every run must end with particles in clusters and on the wall")
        failures += 1
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
