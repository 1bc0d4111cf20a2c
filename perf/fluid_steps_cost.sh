#!/usr/bin/env bash
# What the fluid steps cost the fast numerics, side by side:
#   perf/fluid_steps_cost.sh [OUTDIR]     (default runs/fluid_steps_cost; ~3 min on 2 cores)
# The study's paper-scale scene (study/scenes/paper_fast.toml: N = 5000,
# phi = 0.09, Rp = 125 nm, two-way, implicit-stiff at dt = 1e-9 s) at shear
# rate G (default 1e5 s^-1), STEPS particle steps from the same start, rounds
# alternating time.fluid_steps_per_shear_time = 25 and 100 (a fluid step every
# 1 / (25 G) or 1 / (100 G)). CPU time (user + sys, the set-up included) per step.
# Env: COAGFLOW (default build/openmp/coagflow), G, ROUNDS (3), STEPS (10000),
# THREADS (1). Writes OUTDIR/cost.csv and prints medians and the ratio.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${COAGFLOW:-build/openmp/coagflow}
OUT=${1:-runs/fluid_steps_cost}
G=${G:-1e5}
ROUNDS=${ROUNDS:-3}
STEPS=${STEPS:-10000}
export OMP_NUM_THREADS=${THREADS:-1} OMP_WAIT_POLICY=passive OMP_PROC_BIND=false
mkdir -p "$OUT"
echo "round,fluid_steps_per_shear_time,cpu_s,cpu_per_step_ms" > "$OUT/cost.csv"
for round in $(seq 1 "$ROUNDS"); do
  for n in 25 100; do
    dir="$OUT/fluid_$n"
    /usr/bin/time -f "%U %S" -o "$dir.time" "$BIN" run study/scenes/paper_fast.toml -o "$dir" --force \
      --set flow.shear_rate=$G --set time.fluid_steps_per_shear_time=$n --set time.max_steps=$STEPS \
      --set time.end_tGphi=0 --set output.interval_tGphi=1000 --set output.snapshot_interval_tGphi=1000 > "$dir.log" 2>&1
    cpu=$(awk '{print $1 + $2}' "$dir.time")
    echo "$round,$n,$cpu,$(python3 -c "print(1e3 * $cpu / $STEPS)")" >> "$OUT/cost.csv"
    echo "round $round, $n fluid steps per shear time: $cpu s CPU" >&2
  done
done
python3 - "$OUT/cost.csv" <<'PY'
import csv, sys, statistics
rows = list(csv.DictReader(open(sys.argv[1])))
cost = {(r["round"], r["fluid_steps_per_shear_time"]): float(r["cpu_per_step_ms"]) for r in rows}
rounds = sorted({r["round"] for r in rows})
for n in ("25", "100"):
    print(f"{n} fluid steps per shear time: {statistics.median(cost[(r, n)] for r in rounds):.3f} ms/step (median of {len(rounds)})")
ratios = [cost[(r, "100")] / cost[(r, "25")] for r in rounds]
print(f"100 / 25: {statistics.median(ratios):.3f} (rounds: " + " ".join(f"{x:.3f}" for x in ratios) + ")")
PY
