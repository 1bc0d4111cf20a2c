#!/usr/bin/env bash
# The speed–accuracy front at paper scale (issue 23, scene b): N = 5000,
# phi = 0.09, Rp = 125 nm, gamma = 0.1 mJ/m^2, psi = 0, G = 1e5 s^-1, two-way
# coupled fluid, repulsive walls, to t G phi = END (default 1).
#   perf/paper_front.sh [OUTDIR]           (default runs/paper_front)
# Env: COAGFLOW (binary, default build/openmp/coagflow), END,
#      ONLY (space-separated run names; default: all, in the order below),
#      THREADS (OpenMP threads a run, default 1).
# Resumable: a run with a summary.json is kept; one with a checkpoint.h5 but
# no summary is resumed (`coagflow resume`) and its CPU time summed over the
# parts (cpu_parts). Cost is CPU time (user + sys), so runs sharing the
# machine do not distort it. Then perf/speed_accuracy.py writes table.md.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${COAGFLOW:-build/openmp/coagflow}
OUT=${1:-runs/paper_front}
END=${END:-1.0}
export OMP_NUM_THREADS=${THREADS:-1} OMP_WAIT_POLICY=passive OMP_PROC_BIND=false
mkdir -p "$OUT"
SCENE="$OUT/paper_scene.toml"
cat > "$SCENE" <<TOML
# Paper-scale scene with the accurate preset's numerics (examples/presets/accurate.toml).
[scene]
n_particles = 5000
volume_fraction = 0.09
seed = 1
[particles]
radius = 125e-9
surface_energy = 1e-4
surface_potential = 0.0
dlvo_cutoff = 1e-6
[walls]
lower = "repulsive"
[flow]
shear_rate = 1e5
coupling = "two-way"
[lubrication]
enabled = true
[time]
dt = 1e-10
integrator = "implicit"
implicit_tolerance = 1e-10
fluid_steps_per_shear_time = 100
end_tGphi = $END
[output]
interval_tGphi = 0.01
snapshot_interval_tGphi = 100
checkpoint_interval_s = 120
progress = false
TOML

# run NAME KNOB-DESCRIPTION --set ...: one run (kept if finished, resumed if
# interrupted); its knob description and CPU time stay in its folder.
run() {
  local name=$1 knob=$2; shift 2
  if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" $name "* ]]; then return 0; fi
  local sets=() s
  for s in "$@"; do sets+=(--set "$s"); done
  local dir="$OUT/$name"
  if [ -f "$dir/summary.json" ] && [ -f "$dir/cpu_s" ]; then
    echo "== $name (kept)"
    return 0
  fi
  if [ -f "$dir/checkpoint.h5" ]; then
    echo "== $name (resumed): $*"
    /usr/bin/time -f "%U %S" -o "$dir.time" "$BIN" resume "$dir" > "$dir.log" 2>&1 || true
  else
    echo "== $name: $*"
    "$BIN" check "$SCENE" "${sets[@]}" > /dev/null
    mkdir -p "$dir.parts"; rm -f "$dir.parts/cpu"
    /usr/bin/time -f "%U %S" -o "$dir.time" \
      "$BIN" run "$SCENE" -o "$dir" --force "${sets[@]}" > "$dir.log" 2>&1 || true
  fi
  awk '{print $1+$2}' "$dir.time" >> "$dir.parts/cpu"
  [ -f "$dir/summary.json" ] || { echo "   $name did not finish (see $dir.log)"; return 0; }
  awk '{s+=$1} END {print s}' "$dir.parts/cpu" > "$dir/cpu_s"
  printf '%s\t%s\n' "$knob" "$*" > "$dir/knob"
}

# `accurate` with two seeds: the reference and the seed-to-seed spread.
run ref        "accurate (dt 1e-10)"
run ref_seed2  "accurate, seed 2"        scene.seed=2
# The front: the former fast preset, and larger steps with the implicit-stiff integrator.
run old_fast   "fast preset (implicit, dt 4e-10)" \
               time.dt=4e-10 particles.dlvo_cutoff=1e-3 time.implicit_tolerance=1e-5 time.fluid_steps_per_shear_time=50
STIFF="time.integrator=implicit-stiff particles.dlvo_cutoff=1e-3 time.implicit_tolerance=1e-5 time.fluid_steps_per_shear_time=50"
for dt in 1e-9 2e-9 4e-9 1e-8; do
  run "stiff_dt_$dt" "implicit-stiff + fast knobs, dt $dt" $STIFF time.dt=$dt
