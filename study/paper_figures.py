"""The paper's figures (Kroupa et al. Figs. 2-11) drawn from the paper-scale study.

Called by study/report.py, which reads the runs and groups them by parameter
set ({key: {"runs": [...], quantity: {"mean", "spread", ...}}}, one group per
point, its seeds the runs). Every marker is the mean over the seeds of a point
with the sample standard deviation as error bar; every time series is the seed
mean with the seeds' min-max as a band. A figure whose points have not run is
not drawn; the file names are those of docs/figures/.
"""
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

RUNS = "N = 5000, two-way"
STUDY = RUNS + "; mean ± seed spread"


def label_G(G):
    return f"G = {G:.0e}".replace("e+0", "e")


def save(fig, out, name):
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=120)
    plt.close(fig)


def by_value(groups, key):
    """(value, the groups whose runs have that value of `key`), in increasing value."""
    for v in sorted({g["runs"][0][key] for g in groups.values()}):
        yield v, {k: g for k, g in groups.items() if g["runs"][0][key] == v}


def seeds_label(groups):
    counts = sorted({len(g["runs"]) for g in groups.values()})
    return "seeds: " + "/".join(str(c) for c in counts)


def errorbar(ax, groups, x_of, q, label, scale=1.0, **kw):
    pts = sorted((x_of(g["runs"][0]), g[q]) for g in groups.values() if g.get(q))
    if not pts:
        return []
    ax.errorbar([p[0] for p in pts], [p[1]["mean"] * scale for p in pts],
                yerr=[p[1]["spread"] * scale for p in pts], capsize=3, marker=kw.pop("marker", "o"), label=label, **kw)
    return pts


def seed_band(ax, runs, column, scale_of, label, **kw):
    """The seeds' mean of one time-series column on a common t G phi grid, and their min-max band."""
    end = min(r["ts"]["tGphi"][-1] for r in runs)
    grid = np.linspace(0.0, end, 300)
    curves = []
    for r in runs:
        t, v = r["ts"]["tGphi"], r["ts"][column] * scale_of(r)
        ok = np.isfinite(v)
        if ok.sum() > 1:
            curves.append(np.interp(grid, t[ok], v[ok], left=math.nan))
    if not curves:
        return
    c = np.array(curves)
    some = np.isfinite(c).any(axis=0)  # eta_r's window mean starts after its first window
    c, grid = c[:, some], grid[some]
    seeds = f"{len(curves)} seed" + ("s" if len(curves) > 1 else "")
    line, = ax.plot(grid, np.nanmean(c, axis=0), label=f"{label} ({seeds})", **kw)
    if len(curves) > 1:
        ax.fill_between(grid, np.nanmin(c, axis=0), np.nanmax(c, axis=0), color=line.get_color(), alpha=0.2, lw=0)


def against_G(ax, ylabel, log_y=False):
    ax.set_xscale("log")
    if log_y:
        ax.set_yscale("log")
    ax.set_xlabel("G (s$^{-1}$)")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)


# At R_p = 400 nm and G >= 5e5 the upper wall reads 1-3 % above the bulk stress
# with the paper's equations (docs/VALIDATION.md, "The numerics"): both are drawn.
VISCOSITY_LABEL = "steady η_r (solid: upper wall, dashed: bulk stress)"


def viscosity(ax, groups, label, colour):
    errorbar(ax, groups, lambda r: r["G"], "eta_r", label, color=colour)
    errorbar(ax, groups, lambda r: r["G"], "eta_r_bulk", None, color=colour, ls="--", marker="s", alpha=0.6)


def close(a, b):
    return abs(a - b) <= 1e-9 * max(abs(a), abs(b), 1e-30)


def kinetics(ax, groups, label_of):
    """<R_g>/R_p(t) and eta_r(t), one band per group, on two axes."""
    for g in sorted(groups.values(), key=lambda g: label_of(g["runs"][0])[0]):
        order, label = label_of(g["runs"][0])
        seed_band(ax[0], g["runs"], "Rg_z", lambda r: 1 / r["Rp"], label)
        seed_band(ax[1], g["runs"], "eta_r_window", lambda r: 1.0, label)
    for a, lab in zip(ax, ("⟨R_g⟩ / R_p (z-average)", "η_r (upper wall, window mean)")):
        a.set_xlabel("t G φ")
        a.set_ylabel(lab)
        a.legend(fontsize=7)


def fig02(views, out):
    f = {k: g for k, g in views.get("fig02_03", {}).items() if close(g["runs"][0]["gamma"], 1e-4)}
    if not f:
        return
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    kinetics(ax, f, lambda r: (r["G"], label_G(r["G"])))
    fig.suptitle(f"Fig. 2: R_p = 400 nm, γ = 0.1 mJ m$^{{-2}}$, φ = 0.09, ψ = 0 ({RUNS};"
                 " line: seed mean, band: seed min–max)", fontsize=9)
    save(fig, out, "fig02_rg_eta_vs_time.png")


