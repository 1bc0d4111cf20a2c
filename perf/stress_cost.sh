#!/usr/bin/env bash
# What the suspension stress and the pressure force cost a two-way step, side by side:
#   perf/stress_cost.sh [OUTDIR]          (default runs/stress_cost; ~5 min on 2 cores)
# Paper-scale scene (N = 5000, phi = 0.09, Rp = 125 nm, gamma = 0.1 mJ/m^2,
# G = 1e6 s^-1, two-way), each variant for STEPS particle steps from the same
# start, rounds alternating the variants, CPU time (user + sys) per step:
#   suspension  flow.viscous_form = "suspension" (the default: stresslets in
#               the fluid, the bulk stress and the momentum balance sampled
#               every fluid step)
#   flux        flow.viscous_form = "flux" (the same diagnostics, no stresslet)
#   pressure    the suspension form with flow.pressure_force = true
#   base        BASE, a binary without the suspension stress and its
#               diagnostics (e.g. one built from 0b10071), in its flux form;
#               skipped when BASE is unset
# for the fast numerics (implicit-stiff, dt = 1e-9 s, 25 fluid steps per shear
# time: 40 particle steps per fluid step, the most frequent fluid step of
# the presets, so the diagnostics weigh most) and the accurate ones (dt =
# 1e-10 s, implicit, 100 per shear time: 100 particle steps per fluid step).
# Env: COAGFLOW (default build/openmp/coagflow), BASE, ROUNDS (3), STEPS (2000),
# THREADS (1). Writes OUTDIR/cost.csv and prints medians and ratios.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${COAGFLOW:-build/openmp/coagflow}
BASE=${BASE:-}
OUT=${1:-runs/stress_cost}
ROUNDS=${ROUNDS:-3}
STEPS=${STEPS:-2000}
export OMP_NUM_THREADS=${THREADS:-1} OMP_WAIT_POLICY=passive OMP_PROC_BIND=false
mkdir -p "$OUT"
SCENE="$OUT/scene.toml"
cat > "$SCENE" <<TOML
[scene]
n_particles = 5000
volume_fraction = 0.09
seed = 1
[particles]
radius = 125e-9
surface_energy = 1e-4
surface_potential = 0.0
[walls]
lower = "repulsive"
[flow]
shear_rate = 1e6
coupling = "two-way"
[time]
end_tGphi = 0
[output]
progress = false
interval_tGphi = 1000
snapshot_interval_tGphi = 1000
TOML
numerics_fast=(--set time.integrator=implicit-stiff --set time.dt=1e-9 --set time.implicit_tolerance=1e-4
               --set time.fluid_steps_per_shear_time=25 --set particles.dlvo_cutoff=1e-3)
numerics_accurate=(--set time.integrator=implicit --set time.dt=1e-10)

cpu_of_run() {  # binary, run dir, args...: CPU seconds of one run
  local bin=$1 dir=$2; shift 2
  /usr/bin/time -f "%U %S" -o "$dir.time" "$bin" run "$SCENE" -o "$dir" --force --set time.max_steps=$STEPS "$@" \
    > "$dir.log" 2>&1
  awk '{print $1 + $2}' "$dir.time"
}

echo "round,numerics,variant,cpu_s,cpu_per_step_ms" > "$OUT/cost.csv"
for round in $(seq 1 "$ROUNDS"); do
  for numerics in fast accurate; do
    declare -n args="numerics_$numerics"
    for variant in suspension flux pressure base; do
      case $variant in
        suspension) bin=$BIN; extra=(--set flow.viscous_form=suspension) ;;
        flux) bin=$BIN; extra=(--set flow.viscous_form=flux) ;;
        pressure) bin=$BIN; extra=(--set flow.viscous_form=suspension --set flow.pressure_force=true) ;;
        base) [ -n "$BASE" ] || continue; bin=$BASE; extra=() ;;
      esac
      cpu=$(cpu_of_run "$bin" "$OUT/${numerics}_${variant}" "${args[@]}" "${extra[@]}")
      per=$(python3 -c "print(1e3 * $cpu / $STEPS)")
      echo "$round,$numerics,$variant,$cpu,$per" >> "$OUT/cost.csv"
      echo "round $round $numerics $variant: $cpu s CPU, $per ms/step" >&2
    done
  done
done

python3 - "$OUT/cost.csv" <<'PY'
import csv, sys, statistics
rows = list(csv.DictReader(open(sys.argv[1])))
rounds = sorted({r["round"] for r in rows})
def cost(rnd, numerics, variant):
    xs = [float(x["cpu_per_step_ms"]) for x in rows
          if x["round"] == rnd and x["numerics"] == numerics and x["variant"] == variant]
    return xs[0] if xs else None
for numerics in ("fast", "accurate"):
    line = [f"{numerics}:"]
    for v in ("suspension", "flux", "pressure", "base"):
        xs = [c for c in (cost(r, numerics, v) for r in rounds) if c is not None]
        if xs: line.append(f"{v} {statistics.median(xs):.3f} ms/step (median of {len(xs)})")
    # The ratio within each round (its runs side by side), then the median over rounds.
    for num, ref in (("suspension", "flux"), ("suspension", "base"), ("pressure", "suspension")):
        ratios = [cost(r, numerics, num) / cost(r, numerics, ref) for r in rounds
                  if cost(r, numerics, num) and cost(r, numerics, ref)]
        if ratios:
            line.append(f"{num}/{ref} {statistics.median(ratios):.3f} (median of the rounds' ratios: "
                        + " ".join(f"{x:.3f}" for x in ratios) + ")")
    print(line[0] + " " + "; ".join(line[1:]))
PY
