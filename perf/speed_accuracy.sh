#!/usr/bin/env bash
# Speed–accuracy study (issue 7): a reference run of a small coagulation scene
# and variants that change ONE knob at a time; then perf/speed_accuracy.py
# writes the error table and the Pareto plot.
#   perf/speed_accuracy.sh [OUTDIR]        (default runs/speed_accuracy)
# Env: COAGFLOW (binary, default build/openmp/coagflow), END (end_tGphi, default 1.0),
#      EXPLICIT_END (end_tGphi of the explicit-integrator run, default 0.3),
#      FLOAT_EXE (a COAGFLOW_SINGLE_PRECISION=ON build, e.g. build/float/coagflow:
#        adds the precision variants float, float_ref, float_fast, and
#        tol_float_floor (double at the float build's tolerance);
#        build it from the same sources as COAGFLOW so only the precision differs),
#      MIXED_EXE (a COAGFLOW_MIXED_PRECISION=ON build, e.g. build/mixed/coagflow:
#        positions in double, the rest float; adds mixed, mixed_ref, mixed_fast
#        and tol_float_floor),
#      REPS (runs per variant, the cheapest counts; default 1),
#      RATIO_REPS (alternating runs of base and the presets for their cost
#        ratio; default 3, 0 skips),
#      ONLY (space-separated run names: run just these, e.g.
#        ONLY="ref ref_seed2 base float float_ref"; ref and ref_seed2 are
#        always needed by the table).
# Cost is CPU time (user+sys) on ONE OpenMP thread, so a busy second core
# does not distort it.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${COAGFLOW:-build/openmp/coagflow}
OUT=${1:-runs/speed_accuracy}
END=${END:-1.0}
EXPLICIT_END=${EXPLICIT_END:-0.3}
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive OMP_PROC_BIND=false
mkdir -p "$OUT"
SCENE="$OUT/study_scene.toml"
cat > "$SCENE" <<TOML
# Study scene: small bulk coagulation (quickstart-like) with all the physics:
# two-way coupled fluid, implicit hydrodynamics, dt = 1e-10 (= the accurate preset).
[scene]
n_particles = 300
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
dt = 1e-10
end_tGphi = $END
[output]
interval_tGphi = 0.01
snapshot_interval_tGphi = 100
progress = false
TOML

: > "$OUT/runs.tsv"
# run NAME KNOB-DESCRIPTION --set ... : one run, CPU time appended to runs.tsv.
# RUN_EXE=path run ... uses another executable (the precision variants).
run() {
  local name=$1 knob=$2; shift 2
  local exe=${RUN_EXE:-$BIN}
  if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" $name "* ]]; then return 0; fi
  local sets=() s
  for s in "$@"; do sets+=(--set "$s"); done
  local t0 cpu
  # a finished run of the same NAME is kept (FORCE=1 reruns all); delete its folder after changing its knobs
  if [ -f "$OUT/$name/summary.json" ] && [ -f "$OUT/$name/cpu_s" ] && [ -z "${FORCE:-}" ]; then
    echo "== $name (kept)"; cpu=$(cat "$OUT/$name/cpu_s")
  else
    echo "== $name: $*"
    "$exe" check "$SCENE" "${sets[@]}" > /dev/null
    local rep best=""
    for rep in $(seq "${REPS:-1}"); do  # the cheapest of REPS identical runs: the machine is shared
      /usr/bin/time -f "%U %S" -o "$OUT/$name.time" \
        "$exe" run "$SCENE" -o "$OUT/$name" --force "${sets[@]}" > "$OUT/$name.log" 2>&1 || true
      cpu=$(awk '{print $1+$2}' "$OUT/$name.time")
      best=$(/usr/bin/python3 -c "print(min(float('$cpu'), float('${best:-inf}')))")
    done
    cpu=$best; echo "$cpu" > "$OUT/$name/cpu_s"
  fi
  printf '%s\t%s\t%s\t%s\n' "$name" "$knob" "$cpu" "$*" >> "$OUT/runs.tsv"
}

