#!/usr/bin/python3
"""Turn the paper-reproduction sweeps into PNGs shaped like Kroupa et al. Figs. 2-11.

    /usr/bin/python3 scripts/plot_paper.py [RUNS] [-o docs/figures/cpu_sized]

RUNS is the folder `examples/paper/run_cpu.sh` writes (default paper_cpu.run):
one sub-folder per sweep (shear_rate, surface_energy, particle_size, viscosity,
volume_fraction, surface_potential, strong_potential, paper_conditions, fouling,
wall_energy),
each holding one run folder per point. Everything is read from the run folders themselves
(scene.toml + timeseries.csv + snapshots.h5), so unfinished runs are plotted
up to where they are. A missing sweep only drops its figure.
Also writes RUNS/numbers.json with every plotted number (for docs/VALIDATION.md).
"""
import argparse
import csv
import json
import math
import os
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PHI_REF_G = 8e5  # G of the CPU-sized phi sweep (fig05)
PSI_REF_G = 2e5  # G of the CPU-sized psi kinetics (fig06)
STEADY_FRACTION = 0.3  # last 30 % of the run time, as summary.json's default window


def read_run(folder):
    """Scene, time series (dict of float arrays) and derived facts of one run folder."""
    scene_path = os.path.join(folder, "scene.toml")
    ts_path = os.path.join(folder, "timeseries.csv")
    if not (os.path.exists(scene_path) and os.path.exists(ts_path)):
        return None
    with open(scene_path, "rb") as f:
        scene = tomllib.load(f)
    cols = {}
    with open(ts_path) as f:
        rows = list(csv.DictReader(f))
    if len(rows) < 2:
        return None
    for key in rows[0]:
        vals = []
        for r in rows:
            v = r.get(key, "")
            vals.append(float(v) if v not in ("", None) else math.nan)
        cols[key] = np.array(vals)
    summary = None
    sp = os.path.join(folder, "summary.json")
    if os.path.exists(sp):
        with open(sp) as f:
            summary = json.load(f)
    return {
        "dir": folder,
        "scene": scene,
        "ts": cols,
        "finished": bool(summary and summary.get("status") == "finished"),
        "N": scene["scene"]["n_particles"],
        "G": scene["flow"]["shear_rate"],
        "phi": scene["scene"]["volume_fraction"],
        "Rp": scene["particles"]["radius"],
        "gamma": scene["particles"]["surface_energy"],
        "psi": scene["particles"]["surface_potential"],
        "wall": scene["walls"]["lower"],
        "gamma_w": scene["walls"]["surface_energy"],
        "end_tGphi": scene["time"]["end_tGphi"],
    }


def read_sweep(root, name):
    folder = os.path.join(root, name)
    if not os.path.isdir(folder):
        return []
    runs = [read_run(os.path.join(folder, d)) for d in sorted(os.listdir(folder))]
    return [r for r in runs if r is not None]


def steady(run, key):
    """Mean and std of a column over the last STEADY_FRACTION of the run time."""
    t = run["ts"]["tGphi"]
    v = run["ts"][key]
    sel = (t >= (1 - STEADY_FRACTION) * t[-1]) & np.isfinite(v)
    if not sel.any():
        return math.nan, math.nan
    return float(np.mean(v[sel])), float(np.std(v[sel]))


def first_time(run, key, n_crit):
    """First tGphi at which column `key` reaches n_crit (None if never)."""
    t = run["ts"]["tGphi"]
    v = run["ts"][key]
    hit = np.nonzero(v >= n_crit)[0]
    return float(t[hit[0]]) if len(hit) else None


def seconds(run, tgphi):
    return None if tgphi is None else tgphi / (run["G"] * run["phi"])


def fit_slope(xs, ys):
    """Least-squares slope and intercept of log10 y against log10 x."""
    if len(xs) < 2:
        return None
    p = np.polyfit(np.log10(xs), np.log10(ys), 1)
    return float(p[0]), float(p[1])


def label_G(G):
    return f"G = {G / 1e3:g}e3 s$^{{-1}}$"


def save(fig, out, name):
    path = os.path.join(out, name)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print("wrote", path)


