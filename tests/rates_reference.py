#!/usr/bin/env python3
"""`coagflow rates` on a run with a known answer (docs/rates.md).

The orthokinetic check (examples/rates/orthokinetic.toml): 2000 particles at
phi = 0.005 in one-way simple shear, no lubrication, no DLVO, sticking on
contact. Every particle follows its streamline until it touches another, so
singlets collide at Smoluchowski's beta(1,1) = (4/3) G d^3: the measured
alpha_11 must lie within 15 % of 1 and its 95 % interval must hold 1. Then
against an independent count in this script: beta(1,1) from events.csv
directly (pairs N1 (N1 - 1) / 2 integrated between events), the whole run
and a window; two copies of the run pool to the same beta with twice the
counts; a copy whose summary says twice the shear rate forms a second group
(rates_by_group.csv, alpha halved); and bad input is refused with its
reason and nothing written.

usage: rates_reference.py COAGFLOW WORK_DIR
"""
import csv
import json
import os
import shutil
import subprocess
import sys

from run_support import run


def rates(exe, *args):
    done = subprocess.run([exe, "rates", *args], capture_output=True, text=True)
    return done.returncode, done.stdout + done.stderr


def beta11_by_hand(run_dir, t_from=0.0, t_to=None):
    """(collisions, beta) of singlet pairs from events.csv and summary.json alone."""
    with open(os.path.join(run_dir, "summary.json")) as f:
        s = json.load(f)
    n, volume = s["n_particles"], s["box_m"] ** 3
    if t_to is None:
        t_to = s["steps"] * s["scene"]["time"]["dt"]
    singles, t_last, exposure, collisions = n, 0.0, 0.0, 0
    with open(os.path.join(run_dir, "events.csv")) as f:
        for e in csv.DictReader(f):
            t = float(e["t"])
            span = min(t, t_to) - max(t_last, t_from)
            if span > 0:
                exposure += singles * (singles - 1) / 2 * span
            t_last = max(t_last, t)
            before = [int(x) for x in e["sizes_before"].split(";")] if e["sizes_before"] else []
            after = [int(x) for x in e["sizes_after"].split(";")] if e["sizes_after"] else []
            if e["kind"] in ("aggregation", "breakage", "erosion"):
                singles += after.count(1) - before.count(1)
                if e["kind"] == "aggregation" and t_from < t <= t_to:
                    collisions += 1 if sorted(before)[:2] == [1, 1] else 0
    span = t_to - max(t_last, t_from)
    if span > 0:
        exposure += singles * (singles - 1) / 2 * span
    return collisions, collisions * volume / exposure


