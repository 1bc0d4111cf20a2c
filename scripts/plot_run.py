#!/usr/bin/python3
"""Pictures of a run folder (matplotlib, Debian's python3-matplotlib):
  RUN_DIR/timeseries.png  <R_g>/Rp, n_p/N, n_w/N and eta_r against t G phi
  RUN_DIR/snapshot.png    the last snapshot: dispersed particles, particles
                          in clusters, particles on the lower wall

usage: scripts/plot_run.py RUN_DIR [RUN_DIR ...]
"""
import csv
import json
import math
import os
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# The states of a particle in the snapshot picture, in drawing order.
STATES = (("dispersed", "#9a9a9a"), ("in a cluster", "#1f5fbf"), ("on the wall", "#d0342c"))


def read_run(run_dir):
    """The time series as columns of floats (NaN for empty cells), N and Rp."""
    with open(os.path.join(run_dir, "timeseries.csv")) as f:
        rows = list(csv.DictReader(f))
    columns = {k: np.array([float(r[k]) if r[k] != "" else math.nan for r in rows]) for k in rows[0]}
    with open(os.path.join(run_dir, "summary.json")) as f:
        n = json.load(f)["n_particles"]
    with open(os.path.join(run_dir, "scene.toml"), "rb") as f:
        radius = tomllib.load(f)["particles"]["radius"]
    return columns, n, radius


def timeseries_figure(run_dir):
    ts, n, radius = read_run(run_dir)
    x = ts["tGphi"]
    fig, axes = plt.subplots(2, 2, figsize=(9, 6.5), sharex=True)
    panels = [
        (axes[0, 0], ts["Rg_z"] / radius, r"$\langle R_g\rangle_z / R_p$"),
        (axes[0, 1], ts["n_p"] / n, r"$n_p / N$ (in clusters)"),
        (axes[1, 0], ts["n_w"] / n, r"$n_w / N$ (on the wall)"),
        (axes[1, 1], ts["eta_r"], r"$\eta_r$ (upper wall)"),
    ]
    for ax, y, label in panels:
        ax.plot(x, y, color="#1f5fbf", lw=1.5)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    if np.all(np.isnan(ts["eta_r"])):
        axes[1, 1].text(0.5, 0.5, "one-way coupling:\nno viscosity", ha="center", va="center",
                        transform=axes[1, 1].transAxes)
    for ax in axes[1]:
        ax.set_xlabel(r"$t\,G\,\varphi$")
    fig.suptitle(f"{os.path.basename(os.path.abspath(run_dir))}: N = {n}")
    fig.tight_layout()
    return fig


def particle_states(frame):
    """0 dispersed, 1 in a cluster (of two or more), 2 on the wall (in contact, or through its cluster)."""
    cluster = frame["particles/cluster_id"][()]
    on_wall = frame["particles/wall_attached"][()].astype(bool)
    ids, size = np.unique(cluster, return_counts=True)
    in_cluster = dict(zip(ids, size))
    state = np.array([1 if in_cluster[c] >= 2 else 0 for c in cluster])
    state[on_wall] = 2
    return state


def last_frame(h5):
    names = sorted(h5["snapshots"])
    return h5["snapshots"][names[-1]]


def snapshot_figure(run_dir):
    with h5py.File(os.path.join(run_dir, "snapshots.h5"), "r") as h5:
        box = float(h5.attrs["box"])
        frame = last_frame(h5)
        x = frame["particles/position"][()]
        radius = frame["particles/radius"][()]
        state = particle_states(frame)
        t = float(frame.attrs["tGphi"])
    fig = plt.figure(figsize=(7, 6.5))
    ax = fig.add_subplot(projection="3d")
    # Marker areas in points^2 from the radii: the box spans about 4.5 inches.
    size = (radius / box * 4.5 * 72) ** 2 * math.pi
    for k, (label, colour) in enumerate(STATES):
        sel = state == k
        ax.scatter(x[sel, 0] / box, x[sel, 2] / box, x[sel, 1] / box, s=size[sel], c=colour, label=f"{label} ({sel.sum()})",
                   depthshade=True, edgecolors="none")
    ax.set_xlabel("x / L (flow)")
    ax.set_ylabel("z / L")
    ax.set_zlabel("y / L (wall normal)")
    ax.set_xlim(0, 1), ax.set_ylim(0, 1), ax.set_zlim(0, 1)
    ax.legend(loc="upper left")
    ax.set_title(f"last snapshot, t G phi = {t:.3g}")
    fig.tight_layout()
    return fig


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for run_dir in sys.argv[1:]:
        for name, make in (("timeseries.png", timeseries_figure), ("snapshot.png", snapshot_figure)):
            fig = make(run_dir)
            fig.savefig(os.path.join(run_dir, name), dpi=110)
            plt.close(fig)
        print(f"plot_run: {run_dir}/timeseries.png, {run_dir}/snapshot.png")


if __name__ == "__main__":
    main()