def fig02(sr, visc, out, numbers):
    """<Rg>(t) and eta_r(t) for several G."""
    if not sr and not visc:
        return
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for r in sorted(sr, key=lambda r: r["G"]):
        ax[0].plot(r["ts"]["tGphi"], r["ts"]["Rg_z"] / r["Rp"], label=label_G(r["G"]))
    ax[0].set_xlabel("t G φ")
    ax[0].set_ylabel("⟨R_g⟩ / R_p (z-average)")
    ax[0].set_title("(a) cluster size, one-way coupling")
    ax[0].legend(fontsize=8)
    for r in sorted(visc, key=lambda r: r["G"]):
        ax[1].plot(r["ts"]["tGphi"], r["ts"]["eta_r_window"], label=label_G(r["G"]))
    ax[1].set_xlabel("t G φ")
    ax[1].set_ylabel("η_r = η / η_f")
    ax[1].set_title("(b) viscosity, two-way coupling")
    ax[1].legend(fontsize=8)
    save(fig, out, "fig02_rg_eta_vs_time.png")


def steady_table(runs, key):
    rows = []
    for r in sorted(runs, key=lambda r: r["G"]):
        m, s = steady(r, key)
        rows.append({"G": r["G"], "mean": m, "std": s, "end_tGphi": float(r["ts"]["tGphi"][-1]),
                     "finished": r["finished"]})
    return rows


def fig03(sr, se, visc, out, numbers):
    """Steady <Rg> and eta_r against G for two gamma."""
    if not sr:
        return
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for runs, lab in ((sr, "γ = 0.1 mJ m$^{-2}$"), (se, "γ = 0.3 mJ m$^{-2}$")):
        if not runs:
            continue
        tab = steady_table(runs, "Rg_z")
        numbers.setdefault("steady_Rg_over_Rp", {})[lab] = [
            {**t, "mean": t["mean"] / runs[0]["Rp"], "std": t["std"] / runs[0]["Rp"]} for t in tab]
        ax[0].errorbar([t["G"] for t in tab], [t["mean"] / runs[0]["Rp"] for t in tab],
                       yerr=[t["std"] / runs[0]["Rp"] for t in tab], marker="o", capsize=3, label=lab)
    ax[0].set_xscale("log")
    ax[0].set_xlabel("G [s$^{-1}$]")
    ax[0].set_ylabel("steady ⟨R_g⟩ / R_p")
    ax[0].set_title("(a) one-way coupling, R_p = 125 nm")
    ax[0].legend(fontsize=8)
    if visc:
        tab = steady_table(visc, "eta_r_window")
        numbers.setdefault("steady_eta_r", {})["γ = 0.1 mJ m-2"] = tab
        ax[1].errorbar([t["G"] for t in tab], [t["mean"] for t in tab], yerr=[t["std"] for t in tab],
                       marker="o", capsize=3, label="γ = 0.1 mJ m$^{-2}$")
    ax[1].set_xscale("log")
    ax[1].set_xlabel("G [s$^{-1}$]")
    ax[1].set_ylabel("steady η_r")
    ax[1].set_title("(b) two-way coupling")
    ax[1].legend(fontsize=8)
    save(fig, out, "fig03_steady_rg_eta_vs_G_gamma.png")


def fig04(sr, ps, out, numbers):
    """Steady <Rg>/Rp against G for two Rp."""
    if not sr or not ps:
        return
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for runs in (sr, ps):
        Rp = runs[0]["Rp"]
        tab = steady_table(runs, "Rg_z")
        lab = f"R_p = {Rp * 1e9:.0f} nm"
        numbers.setdefault("steady_Rg_over_Rp_by_Rp", {})[lab] = [
            {**t, "mean": t["mean"] / Rp, "std": t["std"] / Rp} for t in tab]
        ax.errorbar([t["G"] for t in tab], [t["mean"] / Rp for t in tab], yerr=[t["std"] / Rp for t in tab],
                    marker="o", capsize=3, label=lab)
        # also n_p: at large Rp nothing may stick, Rg/Rp then stays at sqrt(3/5)
        numbers.setdefault("steady_n_p_by_Rp", {})[lab] = steady_table(runs, "n_p")
    ax.set_xscale("log")
    ax.set_xlabel("G [s$^{-1}$]")
    ax.set_ylabel("steady ⟨R_g⟩ / R_p")
    ax.set_title("Fig. 4a analogue (one-way coupling)")
    ax.legend(fontsize=8)
    save(fig, out, "fig04_steady_rg_vs_G_Rp.png")


