#!/usr/bin/env python3
"""What the upper wall's eta_r reads above the bulk stress's when the particles
feel no pressure (flow.pressure_force = false, the paper's equations;
docs/model.md, "Pressure force"): minus the first moment of the pressure's
force on the particles' share of the volume, -(1/V) sum over the u-faces of
y phi'_face (dp/dx) dV, in units of eta_f G, in every snapshot of a two-way
run. That share acts on nobody, so its moment reaches the wall and not the
bulk stress; the steady mean over the last 30 % of the snapshots (the last
snapshot left out: it is written after the run's final, partial fluid step)
is printed to compare with eta_r_window - eta_r_bulk of timeseries.csv.

    /usr/bin/python3 examples/pressure_moment.py RUN_DIR
"""
import json
import sys

import h5py
import numpy as np


def main(run_dir):
    with open(f"{run_dir}/summary.json") as f:
        scene = json.load(f)["scene"]
    eta, G = scene["flow"]["viscosity"], scene["flow"]["shear_rate"]
    rows = []
    with h5py.File(f"{run_dir}/snapshots.h5", "r") as h5:
        centres = h5["grid/cell_centres"][...]          # [x, y, z, 3], axis 0 = x
        dx = centres[1, 0, 0, 0] - centres[0, 0, 0, 0]
        volume = (centres.shape[0] * dx) ** 3
        y = centres[..., 1]
        for name in sorted(h5["snapshots"]):
            snap = h5["snapshots"][name]
            p = snap["fluid/pressure"][...]
            phi = snap["fluid/volume_fraction"][...]
            dp = p - np.roll(p, 1, axis=0)                # across the u-face between cells i-1 and i
            phi_face = 0.5 * (phi + np.roll(phi, 1, axis=0))
            moment = -dx * dx * np.sum(y * phi_face * dp) / (volume * eta * G)
            rows.append((float(snap.attrs["tGphi"]), moment))
    for t, m in rows:
        print(f"tGphi {t:.3f}  wall excess {m:+.4f} eta_f G")
    if len(rows) < 3:
        return
    kept = rows[1:-1]
    t_end = kept[-1][0]
    steady = [m for t, m in kept if t >= 0.7 * t_end]
    print(f"steady wall excess {np.mean(steady):+.4f} +- {np.std(steady):.4f} eta_f G ({len(steady)} snapshots)")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
