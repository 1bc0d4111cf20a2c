#!/usr/bin/env bash
# Speed–accuracy study (issue 7): a reference run of a small coagulation scene
# and variants that change ONE knob at a time; then perf/speed_accuracy.py
# writes the error table and the Pareto plot.
#   perf/speed_accuracy.sh [OUTDIR]        (default runs/speed_accuracy)
# Env: COAGFLOW (binary, default build/openmp/coagflow), END (end_tGphi, default 1.0),
#      EXPLICIT_END (end_tGphi of the explicit-integrator run, default 0.3),
#      FLOAT_EXE (a COAGFLOW_SINGLE_PRECISION=ON build, e.g. build/float/coagflow:
#        adds the precision variants float, float_2e-10, float_ref, float_fast,
#        float_two_way, and tol_float_floor (double at the float build's tolerance);
#        build it from the same sources as COAGFLOW so only the precision differs),
#      ONLY (space-separated run names: run just these, e.g.
#        ONLY="ref ref_seed2 base float float_2e-10"; ref and ref_seed2 are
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
# Study scene: small, fast bulk coagulation (quickstart-like), one-way, dt = 1e-10.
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
coupling = "one-way"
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
    /usr/bin/time -f "%U %S" -o "$OUT/$name.time" \
      "$exe" run "$SCENE" -o "$OUT/$name" --force "${sets[@]}" > "$OUT/$name.log" 2>&1 || true
    cpu=$(awk '{print $1+$2}' "$OUT/$name.time"); echo "$cpu" > "$OUT/$name/cpu_s"
  fi
  printf '%s\t%s\t%s\t%s\n' "$name" "$knob" "$cpu" "$*" >> "$OUT/runs.tsv"
}

# References: dt halved; two seeds show the chaotic seed-to-seed spread.
run ref        "reference dt=5e-11"           time.dt=5e-11
run ref_seed2  "reference dt=5e-11, seed 2"   time.dt=5e-11 scene.seed=2
# One knob at a time (base: dt 1e-10, implicit, skin 0.1, rebuild 0, lub on, dlvo 1e-6, one-way).
run base            "time.dt=1e-10 (base)"
run dt_2e-10        "time.dt=2e-10"                  time.dt=2e-10   # 4e-10 exceeds the implicit stable step (2.03e-10)
run skin_0.05       "time.skin=0.05"                 time.skin=0.05
run skin_0.3        "time.skin=0.3"                  time.skin=0.3
run rebuild_20      "time.rebuild_every=20"          time.rebuild_every=20
run lub_off         "lubrication.enabled=false"      lubrication.enabled=false
run dlvo_1e-3       "particles.dlvo_cutoff=1e-3"     particles.dlvo_cutoff=1e-3
run dlvo_1e-4       "particles.dlvo_cutoff=1e-4"     particles.dlvo_cutoff=1e-4
run tol_1e-6        "time.implicit_tolerance=1e-6"   time.implicit_tolerance=1e-6
run explicit_2e-11  "time.integrator=explicit, dt=2e-11 (short run)" \
                    time.integrator=explicit time.dt=2e-11 time.end_tGphi=$EXPLICIT_END
run two_way         "flow.coupling=two-way"          flow.coupling=two-way
run two_way_fs50    "two-way, fluid_steps_per_shear_time=50"  flow.coupling=two-way time.fluid_steps_per_shear_time=50
run two_way_fs200   "two-way, fluid_steps_per_shear_time=200" flow.coupling=two-way time.fluid_steps_per_shear_time=200
# The presets' numerics on the study scene (`two_way` above is the accurate preset's).
FAST="time.dt=2e-10 particles.dlvo_cutoff=1e-3 time.implicit_tolerance=1e-6"
run preset_fast         "preset fast (one-way)"  $FAST
run preset_fast_two_way "fast knobs with two-way coupling" $FAST flow.coupling=two-way
# Precision: the same knobs with a single-precision build (Real = float for the
# particle and fluid state; positions absolute). Mixed precision (positions in
# double or relative coordinates, forces in float) is not implemented.
# A float build raises the implicit tolerance to 16 float epsilons (1.9e-6), so
# tol_float_floor (double at that tolerance) separates that from rounding.
if [ -n "${FLOAT_EXE:-}" ]; then
  run tol_float_floor "double, implicit_tolerance=1.9e-6 (float's floor)" time.implicit_tolerance=1.9e-6
  RUN_EXE=$FLOAT_EXE run float       "precision float (dt=1e-10)"
  RUN_EXE=$FLOAT_EXE run float_2e-10 "precision float, dt=2e-10"   time.dt=2e-10
  RUN_EXE=$FLOAT_EXE run float_ref   "precision float, dt=5e-11"   time.dt=5e-11
  RUN_EXE=$FLOAT_EXE run float_fast  "precision float + preset fast knobs" $FAST
  RUN_EXE=$FLOAT_EXE run float_two_way "precision float, two-way coupling" flow.coupling=two-way
fi
/usr/bin/python3 perf/speed_accuracy.py "$OUT"