def fig05(visc, vf, out, numbers):
    """Steady eta_r against phi at one G."""
    runs = [r for r in visc if r["G"] == PHI_REF_G] + vf
    if len(runs) < 2:
        return
    runs.sort(key=lambda r: r["phi"])
    vals = [steady(r, "eta_r_window") for r in runs]
    numbers["eta_r_vs_phi"] = [{"phi": r["phi"], "G": r["G"], "mean": m, "std": s} for r, (m, s) in zip(runs, vals)]
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.errorbar([r["phi"] for r in runs], [v[0] for v in vals], yerr=[v[1] for v in vals], marker="o", capsize=3,
                label=f"simulation, G = {PHI_REF_G:g} s$^{{-1}}$")
    phis = np.linspace(0, max(r["phi"] for r in runs) * 1.05, 50)
    ax.plot(phis, 1 + 2.5 * phis, "k--", lw=1, label="Einstein 1 + 2.5 φ")
    ax.plot(phis, (1 - phis / 0.64) ** -1.6, "k:", lw=1.5, label="Krieger–Dougherty, φm = 0.64 (non-adhesive)")
    ax.set_xlabel("φ")
    ax.set_ylabel("steady η_r")
    ax.set_title("Fig. 5 analogue (two-way coupling)")
    ax.legend(fontsize=8)
    save(fig, out, "fig05_eta_vs_phi.png")


def fig06(sr, sp, strong, out, numbers):
    """Kinetics for several psi at one G (PSI_REF_G)."""
    runs = [r for r in sr + sp + strong if r["G"] == PSI_REF_G]
    if len(runs) < 2:
        return
    runs.sort(key=lambda r: r["psi"])
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for r in runs:
        lab = f"ψ = {r['psi'] * 1e3:g} mV"
        ax[0].plot(r["ts"]["tGphi"], r["ts"]["Rg_z"] / r["Rp"], label=lab)
        ax[1].plot(r["ts"]["tGphi"], r["ts"]["n_p"] / r["N"], label=lab)
        m, s_ = steady(r, "Rg_z")
        mp, sp_ = steady(r, "n_p")
        numbers.setdefault("psi_kinetics", []).append({
            "psi_mV": r["psi"] * 1e3, "G": r["G"],
            "tGphi_c_N100": first_time(r, "n_p", r["N"] / 100), "tGphi_c_N30": first_time(r, "n_p", r["N"] / 30),
            "tGphi_c_N10": first_time(r, "n_p", r["N"] / 10), "tGphi_c_N3": first_time(r, "n_p", r["N"] / 3),
            "n_p_end": float(r["ts"]["n_p"][-1]), "Rg_over_Rp_end": float(r["ts"]["Rg_z"][-1] / r["Rp"]),
            "steady_Rg_over_Rp": m / r["Rp"], "steady_Rg_over_Rp_std": s_ / r["Rp"],
            "steady_n_p": mp, "steady_n_p_std": sp_,
            "end_tGphi": float(r["ts"]["tGphi"][-1])})
    ax[0].set_ylabel("⟨R_g⟩ / R_p")
    ax[1].set_ylabel("n_p / N (particles in clusters)")
    for a in ax:
        a.set_xlabel("t G φ")
        a.legend(fontsize=8)
    ax[0].set_title(f"(a) {label_G(PSI_REF_G)}, one-way, κ$^{{-1}}$ = 10 nm")
    ax[1].set_title("(b) coagulation kinetics")
    save(fig, out, "fig06_kinetics_vs_psi.png")


THRESHOLDS = (("N/100", 100), ("N/30", 30), ("N/10", 10), ("N/3", 3))