done
for dt in 2e-9 4e-9 1e-8; do
  run "stiff_dt_${dt}_fs10" "implicit-stiff + fast knobs, dt $dt, 10 fluid steps per shear time" \
      $STIFF time.dt=$dt time.fluid_steps_per_shear_time=10
done
# The candidates for `fast`: one more knob on top of 4e-9 s and 10 fluid steps per shear time.
S4="$STIFF time.dt=4e-9 time.fluid_steps_per_shear_time=10"
run stiff_dt_4e-9_fs10_tol1e-4 "implicit-stiff, dt 4e-9, fs10, implicit tolerance 1e-4" $S4 time.implicit_tolerance=1e-4
run stiff_dt_4e-9_fs5_tol1e-4 "implicit-stiff, dt 4e-9, fs5, implicit tolerance 1e-4" \
    $S4 time.implicit_tolerance=1e-4 time.fluid_steps_per_shear_time=5
run stiff_dt_1e-9_tol1e-4 "implicit-stiff, dt 1e-9, implicit tolerance 1e-4" $STIFF time.dt=1e-9 time.implicit_tolerance=1e-4
run stiff_dt_1e-9_fs25_tol1e-4 "implicit-stiff, dt 1e-9, fs25, implicit tolerance 1e-4" \
    $STIFF time.dt=1e-9 time.implicit_tolerance=1e-4 time.fluid_steps_per_shear_time=25
run stiff_dt_1e-9_fs10_tol1e-4 "implicit-stiff, dt 1e-9, fs10, implicit tolerance 1e-4" \
    $STIFF time.dt=1e-9 time.implicit_tolerance=1e-4 time.fluid_steps_per_shear_time=10
run stiff_dt_1e-9_fs5_tol1e-4 "implicit-stiff, dt 1e-9, fs5, implicit tolerance 1e-4" \
    $STIFF time.dt=1e-9 time.implicit_tolerance=1e-4 time.fluid_steps_per_shear_time=5
# The `fast` preset as this front chose it, stiff_dt_1e-9_fs25_tol1e-4 (at
# G = 1e6 its 25 fluid steps per shear time proved too few: the preset now
# takes 100, perf/RESULTS.md §4.8).
FAST="time.integrator=implicit-stiff time.dt=1e-9 particles.dlvo_cutoff=1e-3 time.implicit_tolerance=1e-4 time.fluid_steps_per_shear_time=25"
run preset_fast "fast preset (25 fluid steps per shear time), a second run (idle machine)" $FAST
# The `fast` preset's knobs (examples/presets/fast.toml) at 1e-9 s, its
# step until perf/RESULTS.md §4.12 (the preset now is fast_dt_2e-9): the
# paper's 100 fluid steps per shear time (§4.8) and the implicit solve
# stopped at 1e-1 of the warm start's residual (§4.10, §4.11).
FAST_NOW="time.integrator=implicit-stiff time.dt=1e-9 particles.dlvo_cutoff=1e-3 time.implicit_tolerance=1e-1 time.fluid_steps_per_shear_time=100"
run fast "fast preset (examples/presets/fast.toml)" $FAST_NOW
# The same at the tolerance it had before, 1e-2, and what sets the step at
# that tolerance: half and twice the step, and the step doubled with and
# without the sliding, rolling and twisting springs (with their Coulomb and
# rolling caps, decided on the step's start velocities). The no-spring pair
# is another model: compared with itself (perf/run_errors.py), not with `ref`.
TOL2="$FAST_NOW time.implicit_tolerance=1e-2"
run fast_tol_1e-2 "fast preset, implicit tolerance 1e-2" $TOL2
run fast_tol_1e-2_dt_5e-10 "fast preset, implicit tolerance 1e-2, dt 5e-10" $TOL2 time.dt=5e-10
run fast_tol_1e-2_dt_2e-9  "fast preset, implicit tolerance 1e-2, dt 2e-9"  $TOL2 time.dt=2e-9
NO_SPRINGS="particles.sliding=false particles.rolling=false particles.twisting=false"
run fast_tol_1e-2_no_springs "fast preset, implicit tolerance 1e-2, no sliding, rolling or twisting" $TOL2 $NO_SPRINGS
run fast_tol_1e-2_no_springs_dt_2e-9 "fast preset, implicit tolerance 1e-2, no sliding, rolling or twisting, dt 2e-9" \
    $TOL2 $NO_SPRINGS time.dt=2e-9