# References: dt halved; two seeds show the chaotic seed-to-seed spread.
run ref        "reference dt=5e-11"           time.dt=5e-11
run ref_seed2  "reference dt=5e-11, seed 2"   time.dt=5e-11 scene.seed=2
# One knob at a time from the accurate preset's numerics (base: two-way, dt 1e-10,
# implicit tolerance 1e-10, skin 0.1, rebuild 0, lubrication on, dlvo 1e-6,
# 100 fluid steps per shear time, fluid solver tolerance 1e-8).
run base            "time.dt=1e-10 (base = accurate)"
run dt_2e-10        "time.dt=2e-10"                  time.dt=2e-10
run dt_4e-10        "time.dt=4e-10"                  time.dt=4e-10   # 5 steps per hydration period; Verlet-stable below period/pi = 6.5e-10
run skin_0.05       "time.skin=0.05"                 time.skin=0.05
run skin_0.3        "time.skin=0.3"                  time.skin=0.3
run rebuild_20      "time.rebuild_every=20"          time.rebuild_every=20
run lub_off         "lubrication.enabled=false"      lubrication.enabled=false
run dlvo_1e-3       "particles.dlvo_cutoff=1e-3"     particles.dlvo_cutoff=1e-3
run dlvo_1e-4       "particles.dlvo_cutoff=1e-4"     particles.dlvo_cutoff=1e-4
run tol_1e-6        "time.implicit_tolerance=1e-6"   time.implicit_tolerance=1e-6
run tol_1e-5        "time.implicit_tolerance=1e-5"   time.implicit_tolerance=1e-5
run fluid_tol_1e-6  "flow.solver_tolerance=1e-6"     flow.solver_tolerance=1e-6
run explicit_2e-11  "time.integrator=explicit, dt=2e-11 (short run)" \
                    time.integrator=explicit time.dt=2e-11 time.end_tGphi=$EXPLICIT_END
run one_way         "flow.coupling=one-way"          flow.coupling=one-way
run fs50            "time.fluid_steps_per_shear_time=50"  time.fluid_steps_per_shear_time=50
run fs200           "time.fluid_steps_per_shear_time=200" time.fluid_steps_per_shear_time=200
# The implicit-stiff integrator (the stiff normal forces and the sliding
# springs in the implicit solve) with the fast preset's other knobs, at
# larger steps.
STIFF="time.integrator=implicit-stiff particles.dlvo_cutoff=1e-3 time.implicit_tolerance=1e-5 time.fluid_steps_per_shear_time=50"
for dt in 1e-9 2e-9 4e-9 1e-8; do
  run "stiff_dt_$dt" "implicit-stiff + fast knobs, dt=$dt" $STIFF time.dt=$dt
done
run stiff_dt_2e-9_fs25 "implicit-stiff + fast knobs, dt=2e-9, 25 fluid steps per shear time" \
    $STIFF time.dt=2e-9 time.fluid_steps_per_shear_time=25
for dt in 2e-9 4e-9 1e-8; do
  run "stiff_dt_${dt}_fs10" "implicit-stiff + fast knobs, dt=$dt, 10 fluid steps per shear time" \
      $STIFF time.dt=$dt time.fluid_steps_per_shear_time=10
done
# One more knob on top of 4e-9 s and 10 fluid steps per shear time.
S4="$STIFF time.dt=4e-9 time.fluid_steps_per_shear_time=10"
run stiff_dt_4e-9_fs10_skin0.3 "implicit-stiff, dt=4e-9, fs10, skin 0.3" $S4 time.skin=0.3
run stiff_dt_4e-9_fs10_tol1e-4 "implicit-stiff, dt=4e-9, fs10, implicit tolerance 1e-4" $S4 time.implicit_tolerance=1e-4
run stiff_dt_4e-9_fs5 "implicit-stiff, dt=4e-9, 5 fluid steps per shear time" $S4 time.fluid_steps_per_shear_time=5
run stiff_dt_4e-9_fs5_tol1e-4 "implicit-stiff, dt=4e-9, fs5, implicit tolerance 1e-4" \
    $S4 time.implicit_tolerance=1e-4 time.fluid_steps_per_shear_time=5
run stiff_dt_1e-9_tol1e-4 "implicit-stiff, dt=1e-9, implicit tolerance 1e-4" $STIFF time.dt=1e-9 time.implicit_tolerance=1e-4
run stiff_dt_1e-9_fs25_tol1e-4 "implicit-stiff, dt=1e-9, fs25, implicit tolerance 1e-4" \
    $STIFF time.dt=1e-9 time.implicit_tolerance=1e-4 time.fluid_steps_per_shear_time=25