def tc_plot(ax, runs, key, style, tag, numbers_key, numbers):
    """t against G on log-log axes with fitted slopes, one line per threshold reached by >= 2 points."""
    out = {}
    for (name, div), colour in zip(THRESHOLDS, ("C0", "C1", "C2", "C3")):
        pts = []
        for r in sorted(runs, key=lambda r: r["G"]):
            tg = first_time(r, key, r["N"] / div)
            if tg is not None:
                pts.append((r["G"], seconds(r, tg), tg))
        fit = fit_slope([p[0] for p in pts], [p[1] for p in pts]) if len(pts) >= 2 else None
        out[name] = {"points": [{"G": p[0], "t_s": p[1], "tGphi": p[2]} for p in pts],
                     "slope": fit[0] if fit else None,
                     "not_reached_G": [r["G"] for r in runs if first_time(r, key, r["N"] / div) is None]}
        if not pts:
            continue
        lab = f"{tag} n_crit = {name}" + (f", slope {fit[0]:.2f}" if fit else "")
        ax.plot([p[0] for p in pts], [p[1] for p in pts], style, color=colour, label=lab)
        if fit:
            g = np.array([pts[0][0], pts[-1][0]])
            ax.plot(g, 10 ** (fit[1] + fit[0] * np.log10(g)), ":", color=colour, lw=1)
    numbers[numbers_key] = out


def fig07_10(sr, sp, ps, pc, fo, out, numbers):
    """t_c against G, log-log, fitted slopes (Fig. 7d: psi = 0 and psi > 0 at Rp = 125 nm, and psi = 0 at the
    paper's Rp = 400 nm, gamma = 0.3 mJ m-2) and t_c, t_f with the adhesive wall (Fig. 10)."""
    if sr:
        panels = [(sr, "R_p = 125 nm, γ = 0.1, ψ = 0", "t_c_vs_G_psi0")]
        if sp:
            psi = sp[0]["psi"]
            panels.append((sp, f"R_p = 125 nm, γ = 0.1, ψ = {psi * 1e3:g} mV", f"t_c_vs_G_psi{psi * 1e3:g}mV"))
        if ps:
            panels.append((ps, f"R_p = {ps[0]['Rp'] * 1e9:.0f} nm, γ = {ps[0]['gamma'] * 1e3:g}, ψ = 0",
                           "t_c_vs_G_psi0_Rp400"))
        if pc:
            panels.append((pc, f"R_p = {pc[0]['Rp'] * 1e9:.0f} nm, γ = {pc[0]['gamma'] * 1e3:g}, ψ = 0",
                           "t_c_vs_G_psi0_paper_conditions"))
        ncol = 2 if len(panels) > 2 else len(panels)
        nrow = (len(panels) + ncol - 1) // ncol
        fig, axes = plt.subplots(nrow, ncol, figsize=(6 * ncol, 4.5 * nrow), sharey=True, squeeze=False)
        for ax in axes.flat[len(panels):]:
            ax.set_visible(False)
        for ax, (runs, title, key) in zip(axes.flat, panels):
            tc_plot(ax, runs, "n_p", "o-", "t_c", key, numbers)
            # guide: the paper's t_c ~ 1/G through the first N/100 point
            first = numbers[key]["N/100"]["points"]
            if first:
                g = np.array([first[0]["G"], max(r["G"] for r in runs)])
                ax.plot(g, first[0]["t_s"] * first[0]["G"] / g, "k--", lw=0.8, label="slope −1 (guide)")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("G [s$^{-1}$]")
            ax.set_title(f"Fig. 7d analogue: {title}", fontsize=10)
            ax.legend(fontsize=7)
        for row in axes:
            row[0].set_ylabel("t_c [s]")
        save(fig, out, "fig07d_tc_vs_G.png")
    if fo:
        fig, ax = plt.subplots(figsize=(6, 4.5))
        tc_plot(ax, fo, "n_p", "o-", "t_c", "t_c_vs_G_adhesive", numbers)
        tc_plot(ax, fo, "n_w", "s--", "t_f", "t_f_vs_G_adhesive", numbers)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("G [s$^{-1}$]")
        ax.set_ylabel("t_c (solid), t_f (dashed) [s]")
        ax.set_title("Fig. 10 analogue: adhesive lower wall")
        ax.legend(fontsize=6)
        save(fig, out, "fig10_tc_tf_vs_G.png")


