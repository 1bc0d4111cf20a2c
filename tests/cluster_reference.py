#!/usr/bin/env python3
"""n_clusters, n_p and n_w of a running simulation against a brute-force
geometric reference built from the snapshot positions alone.

A coagulating, fouling scene runs with a snapshot at every time-series row.
The explicit integrator evaluates the contacts at the positions it then
writes, so at each frame (docs/outputs.md, docs/model.md "Contact
hysteresis"):
  - a pair that overlaps (overlap >= 0) is bonded, and a bonded pair
    overlaps by more than -deltaC (JKR hysteresis);
  - a particle touching the adhesive wall (gap <= 0) is in contact with it,
    and one in contact has a gap below deltaC of the wall's JKR scales.
The reference builds the bond graph both ways, every pair of every frame by
brute force in numpy (periodic in x and z), from the paper's JKR scales
(docs/physics.md §6) computed here: the sure graph (overlap >= 0, gap <= 0) and
the possible one (overlap >= -deltaC, gap <= deltaC). n_clusters, n_p and
n_w must lie between their values on the two graphs (exactly equal where
the two agree, which most frames must), and the snapshot's cluster_id must
be a partition that every sure bond respects and that the possible bonds
connect.

usage: cluster_reference.py COAGFLOW WORK_DIR
"""
import math
import os
import sys

import h5py
import numpy as np

from run_support import prepared_scene, run, timeseries_rows

R = 125e-9
GAMMA = 1e-3
GAMMA_WALL = 1e-3
E, NU = 1.6e9, 0.2
N, PHI = 300, 0.2
ON_WALL = 25  # particles placed touching the adhesive lower wall
REST = f"""surface_energy = {GAMMA}
young_modulus = {E}
poisson_ratio = {NU}
[walls]
lower = "adhesive"
surface_energy = {GAMMA_WALL}
young_modulus = {E}
poisson_ratio = {NU}
[flow]
shear_rate = 1e6
[time]
integrator = "explicit"
dt = 2.5e-11
end_tGphi = 0.4
[output]
interval_tGphi = 0.02
snapshot_interval_tGphi = 0.02
progress = false
"""


def delta_c(gamma, r_star, e_star):
    """JKR critical (pull-off) overlap magnitude, docs/physics.md §6 (eqs. 13-18)."""
    a0 = (9 * math.pi * gamma * r_star**2 / e_star) ** (1 / 3)
    return a0**2 / (2 * 6 ** (1 / 3) * r_star)


def components(n, edges):
    """Labels of the connected components (union-find), smallest member first."""
    parent = list(range(n))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in edges:
        a, b = find(i), find(j)
        if a != b:
            parent[max(a, b)] = min(a, b)
    return np.array([find(i) for i in range(n)])


def counts(labels, on_wall):
    """n_clusters, n_p (particles in clusters of size >= 2), n_w (in a cluster touching the wall)."""
    roots, size = np.unique(labels, return_counts=True)
    size_of = dict(zip(roots, size))
    wall_roots = set(labels[on_wall])
    n_p = sum(s for s in size if s >= 2)
    n_w = sum(size_of[r] for r in wall_roots)
    return len(roots), n_p, n_w


def pair_overlaps(x, radius, box):
    d = x[:, None, :] - x[None, :, :]
    for c in (0, 2):  # periodic in x and z; walls bound y
        d[:, :, c] -= box * np.round(d[:, :, c] / box)
    dist = np.sqrt((d**2).sum(axis=2))
    return radius[:, None] + radius[None, :] - dist


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    exe, work = sys.argv[1:]
    scene = prepared_scene(work, N, PHI, R, ON_WALL, -1e-6 * R, seed=4, rest=REST)
    run_dir = run(exe, scene, os.path.join(work, "clusters.run"))

    e_pair = E / (2 * (1 - NU**2))
    e_wall = 1 / ((1 - NU**2) / E + (1 - NU**2) / E)
    dc_pair = delta_c(GAMMA, R / 2, e_pair)
    dc_wall = delta_c(GAMMA_WALL, R, e_wall)
    rows = {int(float(r["step"])): r for r in timeseries_rows(run_dir)}

    failures, frames, tight, clustered, fouled = [], 0, 0, 0, 0
    with h5py.File(os.path.join(run_dir, "snapshots.h5"), "r") as h5:
        box = float(h5.attrs["box"])
        for name in sorted(h5["snapshots"]):
            frame = h5["snapshots"][name]
            step = int(frame.attrs["step"])
            if step not in rows:
                continue
            row = rows[step]
            x = frame["particles/position"][()]
            radius = frame["particles/radius"][()]
            cluster_id = frame["particles/cluster_id"][()]
            n = len(radius)
            overlap = pair_overlaps(x, radius, box)
            iu = np.triu_indices(n, 1)
            sure = [(i, j) for i, j in zip(*iu) if overlap[i, j] >= 0]
            possible = [(i, j) for i, j in zip(*iu) if overlap[i, j] >= -dc_pair]
            gap = x[:, 1] - radius
            lo = counts(components(n, sure), gap <= 0)
            hi = counts(components(n, possible), gap <= dc_wall)
            got = (int(float(row["n_clusters"])), int(float(row["n_p"])), int(float(row["n_w"])))
            frames += 1
            tight += lo == hi
            clustered += got[1] > 0
            fouled += got[2] > 0
            for k, what in enumerate(("n_clusters", "n_p", "n_w")):
                low, high = sorted((lo[k], hi[k]))
                if not low <= got[k] <= high:
                    failures.append(f"step {step}: {what} = {got[k]}, the geometry allows {low} .. {high}")
            broken = [(i, j) for i, j in sure if cluster_id[i] != cluster_id[j]]
            if broken:
                failures.append(f"step {step}: {len(broken)} overlapping pairs in different clusters, e.g. {broken[0]}")
            # Each cluster of the snapshot is one piece of the possible graph.
            possible_labels = components(n, possible)
            for c in np.unique(cluster_id):
                if len(np.unique(possible_labels[cluster_id == c])) != 1:
                    failures.append(f"step {step}: cluster {c} is not connected by pairs within deltaC")
                    break
    print(f"{frames} frames checked, {tight} with the sure and possible graphs in agreement, "
          f"{clustered} with clusters, {fouled} with particles on the wall")
    if frames < 10:
        failures.append(f"only {frames} frames matched time-series rows")
    if tight < frames // 2:
        failures.append(f"the reference was exact in only {tight} of {frames} frames")
    if clustered < frames // 2 or fouled < frames // 2:
        failures.append("the scene must form clusters and foul the wall in most frames")
    for line in failures:
        print("FAIL:", line)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