def steady_against_G(groups, by, label_of, title, out, name):
    """Steady <R_g>/R_p and eta_r against G, one line per value of `by` (Figs. 3 and 4)."""
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for k, (v, sub) in enumerate(by_value(groups, by)):
        lab = f"{label_of(v)} ({seeds_label(sub)})"
        errorbar(ax[0], sub, lambda r: r["G"], "Rg_over_Rp", lab, color=f"C{k}")
        viscosity(ax[1], sub, lab, f"C{k}")
    against_G(ax[0], "steady ⟨R_g⟩ / R_p")
    against_G(ax[1], VISCOSITY_LABEL)
    fig.suptitle(f"{title} ({STUDY})", fontsize=9)
    save(fig, out, name)


def fig03(views, out):
    f = views.get("fig02_03")
    if f:
        steady_against_G(f, "gamma", lambda gamma: f"γ = {gamma * 1e3:g} mJ m$^{{-2}}$",
                         "Fig. 3: R_p = 400 nm, φ = 0.09, ψ = 0", out, "fig03_steady_rg_eta_vs_G_gamma.png")


def fig04(views, out):
    f = views.get("fig04")
    if f and len({g["runs"][0]["Rp"] for g in f.values()}) > 1:
        steady_against_G(f, "Rp", lambda Rp: f"R_p = {Rp * 1e9:.0f} nm",
                         "Fig. 4: γ = 0.1 mJ m$^{-2}$, φ = 0.09, ψ = 0", out, "fig04_steady_rg_vs_G_Rp.png")


def fig05(views, out):
    f = views.get("fig05")
    if not f:
        return
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for phi, sub in by_value(f, "phi"):
        errorbar(ax[0], sub, lambda r: r["G"], "eta_r", f"φ = {phi:g} ({seeds_label(sub)})")
    against_G(ax[0], "steady η_r (upper wall)")
    for G, sub in by_value(f, "G"):
        if len(sub) > 1:
            errorbar(ax[1], sub, lambda r: r["phi"], "eta_r", label_G(G))
    phis = np.linspace(0, 0.16, 50)
    ax[1].plot(phis, 1 + 2.5 * phis, "k--", lw=1, label="Einstein 1 + 2.5 φ")
    ax[1].plot(phis, (1 - phis / 0.64) ** -1.6, "k:", lw=1.5, label="Krieger–Dougherty, φ_m = 0.64")
    ax[1].set_xlabel("φ")
    ax[1].set_ylabel("steady η_r (upper wall)")
    ax[1].legend(fontsize=7)
    fig.suptitle(f"Fig. 5: R_p = 125 nm, γ = 0.1 mJ m$^{{-2}}$, ψ = 0 ({STUDY})", fontsize=9)
    save(fig, out, "fig05_eta_vs_phi.png")