def fig08(fo, out, numbers):
    """3-D snapshots of the last frame: dispersed (blue), in cluster (green), on the wall (red)."""
    import h5py

    runs = sorted([r for r in fo if os.path.exists(os.path.join(r["dir"], "snapshots.h5"))], key=lambda r: r["G"])
    if not runs:
        return
    pick = [runs[0], runs[-1]] if len(runs) > 1 else runs
    fig = plt.figure(figsize=(5 * len(pick), 4.8))
    for k, r in enumerate(pick):
        try:
            with h5py.File(os.path.join(r["dir"], "snapshots.h5"), "r") as f:
                last = sorted(f["snapshots"])[-1]
                g = f["snapshots"][last]
                x = g["particles/position"][:]
                cid = g["particles/cluster_id"][:]
                wall = g["particles/wall_attached"][:]
                tg = float(g.attrs["tGphi"])
                L = float(f.attrs["box"][0] if np.ndim(f.attrs["box"]) else f.attrs["box"])
        except (OSError, KeyError) as e:  # a run still writing its file
            print("skip snapshot of", r["dir"], e, file=sys.stderr)
            continue
        _, inverse, counts = np.unique(cid, return_inverse=True, return_counts=True)
        size = counts[inverse]
        colour = np.where(wall > 0, "red", np.where(size >= 2, "green", "blue"))
        ax = fig.add_subplot(1, len(pick), k + 1, projection="3d")
        # marker area ~ particle size at this box size
        s = (72 * 4.8 * 0.6 * r["Rp"] / L) ** 2 * 3.0
        ax.scatter(x[:, 0] / L, x[:, 2] / L, x[:, 1] / L, c=colour, s=s, depthshade=True, edgecolors="none")
        ax.set_xlabel("x / L (flow)")
        ax.set_ylabel("z / L")
        ax.set_zlabel("y / L (wall normal)")
        ax.set_title(f"{label_G(r['G'])}, t G φ = {tg:.2f}\n"
                     f"blue {int((colour == 'blue').sum())}, green {int((colour == 'green').sum())}, "
                     f"red {int((colour == 'red').sum())}", fontsize=9)
        numbers.setdefault("snapshot_counts", []).append({"G": r["G"], "tGphi": tg,
                                                          "dispersed": int((colour == "blue").sum()),
                                                          "in_cluster": int((colour == "green").sum()),
                                                          "on_wall": int((colour == "red").sum())})
    save(fig, out, "fig08_snapshots.png")


def fig09(fo, out, numbers):
    """(a) n_p and n_w against time, (b) wall attachment against G."""
    if not fo:
        return
    runs = sorted(fo, key=lambda r: r["G"])
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for r, ls in zip([runs[0], runs[-1]], ("-", "--")):
        ax[0].plot(r["ts"]["tGphi"], r["ts"]["n_p"], "g" + ls, label=f"n_p, {label_G(r['G'])}")
        ax[0].plot(r["ts"]["tGphi"], r["ts"]["n_w"], "r" + ls, label=f"n_w, {label_G(r['G'])}")
    ax[0].set_xlabel("t G φ")
    ax[0].set_ylabel("particles")
    ax[0].set_title("(a) in clusters (green) and on the wall (red)")
    ax[0].legend(fontsize=7)
    tab = []
    for r in runs:
        m, s_ = steady(r, "n_w")
        wc = r["ts"].get("wall_contacts")
        tab.append({"G": r["G"], "max_n_w": float(np.nanmax(r["ts"]["n_w"])),
                    "max_n_w_over_N": float(np.nanmax(r["ts"]["n_w"]) / r["N"]),
                    "steady_n_w": m, "steady_n_w_std": s_,
                    "n_w_end": float(r["ts"]["n_w"][-1]), "n_p_end": float(r["ts"]["n_p"][-1]),
                    "max_wall_contacts": float(np.nanmax(wc)) if wc is not None else None,
                    "tGphi_first_n_w": first_time(r, "n_w", 1),
                    "end_tGphi": float(r["ts"]["tGphi"][-1]), "finished": r["finished"]})
    numbers["wall_attachment_vs_G"] = tab
    G = [t["G"] for t in tab]
    ax[1].plot(G, [t["max_n_w_over_N"] for t in tab], "ro-", label=f"max n_w / N, φ = {runs[0]['phi']:g}")
    ax[1].errorbar(G, [t["steady_n_w"] / runs[0]["N"] for t in tab], yerr=[t["steady_n_w_std"] / runs[0]["N"] for t in tab],
                   fmt="s--", color="darkred", capsize=3, label="mean n_w / N, last 30 %")
    ax[1].set_xscale("log")
    ax[1].set_xlabel("G [s$^{-1}$]")
    ax[1].set_ylabel("n_w / N")
    ax[1].set_title(f"(b) wall attachment by t G φ = {runs[0]['end_tGphi']:g}")
    ax[1].legend(fontsize=8)
    save(fig, out, "fig09_fouling.png")


