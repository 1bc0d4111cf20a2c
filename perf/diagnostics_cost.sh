#!/usr/bin/env bash
# What the diagnostics between the rows cost a run, side by side:
#   perf/diagnostics_cost.sh [OUTDIR]     (default runs/diagnostics_cost; ~6 min on 2 cores)
# Paper-scale scene with the adhesive lower wall (N = 5000, phi = 0.09,
# Rp = 125 nm, gamma = gamma_w = 0.1 mJ/m^2, G = 1e6 s^-1, two-way, the fast
# numerics), STEPS particle steps from the same start, rounds alternating
#   none      output.crossing_check_steps = 0, output.events_check_steps = 0
#   crossing  the step-resolved t_c, t_f every 10 steps (the default), no events
#   events    events.csv every 10 steps (the default), no crossing checks
#   default   both every 10 steps
#   every     both every step
# With the adhesive wall n_w stays open (N/3 is not reached), so every
# crossing check counts n_p and labels the clusters for n_w: the most a check
# can cost. CPU time (user + sys) per step.
# Env: COAGFLOW (default build/openmp/coagflow), ROUNDS (3), STEPS (2000),
# THREADS (1). Writes OUTDIR/cost.csv and prints medians and ratios.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${COAGFLOW:-build/openmp/coagflow}
OUT=${1:-runs/diagnostics_cost}
ROUNDS=${ROUNDS:-3}
STEPS=${STEPS:-2000}
export OMP_NUM_THREADS=${THREADS:-1} OMP_WAIT_POLICY=passive OMP_PROC_BIND=false
mkdir -p "$OUT"
SCENE="$OUT/scene.toml"
sed -e 's/^lower = "repulsive"/lower = "adhesive"/' -e 's/^shear_rate = 1e5/shear_rate = 1e6/' \
    -e 's/^end_tGphi = 3.57/end_tGphi = 0/' -e 's/^interval_tGphi = 0.01/interval_tGphi = 1000/' \
    study/scenes/paper_fast.toml > "$SCENE"
grep -q 'lower = "adhesive"' "$SCENE" && grep -q 'shear_rate = 1e6' "$SCENE" || { echo "scene edit failed" >&2; exit 1; }

echo "round,variant,cpu_s,cpu_per_step_ms" > "$OUT/cost.csv"
declare -A KNOBS=([none]="0 0" [crossing]="10 0" [events]="0 10" [default]="10 10" [every]="1 1")
VARIANTS="none crossing events default every"
for round in $(seq 1 "$ROUNDS"); do
  for v in $VARIANTS; do
    read -r crossing events <<< "${KNOBS[$v]}"
    dir="$OUT/$v"
    /usr/bin/time -f "%U %S" -o "$dir.time" "$BIN" run "$SCENE" -o "$dir" --force --set time.max_steps=$STEPS \
      --set output.crossing_check_steps=$crossing --set output.events_check_steps=$events > "$dir.log" 2>&1
    cpu=$(awk '{print $1 + $2}' "$dir.time")
    echo "$round,$v,$cpu,$(python3 -c "print(1e3 * $cpu / $STEPS)")" >> "$OUT/cost.csv"
    echo "round $round $v: $cpu s CPU" >&2
  done
done

python3 - "$OUT/cost.csv" $VARIANTS <<'PY'
import csv, sys, statistics
rows = list(csv.DictReader(open(sys.argv[1])))
cost = {(r["round"], r["variant"]): float(r["cpu_per_step_ms"]) for r in rows}
rounds = sorted({r["round"] for r in rows})
for v in sys.argv[2:]:
    xs = [cost[(r, v)] for r in rounds]
    ratios = [cost[(r, v)] / cost[(r, "none")] for r in rounds]
    print(f"{v}: {statistics.median(xs):.3f} ms/step (median of {len(xs)}), against none: "
          f"{statistics.median(ratios):.4f} (rounds: " + " ".join(f"{x:.4f}" for x in ratios) + ")")
PY
