#!/usr/bin/env bash
# Relative viscosity eta_r of a non-adhesive, repulsive suspension against phi,
# measured with the two-way coupled fluid as a numerical Couette viscometer
# (docs/physics.md §7: eta = <F_x,top> / (L^2 G eta_f)) and from the bulk
# stress (eta_r_bulk, docs/outputs.md). Results: docs/viscosity.md.
#
#   examples/viscosity_vs_phi.sh [OUTDIR]        (about 15-25 min on 2 cores)
#
# The box edge is fixed (L = 3 um = 24 Rp, a 9^3 fluid grid, unless L is set) and
# N is chosen per phi, so every run has the same viscous diffusion time
# L^2 rho_f/eta_f = 9 us and the same grid; phi is then derived by coagflow from N and L.
# Environment overrides: COAGFLOW (binary), PHIS, END_TIME (s), DT (s), G (1/s),
# VISCOUS_FORM ("suspension", the default, "flux" or "paper": flow.viscous_form),
# L (box edge, m), NS (particle counts instead of PHIS: runs n_<N>), EPS_OUT
# (lubrication.eps_out, default 1: see below), EXTRA (more `--set key=value`
# arguments for every run, e.g. the fast numerics).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
COAGFLOW="${COAGFLOW:-$here/../build/openmp/coagflow}"
OUT="${1:-viscosity_runs}"
PHIS="${PHIS:-0.02 0.05 0.1 0.2 0.3}"
L="${L:-3.0e-6}"   # box edge, m
R=125e-9           # particle radius, m
G="${G:-1e6}"      # shear rate, 1/s: box Re = rho G L^2/eta = 9, particle Re = 0.016
DT="${DT:-2e-10}"  # particle step, s: the implicit integrator's stable step (coagflow check)
END_TIME="${END_TIME:-1.5e-5}"   # s: 1.7 L^2/nu, 16 decay times L^2/(pi^2 nu) of the slowest viscous mode
VISCOUS_FORM="${VISCOUS_FORM:-suspension}"
# The squeeze lubrication's outer edge, in R: the grid (dx = 2.67 R) resolves
# none of a pair's flow, so the window reaches a gap of R here, not the scene
# default 0.5 R; at 0.5 R phi = 0.3 reads 12.5 % below Krieger-Dougherty, at
# 1 R 2 % (docs/viscosity.md, "The lubrication window").
EPS_OUT="${EPS_OUT:-1.0}"
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}" OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"
mkdir -p "$OUT"

# Non-adhesive, repulsive: no JKR adhesion, no van der Waals, no double layer ->
# Hertz contacts + normal lubrication + hydration walls; no clusters form.
common=(
  --set scene.box=$L --set scene.seed=1
  --set particles.radius=$R --set particles.surface_energy=0
  --set particles.hamaker=0 --set particles.surface_potential=0
  --set walls.lower=repulsive
  --set flow.shear_rate=$G --set flow.coupling=two-way --set flow.viscous_form=$VISCOUS_FORM
  --set lubrication.eps_out=$EPS_OUT
  --set time.dt=$DT --set time.end_tGphi=0 --set time.end_time=$END_TIME
  --set output.progress=false --set output.steady_window=0.5
  --set output.snapshot_interval_tGphi=1000
)
scene="$OUT/empty.toml"; : > "$scene"   # an empty scene = the paper's base case; all changes via --set

run_one() {   # name, N
  local name=$1 n=$2 phi
  phi=$(python3 -c "import math; print($n*4/3*math.pi*$R**3/$L**3)")
  # ~50 output rows per run whatever phi is (interval_tGphi is in t G phi)
  local iv; iv=$(python3 -c "print($END_TIME*$G*$phi/50)")
  echo "== $name: N=$n phi=$phi" >&2
  # shellcheck disable=SC2086  # EXTRA is a list of arguments
  "$COAGFLOW" run "$scene" -o "$OUT/$name" --force "${common[@]}" ${EXTRA:-} \
      --set scene.n_particles=$n --set output.interval_tGphi=$iv > "$OUT/$name.stdout" 2>&1
}

# "Particle-free" reference: the program needs N >= 1, so one particle (phi = 2.9e-4).
run_one free 1
names=()
if [ -n "${NS:-}" ]; then
  for n in $NS; do run_one "n_$n" "$n"; names+=("n_$n"); done
else
  for phi in $PHIS; do
    n=$(python3 -c "import math; print(round($phi*$L**3/(4/3*math.pi*$R**3)))")
    run_one "phi_$phi" "$n"
    names+=("phi_$phi")
  done
fi

python3 - "$OUT" "${names[@]}" <<'PY' | tee "$OUT/table.md"
import json, sys, os
out, names = sys.argv[1], sys.argv[2:]
print("| run | N | phi | eta_r wall (mean +- std, last 50%) | eta_r bulk | eta_r(t_end) | Einstein | Batchelor | Krieger-Dougherty | status |")
print("|---|---|---|---|---|---|---|---|---|---|")
for name in ["free"] + names:
    s = json.load(open(os.path.join(out, name, "summary.json")))
    L = s["box_m"]; R = s["scene"]["particles"]["radius"]; N = s["n_particles"]
    phi = N * 4/3*3.141592653589793*R**3 / L**3
    e = s["steady"]["eta_r_window"]
    b = s["steady"].get("eta_r_bulk", {"mean": None, "std": None})
    bulk = "-" if b["mean"] is None else f"{b['mean']:.4f} +- {b['std']:.4f}"
    last = open(os.path.join(out, name, "timeseries.csv")).read().strip().splitlines()
    hdr = last[0].split(","); row = last[-1].split(",")
    eta_end = float(row[hdr.index("eta_r_window")])
    ein = 1 + 2.5*phi; bat = ein + 6.2*phi**2; kd = (1 - phi/0.64)**(-2.5*0.64)
    print(f"| {name} | {N} | {phi:.4f} | {e['mean']:.4f} +- {e['std']:.4f} | {bulk} | {eta_end:.4f} | {ein:.4f} | {bat:.4f} | {kd:.4f} | {s['status']} |")
PY
