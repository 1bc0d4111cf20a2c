#!/usr/bin/env python3
"""The speed-accuracy error measures of one run against another.

  perf/run_errors.py REF_RUN RUN [RUN ...]    (run folders: timeseries.csv, summary.json, cpu_s if any)

prints one line a RUN of its errors against REF_RUN, over the tGphi range
both cover:
  Rg(t)    RMS over REF's rows of the relative error of <R_g>_z (RUN
           linearly interpolated in tGphi);
  n_p(t)   RMS over REF's rows of (n_p - n_p,ref) / N;
  Rg, n_p  steady: relative error of the mean over the last 30 % of that range;
  t_c      relative error of tGphi at which n_p first reaches N/100;
  eta_r    relative error of the mean eta_r over the last 30 % of the rows.
perf/speed_accuracy.py builds its tables from these functions.
"""
import csv, json, math, os, sys


def load_run(folder):
    rows = list(csv.DictReader(open(os.path.join(folder, "timeseries.csv"))))
    s = json.load(open(os.path.join(folder, "summary.json")))
    cpu = os.path.join(folder, "cpu_s")
    return dict(t=[float(r["tGphi"]) for r in rows], rg=[float(r["Rg_z"]) for r in rows],
                np=[float(r["n_p"]) for r in rows], eta=[float(r["eta_r"]) for r in rows if r.get("eta_r")],
                s=s, N=s["n_particles"], status=s.get("status", "?"), t_end_us=float(rows[-1]["t"]) * 1e6,
                cpu=float(open(cpu).read()) if os.path.exists(cpu) else None)


def interp(t, ts, ys):
    if t <= ts[0]:
        return ys[0]
    for i in range(1, len(ts)):
        if ts[i] >= t:
            w = (t - ts[i - 1]) / (ts[i] - ts[i - 1])
            return ys[i - 1] + w * (ys[i] - ys[i - 1])
    return ys[-1]


def t_crit(d, n_crit, t_max):
    for t, n in zip(d["t"], d["np"]):
        if t > t_max + 1e-9:
            break
        if n >= n_crit:
            return t
    return None


def errors(v, r):
    t_max = min(v["t"][-1], r["t"][-1])
    rows = [i for i, t in enumerate(r["t"]) if t <= t_max + 1e-9]
    e_rg = [(interp(r["t"][i], v["t"], v["rg"]) - r["rg"][i]) / r["rg"][i] for i in rows]
    e_np = [(interp(r["t"][i], v["t"], v["np"]) - r["np"][i]) / r["N"] for i in rows]
    t0 = 0.7 * t_max

    def steady(d, key):
        xs = [x for t, x in zip(d["t"], d[key]) if t0 - 1e-9 <= t <= t_max + 1e-9]
        return sum(xs) / len(xs)

    srg_v, srg_r = steady(v, "rg"), steady(r, "rg")
    snp_v, snp_r = steady(v, "np"), steady(r, "np")
    n_crit = r["N"] / 100.0
    tc_v, tc_r = t_crit(v, n_crit, t_max), t_crit(r, n_crit, t_max)
    e_tc = None if (tc_v is None or tc_r is None) else abs(tc_v - tc_r) / tc_r
    return dict(
        t_max=t_max,
        rg_t=math.sqrt(sum(e * e for e in e_rg) / len(e_rg)),
        np_t=math.sqrt(sum(e * e for e in e_np) / len(e_np)),
        rg_s=abs(srg_v - srg_r) / srg_r,
        np_s=abs(snp_v - snp_r) / snp_r if snp_r > 0 else float("nan"),
        srg_v=srg_v, snp_v=snp_v,
        tc=e_tc, tc_v=tc_v, tc_r=tc_r)


def steady_eta(d):
    """Mean eta_r over the last 30 % of the rows (two-way runs only)."""
    xs = d["eta"]
    k = max(1, int(0.3 * len(xs)))
    return sum(xs[-k:]) / k


def eta_err(v, r):
    """Relative error of the steady eta_r (two-way runs only)."""
    if not v["eta"] or not r["eta"]:
        return None
    return abs(steady_eta(v) - steady_eta(r)) / steady_eta(r)


def pct(x):
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:.1f}%"


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    ref = load_run(sys.argv[1])
    for folder in sys.argv[2:]:
        d = load_run(folder)
        e = errors(d, ref)
        cost = "" if d["cpu"] is None else f", CPU {d['cpu']:.0f} s"
        print(f"{folder} against {sys.argv[1]}: ⟨R_g⟩(t) {pct(e['rg_t'])}, n_p(t) {pct(e['np_t'])}, "
              f"steady ⟨R_g⟩ {pct(e['rg_s'])} ({e['srg_v']:.4g} m), steady n_p {pct(e['np_s'])} ({e['snp_v']:.1f}), "
              f"t_c {pct(e['tc'])} ({e['tc_v']} against {e['tc_r']}), steady η_r {pct(eta_err(d, ref))}, "
              f"tGφ 0–{e['t_max']:.2f}{cost}")
