#!/usr/bin/python3
"""Writes the two scenes of the LAMMPS side-by-side, identical for both codes:
  dilute: N = 5000 random non-overlapping spheres at phi = 0.09 (min gap 0.05 R)
  cubic:  a 20 x 10 x 25 simple-cubic block of touching spheres (overlap 1e-3 R,
          so every bond starts in JKR contact; coordination 5.6), centred in a
          box 1.6x its extent, walls far.
Initial velocities: random, |v| ~ 0.05 m/s per component (seeded), so contacts
load and unload before drag stops the particles.
For each scene: <name>.csv (coagflow scene.positions: x,y,z,vx,vy,vz, SI) and
<name>.data (LAMMPS atom_style sphere data file, SI) and <name>.box (edge, m).
Usage: make_compare_scenes.py OUTDIR"""
import math
import os
import sys

import numpy as np

R = 125e-9
RHO = 1000.0
PHI = 0.09
N_DILUTE = 5000
V_SCALE = 0.05


def dilute(rng):
    L = (N_DILUTE * 4.0 / 3.0 * math.pi * R**3 / PHI) ** (1.0 / 3.0)
    gap = 0.05 * R
    dmin2 = (2 * R + gap) ** 2
    pts = np.empty((0, 3))
    while len(pts) < N_DILUTE:
        p = rng.uniform([0, R + gap, 0], [L, L - R - gap, L])
        if len(pts):
            d = pts - p
            d[:, 0] -= L * np.round(d[:, 0] / L)
            d[:, 2] -= L * np.round(d[:, 2] / L)
            if np.min(np.einsum("ij,ij->i", d, d)) < dmin2:
                continue
        pts = np.vstack([pts, p])
    return pts, L


def cubic():
    a = 2 * R * (1 - 1e-3)
    nx, ny, nz = 20, 10, 25
    L = 1.6 * max(nx, ny, nz) * a
    g = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"), -1).reshape(-1, 3) * a
    g += 0.5 * (L - (np.array([nx, ny, nz]) - 1) * a)
    return g, L


def write(outdir, name, x, L, rng):
    v = rng.normal(0.0, V_SCALE, size=x.shape)
    n = len(x)
    np.savetxt(os.path.join(outdir, name + ".csv"), np.hstack([x, v]), delimiter=",",
               header="x,y,z,vx,vy,vz", comments="", fmt="%.10e")
    with open(os.path.join(outdir, name + ".box"), "w") as f:
        f.write("%.10e\n" % L)
    with open(os.path.join(outdir, name + ".data"), "w") as f:
        f.write("coagflow side-by-side scene %s\n\n%d atoms\n1 atom types\n\n" % (name, n))
        for ax in "xyz":
            f.write("0 %.10e %slo %shi\n" % (L, ax, ax))
        f.write("\nAtoms # sphere\n\n")
        for i in range(n):
            f.write("%d 1 %.10e %.6e %.10e %.10e %.10e\n" % (i + 1, 2 * R, RHO, *x[i]))
        f.write("\nVelocities\n\n")
        for i in range(n):
            f.write("%d %.10e %.10e %.10e 0 0 0\n" % (i + 1, *v[i]))


def main():
    outdir = sys.argv[1]
    os.makedirs(outdir, exist_ok=True)
    rng = np.random.default_rng(7)
    x, L = dilute(rng)
    write(outdir, "dilute", x, L, rng)
    x, L = cubic()
    write(outdir, "cubic", x, L, rng)


if __name__ == "__main__":
    main()