def close(a, b, rel=1e-9):
    return abs(a - b) <= rel * abs(b)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    exe, work = sys.argv[1:]
    source = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    failures = []
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    ortho = run(exe, os.path.join(source, "examples", "rates", "orthokinetic.toml"), os.path.join(work, "ortho.run"))
    code, out = rates(exe, ortho)
    if code != 0:
        sys.exit(f"coagflow rates exited {code}:\n{out}")
    with open(os.path.join(ortho, "rates", "rates.json")) as f:
        r = json.load(f)
    alpha = r["smoluchowski"]["alpha_11"]
    print(f"orthokinetic: {r['beta_11']['count']:g} singlet collisions, alpha_11 = {alpha['value']:.3f} "
          f"[{alpha['lo']:.3f}, {alpha['hi']:.3f}]")
    if not abs(alpha["value"] - 1) <= 0.15:
        failures.append(f"alpha_11 = {alpha['value']:.3f}: not within 15 % of Smoluchowski's 1")
    if not alpha["lo"] <= 1 <= alpha["hi"]:
        failures.append(f"the 95 % interval [{alpha['lo']:.3f}, {alpha['hi']:.3f}] of alpha_11 misses 1")
    if r["beta_11"]["count"] < 150:
        failures.append("too few singlet collisions for the check to mean anything")

    count, beta = beta11_by_hand(ortho)
    if count != r["beta_11"]["count"] or not close(r["beta_11"]["value"], beta):
        failures.append(f"beta_11 {r['beta_11']['value']:.6g} from {r['beta_11']['count']:g} collisions; "
                        f"by hand {beta:.6g} from {count}")
    with open(os.path.join(ortho, "rates", "aggregation.csv")) as f:
        first = next(csv.DictReader(f))
    if (first["i_largest"], first["j_largest"]) != ("1", "1") or not close(float(first["beta_m3_per_s"]), beta, 1e-7):
        failures.append(f"aggregation.csv's first row {first} is not beta(1,1)")

    # A window: only its events, only its exposure.
    g_phi = r["shear_rate"] * r["volume_fraction"]
    code, out = rates(exe, ortho, "-o", os.path.join(work, "window"), "--from-tGphi", "0.02", "--to-tGphi", "0.08")
    with open(os.path.join(work, "window", "rates.json")) as f:
        w = json.load(f)
    count, beta = beta11_by_hand(ortho, 0.02 / g_phi, 0.08 / g_phi)
    if code != 0 or count != w["beta_11"]["count"] or not close(w["beta_11"]["value"], beta):
        failures.append(f"window 0.02-0.08: beta_11 {w['beta_11']['value']:.6g} ({w['beta_11']['count']:g}), "
                        f"by hand {beta:.6g} ({count})")

    # Two copies pool: the same beta, twice the counts.
    twin = os.path.join(work, "twin.run")
    shutil.copytree(ortho, twin, ignore=shutil.ignore_patterns("rates"))
    code, out = rates(exe, ortho, twin, "-o", os.path.join(work, "pooled"))
    with open(os.path.join(work, "pooled", "rates.json")) as f:
        p = json.load(f)
    if code != 0 or p["beta_11"]["count"] != 2 * r["beta_11"]["count"] or \
            not close(p["beta_11"]["value"], r["beta_11"]["value"], 1e-12) or len(p["runs"]) != 2:
        failures.append(f"two copies pooled: {p['beta_11']} against one: {r['beta_11']}")

    # A run whose summary says G = 2e5 is another group; its alpha is half.
    other = os.path.join(work, "sweep", "other.run")
    shutil.copytree(ortho, other, ignore=shutil.ignore_patterns("rates"))
    shutil.copytree(ortho, os.path.join(work, "sweep", "ortho.run"), ignore=shutil.ignore_patterns("rates"))
    with open(os.path.join(other, "summary.json")) as f:
        s = json.load(f)
    s["scene"]["flow"]["shear_rate"] = 2 * s["scene"]["flow"]["shear_rate"]
    with open(os.path.join(other, "summary.json"), "w") as f:
        json.dump(s, f)
    code, out = rates(exe, os.path.join(work, "sweep"), "-o", os.path.join(work, "groups"))
    table = []
    if os.path.exists(os.path.join(work, "groups", "rates_by_group.csv")):
        with open(os.path.join(work, "groups", "rates_by_group.csv")) as f:
            table = list(csv.DictReader(f))
    if code != 0 or len(table) != 2 or "flow.shear_rate" not in table[0]:
        failures.append(f"a folder of two runs at two shear rates: exit {code}, table {table}\n{out}")
    else:
        a = {float(row["flow.shear_rate"]): float(row["alpha_11"]) for row in table}
        g = r["shear_rate"]
        if not close(a[2 * g], a[g] / 2, 1e-7) or not os.path.exists(
                os.path.join(work, "groups", f"shear_rate={2 * g}", "aggregation.csv")):
            failures.append(f"groups: alpha_11 by shear rate {a}")

    # Bad input: its reason, nothing written.
    broken = os.path.join(work, "broken.run")
    shutil.copytree(ortho, broken, ignore=shutil.ignore_patterns("rates"))
    with open(os.path.join(broken, "events.csv")) as f:
        lines = f.readlines()
    with open(os.path.join(broken, "events.csv"), "w") as f:
        f.writelines(lines[:1] + lines[2:])  # the first collision lost
    for args, want_code, want_text in [
            ([broken], 1, "does not explain timeseries.csv"),
            ([ortho, twin], 2, "give -o DIR"),
            ([ortho, "--steady", "--from-tGphi", "0.01"], 2, "not both"),
            ([ortho, "--from-tGphi", "1"], 1, "is empty"),
            ([ortho, "--confidence", "95"], 2, "between 0 and 1")]:
        target = os.path.join(work, "refused")
        code, out = rates(exe, *args, *([] if "give -o" in want_text else ["-o", target]))
        if code != want_code or want_text not in out or os.path.exists(target) or \
                os.path.exists(os.path.join(broken, "rates")):
            failures.append(f"coagflow rates {' '.join(args)}: exit {code} (want {want_code}), "
                            f"'{want_text}' wanted in: {out.strip()}")
    for line in failures:
        print("FAIL:", line)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