for dt in 1e-9 2e-9; do
  run "stiff_dt_${dt}_fs5_tol1e-4" "implicit-stiff, dt=$dt, fs5, implicit tolerance 1e-4" \
      $STIFF time.dt=$dt time.implicit_tolerance=1e-4 time.fluid_steps_per_shear_time=5
done
run stiff_dt_6e-9_fs10 "implicit-stiff, dt=6e-9, fs10" $STIFF time.dt=6e-9 time.fluid_steps_per_shear_time=10
run implicit_dt_1e-9 "implicit (stiff forces explicit) + fast knobs, dt=1e-9" \
    particles.dlvo_cutoff=1e-3 time.implicit_tolerance=1e-5 time.fluid_steps_per_shear_time=50 time.dt=1e-9
# The presets (examples/presets/): `base` is accurate's numerics on the study scene.
FAST="time.integrator=implicit-stiff time.dt=2e-9 particles.dlvo_cutoff=1e-3 time.implicit_tolerance=1e-1 time.fluid_steps_per_shear_time=100"
FAST_ONE_WAY="flow.coupling=one-way time.dt=2e-10 particles.dlvo_cutoff=1e-3 time.implicit_tolerance=1e-6"
OLD_FAST="time.dt=4e-10 particles.dlvo_cutoff=1e-3 time.implicit_tolerance=1e-5 time.fluid_steps_per_shear_time=50"
run preset_fast         "preset fast"          $FAST
run fast_tol_1e-2       "preset fast, implicit tolerance 1e-2" $FAST time.implicit_tolerance=1e-2
for dt in 1e-9 4e-9 8e-9; do
  run "fast_dt_$dt"     "preset fast, dt=$dt" $FAST time.dt=$dt
done
run old_fast            "the earlier fast preset (implicit, dt=4e-10)" $OLD_FAST
run preset_fast_one_way "preset fast_one_way"  $FAST_ONE_WAY
# Precision: the same knobs with a single-precision build (Real = float for the
# particle and fluid state; positions absolute) and a mixed one (positions in
# double, the rest float). Both raise the implicit tolerance to 16 float
# epsilons (1.9e-6), so tol_float_floor (double at that tolerance) separates
# that from rounding.
if [ -n "${FLOAT_EXE:-}" ] || [ -n "${MIXED_EXE:-}" ]; then
  run tol_float_floor "double, implicit_tolerance=1.9e-6 (float's floor)" time.implicit_tolerance=1.9e-6
fi
if [ -n "${FLOAT_EXE:-}" ]; then
  RUN_EXE=$FLOAT_EXE run float       "precision float (dt=1e-10)"
  RUN_EXE=$FLOAT_EXE run float_ref   "precision float, dt=5e-11"   time.dt=5e-11
  RUN_EXE=$FLOAT_EXE run float_fast  "precision float + preset fast knobs" $FAST
fi
if [ -n "${MIXED_EXE:-}" ]; then
  RUN_EXE=$MIXED_EXE run mixed       "precision mixed (dt=1e-10)"
  RUN_EXE=$MIXED_EXE run mixed_ref   "precision mixed, dt=5e-11"   time.dt=5e-11
  RUN_EXE=$MIXED_EXE run mixed_fast  "precision mixed + preset fast knobs" $FAST
fi
# The presets' cost ratio, measured side by side: the table's costs come
# from runs minutes apart on a shared machine, so base and the presets are
# also run alternately RATIO_REPS times (default 3; 0 skips), and
# speed_accuracy.py reports the ratios of the medians.
if [ "${RATIO_REPS:-3}" -gt 0 ]; then
  : > "$OUT/ratios.tsv"
  for rep in $(seq "${RATIO_REPS:-3}"); do
    for spec in "base|" "preset_fast|$FAST" "preset_fast_one_way|$FAST_ONE_WAY" "old_fast|$OLD_FAST"; do
      name=${spec%%|*}
      sets=()
      for s in ${spec#*|}; do sets+=(--set "$s"); done
      echo "== side by side $rep: $name"
      /usr/bin/time -f "%U %S" -o "$OUT/side_by_side.time" \
        "$BIN" run "$SCENE" -o "$OUT/side_by_side" --force "${sets[@]}" > /dev/null 2>&1 || true
      printf '%s\t%s\n' "$name" "$(awk '{print $1+$2}' "$OUT/side_by_side.time")" >> "$OUT/ratios.tsv"
    done
  done
fi
/usr/bin/python3 perf/speed_accuracy.py "$OUT"
