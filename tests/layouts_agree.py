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
import subprocess
import sys

import h5py
import numpy as np

from prepared_placement import placement, write_positions

N, PHI, R = 300, 0.2, 125e-9
# Dense and sticky, 25 particles touching the adhesive wall, 20 bonded
# doublets: contacts form, break and hold to the wall within the runs.
L, POSITIONS = placement(N, PHI, R, 25, -1e-6 * R, seed=7, doublets=20)
SCENE = f"""
[scene]
n_particles = {N}
positions = "positions.csv"
box = {L!r}
[particles]
radius = {R}
surface_energy = 1e-3
[walls]
lower = "adhesive"
surface_energy = 1e-3
[flow]
shear_rate = 1e6
[time]
dt = 1e-10
[output]
interval_tGphi = 0.01
snapshot_interval_tGphi = 100
progress = false
"""

# name, OpenMP threads, --set overrides
RUNS = [
    ("explicit_one_way", "2", ['flow.coupling="one-way"', 'time.integrator="explicit"', "time.dt=2.5e-11",
                               "time.end_tGphi=0.15"]),
    ("explicit_tangential_lubrication", "2",
     ['flow.coupling="one-way"', 'time.integrator="explicit"', "time.dt=2e-11", "lubrication.tangential=true",
      "time.end_tGphi=0.05"]),
    ("implicit_one_way", "1", ['flow.coupling="one-way"', "time.end_tGphi=0.15"]),
    ("implicit_two_way", "1", ['flow.coupling="two-way"', "time.end_tGphi=0.05"]),
]


def run(exe, scene, out, threads, sets):
    env = dict(os.environ, OMP_NUM_THREADS=threads, OMP_PROC_BIND="false")
    cmd = [exe, "run", scene, "-o", out, "--force"]
    for s in sets:
        cmd += ["--set", s]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)} exited {done.returncode}:\n{done.stderr}")


def checkpoint_arrays(path):
    arrays = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: arrays.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
        arrays.update({"@" + k: v for k, v in f.attrs.items()})
    return arrays


def series(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    wall_clock = rows[0].index("steps_per_s")
    return [[cell for c, cell in enumerate(row) if c != wall_clock] for row in rows]


def differences(device_dir, host_dir):
    found = []
    dev, host = checkpoint_arrays(f"{device_dir}/checkpoint.h5"), checkpoint_arrays(f"{host_dir}/checkpoint.h5")
    if sorted(dev) != sorted(host):
        found.append(f"checkpoint datasets differ: {sorted(set(dev) ^ set(host))}")
    for name in sorted(set(dev) & set(host)):
        a, b = np.asarray(dev[name]), np.asarray(host[name])
        if a.shape != b.shape or a.dtype != b.dtype or a.tobytes() != b.tobytes():
            if a.dtype.kind == "f" and a.shape == b.shape:
                unequal = int(np.sum(a.view(np.uint8).reshape(a.size, -1) != b.view(np.uint8).reshape(b.size, -1)))
                found.append(f"checkpoint {name}: {unequal} bytes differ, largest |difference| "
                             f"{np.nanmax(np.abs(a - b)):.3e}")
            else:
                found.append(f"checkpoint {name} differs")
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
    os.makedirs(work, exist_ok=True)
    scene = os.path.join(work, "scene.toml")
    with open(scene, "w") as f:
        f.write(SCENE)
    write_positions(os.path.join(work, "positions.csv"), POSITIONS)
    failures = 0
    contacts = 0
    for name, threads, sets in RUNS:
        dev_dir, host_dir = os.path.join(work, name + ".device"), os.path.join(work, name + ".host")
        run(device_exe, scene, dev_dir, threads, sets)
        run(host_exe, scene, host_dir, threads, sets)
        found = differences(dev_dir, host_dir)
        with open(f"{host_dir}/timeseries.csv") as f:
            last = list(csv.DictReader(f))[-1]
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