# Which spring: the preset at twice its step, and without the sliding or
# without the rolling spring at 1e-9 and 2e-9 s.
run fast_dt_2e-9 "fast preset, dt 2e-9" $FAST_NOW time.dt=2e-9
for spring in sliding rolling; do
  run "fast_no_$spring" "fast preset, no $spring spring" $FAST_NOW particles.$spring=false
  run "fast_no_${spring}_dt_2e-9" "fast preset, no $spring spring, dt 2e-9" $FAST_NOW particles.$spring=false time.dt=2e-9
done
# The springs with their limits out of reach (friction 100, rolling angle
# pi/2): stick or slip is then rarely decided.
WIDE_CAPS="particles.friction=100 particles.rolling_angle=1.5707963267948966"
run fast_wide_caps "fast preset, friction 100, rolling angle pi/2" $FAST_NOW $WIDE_CAPS
run fast_wide_caps_dt_2e-9 "fast preset, friction 100, rolling angle pi/2, dt 2e-9" $FAST_NOW $WIDE_CAPS time.dt=2e-9

# One point with the adhesive lower wall (fouling: n_w, t_f), accurate against fast.
run ref_adhesive  "accurate, adhesive lower wall"  walls.lower=adhesive
run fast_adhesive "fast preset, adhesive lower wall" walls.lower=adhesive $FAST
if [ -f "$OUT/ref_adhesive/cpu_s" ] && [ -f "$OUT/fast_adhesive/cpu_s" ]; then
  /usr/bin/python3 perf/fouling_point.py "$OUT/ref_adhesive" "$OUT/fast_adhesive" | tee "$OUT/fouling_point.txt"
fi
# The same with the `fast` preset as it is now (2e-9 s, the stick-or-slip law scaled to the caps).
run fast_2e-9_adhesive "fast preset (dt 2e-9), adhesive lower wall" walls.lower=adhesive $FAST_NOW time.dt=2e-9
if [ -f "$OUT/ref_adhesive/cpu_s" ] && [ -f "$OUT/fast_2e-9_adhesive/cpu_s" ]; then
  /usr/bin/python3 perf/fouling_point.py "$OUT/ref_adhesive" "$OUT/fast_2e-9_adhesive" | tee "$OUT/fouling_point_2e-9.txt"
fi

# Larger steps again (with the stick-or-slip law continuous across the caps:
# law::sliding_force_implicit).
for dt in 4e-9 8e-9; do
  run "fast_dt_$dt" "fast preset, dt $dt" $FAST_NOW time.dt=$dt
done

# The table (perf/speed_accuracy.py): errors against `ref` (= accurate, also
# named `base` for the cost ratios), the spread from `ref_seed2`.
[ -f "$OUT/ref/summary.json" ] && [ -f "$OUT/ref_seed2/summary.json" ] || { echo "references not finished"; exit 0; }
ln -sfn ref "$OUT/base"
: > "$OUT/runs.tsv"
for name in ref ref_seed2 base old_fast stiff_dt_1e-9 stiff_dt_2e-9 stiff_dt_4e-9 stiff_dt_1e-8 \
            stiff_dt_2e-9_fs10 stiff_dt_4e-9_fs10 stiff_dt_1e-8_fs10 stiff_dt_4e-9_fs10_tol1e-4 \
            stiff_dt_4e-9_fs5_tol1e-4 stiff_dt_1e-9_tol1e-4 stiff_dt_1e-9_fs25_tol1e-4 stiff_dt_1e-9_fs10_tol1e-4 stiff_dt_1e-9_fs5_tol1e-4 preset_fast fast fast_tol_1e-2 fast_tol_1e-2_dt_5e-10 fast_tol_1e-2_dt_2e-9; do
  src=$name; [ "$name" = base ] && src=ref
  [ -f "$OUT/$src/cpu_s" ] || continue
  IFS=$'\t' read -r knob sets < "$OUT/$src/knob"
  printf '%s\t%s\t%s\t%s\n' "$name" "$knob" "$(cat "$OUT/$src/cpu_s")" "$sets" >> "$OUT/runs.tsv"
done
SCENE_TITLE="φ=0.09, G=1e5, γ=1e-4, two-way" /usr/bin/python3 perf/speed_accuracy.py "$OUT"
