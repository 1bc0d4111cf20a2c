#!/usr/bin/env bash
# The cost ratio of `accurate` to `fast` at paper scale (scene b of
# perf/paper_front.sh), measured side by side: ROUNDS alternating pairs of
# runs from the same start to t G phi = END, each on one OpenMP thread, CPU
# time (user + sys); prints each round's ratio and their median.
#   perf/paper_ratio.sh [OUTDIR]        (default runs/paper_ratio)
# Env: COAGFLOW (binary), END (default 0.2), ROUNDS (default 3),
#      FAST (the `fast` knobs, default examples/presets/fast.toml's).
# Resumable: a finished run (its cpu_s) is kept.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${COAGFLOW:-build/openmp/coagflow}
OUT=${1:-runs/paper_ratio}
END=${END:-0.2}
ROUNDS=${ROUNDS:-3}
FAST=${FAST:-"time.integrator=implicit-stiff time.dt=2e-9 particles.dlvo_cutoff=1e-3 time.implicit_tolerance=1e-1 time.fluid_steps_per_shear_time=100"}
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive OMP_PROC_BIND=false
# The scene of perf/paper_front.sh (it writes it and, with ONLY naming no run, runs nothing).
ONLY=none END=$END bash perf/paper_front.sh "$OUT" > /dev/null
SCENE="$OUT/paper_scene.toml"
one() {  # one NAME [--set K=V ...]
  local dir="$OUT/$1"; shift
  [ -f "$dir/cpu_s" ] && return 0
  /usr/bin/time -f "%U %S" -o "$dir.time" "$BIN" run "$SCENE" -o "$dir" --force "$@" > "$dir.log" 2>&1
  awk '{print $1+$2}' "$dir.time" > "$dir/cpu_s"
}
sets=()
for s in $FAST; do sets+=(--set "$s"); done
for r in $(seq "$ROUNDS"); do
  one "accurate_$r"
  one "fast_$r" "${sets[@]}"
done
for r in $(seq "$ROUNDS"); do
  a=$(cat "$OUT/accurate_$r/cpu_s"); f=$(cat "$OUT/fast_$r/cpu_s")
  echo "round $r: accurate $a s, fast $f s, ratio $(awk -v a="$a" -v f="$f" 'BEGIN {printf "%.2f", a / f}')"
done | tee "$OUT/rounds.txt"
awk '{print $NF}' "$OUT/rounds.txt" | sort -g | awk '{r[NR] = $1} END {m = NR % 2 ? r[(NR + 1) / 2] : (r[NR / 2] + r[NR / 2 + 1]) / 2; printf "median ratio %.2f (%d rounds, t G phi to '"$END"')\n", m, NR}' | tee -a "$OUT/rounds.txt"