def fig11(visc, we, out, numbers):
    """Steady eta_r against G for several gamma_w (adhesive lower wall) and a repulsive wall."""
    if not we and not visc:
        return
    fig, ax = plt.subplots(figsize=(6, 4.5))
    tab = []
    groups = [("repulsive lower wall", None, visc)]
    for gw in sorted({r["gamma_w"] for r in we}):
        groups.append((f"adhesive, γ_w = {gw * 1e3:g} mJ m$^{{-2}}$", gw, [r for r in we if r["gamma_w"] == gw]))
    Gs = sorted({r["G"] for r in we}) if we else None
    for k, (lab, gw, runs) in enumerate(groups):
        runs = sorted([r for r in runs if Gs is None or r["G"] in Gs], key=lambda r: r["G"])
        if not runs:
            continue
        vals = [steady(r, "eta_r_window") for r in runs]
        nw = [steady(r, "n_w")[0] for r in runs]
        for r, (m, s_), w in zip(runs, vals, nw):
            tab.append({"wall": "repulsive" if gw is None else "adhesive", "gamma_w": gw, "G": r["G"], "mean": m, "std": s_,
                        "steady_n_w": w, "max_n_w": float(np.nanmax(r["ts"]["n_w"]))})
        # small horizontal offsets so the error bars do not hide each other
        off = 1 + 0.04 * (k - (len(groups) - 1) / 2)
        ax.errorbar([r["G"] * off for r in runs], [v[0] for v in vals], yerr=[v[1] for v in vals],
                    marker="os^vD"[k % 5], capsize=3, label=lab)
    numbers["eta_r_vs_gamma_w"] = tab
    ax.set_xscale("log")
    ax.set_xlabel("G [s$^{-1}$]")
    ax.set_ylabel("steady η_r")
    ax.set_title("Fig. 11 analogue: two-way, φ = 0.09")
    ax.legend(fontsize=8)
    save(fig, out, "fig11_eta_vs_gamma_w.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="?", default="paper_cpu.run")
    ap.add_argument("-o", "--out", default="docs/figures/cpu_sized")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    s = {name: read_sweep(a.runs, name) for name in (
        "shear_rate", "surface_energy", "particle_size", "viscosity", "volume_fraction",
        "surface_potential", "strong_potential", "paper_conditions", "fouling", "wall_energy")}
    numbers = {}
    fig02(s["shear_rate"], s["viscosity"], a.out, numbers)
    fig03(s["shear_rate"], s["surface_energy"], s["viscosity"], a.out, numbers)
    fig04(s["shear_rate"], s["particle_size"], a.out, numbers)
    fig05(s["viscosity"], s["volume_fraction"], a.out, numbers)
    fig06(s["shear_rate"], s["surface_potential"], s["strong_potential"], a.out, numbers)
    fig07_10(s["shear_rate"], s["surface_potential"], s["particle_size"], s["paper_conditions"], s["fouling"], a.out,
             numbers)
    fig08(s["fouling"], a.out, numbers)
    fig09(s["fouling"], a.out, numbers)
    fig11(s["viscosity"], s["wall_energy"], a.out, numbers)
    numbers["runs"] = {k: [{"G": r["G"], "end_tGphi_reached": float(r["ts"]["tGphi"][-1]), "finished": r["finished"],
                            "dir": r["dir"]} for r in v] for k, v in s.items()}
    with open(os.path.join(a.runs, "numbers.json"), "w") as f:
        json.dump(numbers, f, indent=1)
    print("wrote", os.path.join(a.runs, "numbers.json"))


if __name__ == "__main__":
    main()
