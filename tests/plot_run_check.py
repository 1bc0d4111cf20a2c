#!/usr/bin/env python3
"""scripts/plot_run.py on a small run: both PNG files are written, and the
data behind their axes is the run's: each time-series panel plots the
timeseries.csv column it names against t G phi (scaled by Rp or N), and the
snapshot picture holds every particle of the last frame once, coloured by a
state recomputed here from the frame (dispersed, in a cluster, on the wall).

usage: plot_run_check.py COAGFLOW WORK_DIR
"""
import os
import subprocess
import sys

import h5py
import numpy as np

from run_support import prepared_scene, run, timeseries_rows

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "scripts"))
import plot_run  # noqa: E402

N, PHI, R = 150, 0.2, 125e-9
REST = """surface_energy = 1e-3
[walls]
lower = "adhesive"
[flow]
shear_rate = 1e6
coupling = "two-way"
[time]
end_tGphi = 0.05
[output]
interval_tGphi = 0.005
snapshot_interval_tGphi = 0.025
progress = false
"""
PNG = b"\x89PNG\r\n\x1a\n"


def main():
    exe, work = sys.argv[1:]
    scene = prepared_scene(work, N, PHI, R, 12, -1e-6 * R, seed=5, doublets=10, rest=REST)
    run_dir = run(exe, scene, os.path.join(work, "plot.run"))
    failures = []
    done = subprocess.run([sys.executable, os.path.join(HERE, "..", "scripts", "plot_run.py"), run_dir],
                          capture_output=True, text=True)
    if done.returncode != 0:
        failures.append(f"plot_run.py exited {done.returncode}: {done.stderr}")
    for name in ("timeseries.png", "snapshot.png"):
        path = os.path.join(run_dir, name)
        with open(path, "rb") as f:
            head = f.read(24)
        width, height = int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
        if head[:8] != PNG or width < 400 or height < 400:
            failures.append(f"{name}: not a PNG of at least 400 x 400 pixels ({width} x {height})")

    # The time series: each panel's line against the CSV.
    rows = timeseries_rows(run_dir)
    col = {k: np.array([float(r[k]) if r[k] else np.nan for r in rows]) for k in rows[0]}
    fig = plot_run.timeseries_figure(run_dir)
    expected = [col["Rg_z"] / R, col["n_p"] / N, col["n_w"] / N, col["eta_r"]]
    for ax, want in zip(fig.axes, expected):
        (line,) = ax.get_lines()
        if not np.array_equal(line.get_xdata(), col["tGphi"]):
            failures.append(f"panel '{ax.get_ylabel()}': x is not t G phi")
        if not np.allclose(line.get_ydata(), want, rtol=1e-12, equal_nan=True):
            failures.append(f"panel '{ax.get_ylabel()}': y is not its column")
    if len(fig.axes) != 4:
        failures.append(f"{len(fig.axes)} panels, 4 expected")
    if not (np.nanmax(col["n_p"]) > 0 and np.nanmax(col["n_w"]) > 0 and np.isfinite(col["eta_r"]).any()):
        failures.append("the run must have clusters, particles on the wall and a viscosity")

    # The snapshot: every particle once, in the colour of its state.
    with h5py.File(os.path.join(run_dir, "snapshots.h5"), "r") as h5:
        frame = h5["snapshots"][sorted(h5["snapshots"])[-1]]
        box = float(h5.attrs["box"])
        x = frame["particles/position"][()]
        cid = frame["particles/cluster_id"][()]
        wall = frame["particles/wall_attached"][()] != 0
    size_of = {c: int(np.sum(cid == c)) for c in np.unique(cid)}
    want_state = np.where(wall, 2, np.where([size_of[c] >= 2 for c in cid], 1, 0))
    fig = plot_run.snapshot_figure(run_dir)
    ax = fig.axes[0]
    drawn = 0
    for k, collection in enumerate(ax.collections):
        points = np.array(collection._offsets3d).T  # (x, z, y) / L as drawn
        sel = want_state == k
        drawn += len(points)
        if len(points) != sel.sum():
            failures.append(f"state {plot_run.STATES[k][0]}: {len(points)} drawn, {sel.sum()} in the frame")
        elif len(points) and not np.allclose(np.sort(points[:, 0]), np.sort(x[sel, 0] / box)):
            failures.append(f"state {plot_run.STATES[k][0]}: the x positions drawn are not the frame's")
    if drawn != N or min(np.bincount(want_state, minlength=3)) == 0:
        failures.append(f"{drawn} particles drawn of {N}, states {np.bincount(want_state, minlength=3)}")
    print(f"{len(rows)} rows, states in the last frame (dispersed, cluster, wall): "
          f"{np.bincount(want_state, minlength=3).tolist()}")
    for line in failures:
        print("FAIL:", line)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