def fig06(views, out):
    f = views.get("fig06")
    if not f:
        return
    G = next(iter(f.values()))["runs"][0]["G"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    kinetics(ax, f, lambda r: (r["psi"], f"ψ = {r['psi'] * 1e3:g} mV"))
    fig.suptitle(f"Fig. 6: {label_G(G)}, R_p = 400 nm, γ = 0.3 mJ m$^{{-2}}$, φ = 0.09, κ$^{{-1}}$ = 10 nm"
                 f" ({RUNS}; line: seed mean, band: seed min–max)", fontsize=9)
    save(fig, out, "fig06_kinetics_vs_psi.png")


def fig07(views, out, slopes):
    f = views.get("fig07")
    if not f:
        return
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    for k, (psi, sub) in enumerate(by_value(f, "psi")):
        colour = f"C{k}"
        fit = slopes.get(f"psi={psi:g}")
        lab = f"ψ = {psi * 1e3:g} mV ({seeds_label(sub)})"
        if fit:
            lab += f", slope {fit['slope']:.2f} [{fit['ci95'][0]:.2f}, {fit['ci95'][1]:.2f}]"
        pts = [(g["runs"][0]["G"], [r["summary"]["t_c"]["N/100"] for r in g["runs"]]) for g in sub.values()]
        pts = sorted((G, [t for t in ts if t]) for G, ts in pts)
        pts = [(G, ts) for G, ts in pts if ts]
        if not pts:
            continue
        ax.errorbar([p[0] for p in pts], [np.mean(p[1]) for p in pts],
                    yerr=[np.std(p[1], ddof=1) if len(p[1]) > 1 else 0 for p in pts],
                    marker="o", capsize=3, color=colour, ls="none", label=lab)
        if fit:
            G = np.array([pts[0][0], pts[-1][0]])
            logs = np.log10([t for _, ts in pts for t in ts])
            logG = np.log10([p[0] for p in pts for _ in p[1]])
            intercept = np.mean(logs) - fit["slope"] * np.mean(logG)
            ax.plot(G, 10 ** (intercept + fit["slope"] * np.log10(G)), "-", color=colour, lw=1)
    ax.set_title("Fig. 7d: t_c (n_p = N/100) against G; R_p = 400 nm, γ = 0.3 mJ m$^{-2}$, φ = 0.09\n"
                 f"({STUDY}; line: least squares, 95 % interval of the slope)", fontsize=8)
    against_G(ax, "t_c (s)", log_y=True)
    save(fig, out, "fig07d_tc_vs_G.png")


def fig09(views, out):
    f = views.get("fig08_09_10")
    if not f:
        return
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    nine = {k: g for k, g in f.items() if close(g["runs"][0]["phi"], 0.09)}
    Gs = sorted({g["runs"][0]["G"] for g in nine.values()})
    for G, ls in zip((Gs[0], Gs[-1]) if len(Gs) > 1 else Gs[:1], ("-", "--")):
        g = next(g for g in nine.values() if g["runs"][0]["G"] == G)
        seed_band(ax[0], g["runs"], "n_p", lambda r: 1 / r["N"], f"n_p / N, {label_G(G)}", color="g", ls=ls)
        seed_band(ax[0], g["runs"], "n_w", lambda r: 1 / r["N"], f"n_w / N, {label_G(G)}", color="r", ls=ls)
    ax[0].set_xlabel("t G φ")
    ax[0].set_ylabel("fraction of the particles")
    ax[0].set_title("(a) φ = 0.09: in clusters (green), on the wall (red)", fontsize=9)
    ax[0].legend(fontsize=7)
    for k, (phi, sub) in enumerate(by_value(f, "phi")):
        errorbar(ax[1], sub, lambda r: r["G"], "n_w_over_N", f"n_w / N, φ = {phi:g} ({seeds_label(sub)})",
                 color=f"C{k}")
        errorbar(ax[1], sub, lambda r: r["G"], "n_p_over_N", f"n_p / N, φ = {phi:g}", color=f"C{k}", ls="--",
                 marker="s")
    ax[1].set_title("(b) steady fractions against G (log scale: n_w is small)", fontsize=9)
    against_G(ax[1], "steady fraction of the particles", log_y=True)
    fig.suptitle(f"Fig. 9: adhesive lower wall, R_p = 125 nm, γ = γ_w = 0.1 mJ m$^{{-2}}$, ψ = 0 ({STUDY})",
                 fontsize=9)
    save(fig, out, "fig09_fouling.png")


def fig10(views, out):
    f = views.get("fig08_09_10")
    if not f:
        return
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    for k, (phi, sub) in enumerate(by_value(f, "phi")):
        errorbar(ax, sub, lambda r: r["G"], "tGphi_c_N100", f"t_c (n_p = N/100), φ = {phi:g} ({seeds_label(sub)})",
                 color=f"C{k}")
        errorbar(ax, sub, lambda r: r["G"], "tGphi_f_N100", f"t_f (n_w = N/100), φ = {phi:g}", color=f"C{k}",
                 ls="--", marker="s")
    ax.set_title("Fig. 10: coagulation and fouling times; adhesive lower wall, R_p = 125 nm\n"
                 f"({STUDY})", fontsize=8)
    against_G(ax, "t G φ", log_y=True)
    save(fig, out, "fig10_tc_tf_vs_G.png")


def fig11(views, out):
    f = views.get("fig11")
    if not f:
        return
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    repulsive = {k: g for k, g in views.get("fig05", {}).items() if close(g["runs"][0]["phi"], 0.09)}
    if repulsive:
        errorbar(ax, repulsive, lambda r: r["G"], "eta_r", f"repulsive lower wall ({seeds_label(repulsive)})",
                 color="k", marker="D")
    for k, (gw, sub) in enumerate(by_value(f, "gamma_w")):
        off = 1 + 0.04 * (k - 1.5)  # apart, so that the error bars do not hide each other
        errorbar(ax, sub, lambda r: r["G"] * off, "eta_r", f"adhesive, γ_w = {gw * 1e3:g} mJ m$^{{-2}}$"
                 f" ({seeds_label(sub)})")
    ax.set_title(f"Fig. 11: R_p = 125 nm, γ = 0.1 mJ m$^{{-2}}$, φ = 0.09 ({STUDY})", fontsize=8)
    against_G(ax, "steady η_r (upper wall)")
    save(fig, out, "fig11_eta_vs_gamma_w.png")


def draw(views, out, slopes):
    """Every paper figure the study has points for, into `out` (Fig. 8 is study/report.py's)."""
    os.makedirs(out, exist_ok=True)
    for fig in (fig02, fig03, fig04, fig05, fig06, fig09, fig10, fig11):
        fig(views, out)
    fig07(views, out, slopes)
