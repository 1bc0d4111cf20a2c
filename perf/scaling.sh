#!/usr/bin/env bash
# Cost of the full model per particle-step against N (1e3 ... 1e6, one-way;
# two-way to TWO_WAY_MAX) and against OpenMP threads (1, 2), at the paper's
# base case (phi = 0.09, all physics, implicit hydrodynamics, dt = 1e-10 s).
# Each run takes a fixed number of particle-steps (PS_TARGET) split over two
# output rows; the second row's steps/s (pure stepping plus one cluster
# analysis, no set-up, no snapshot) is the measurement.
# Writes OUT/scaling.csv, OUT/scaling.png and prints the table and the fitted
# exponent alpha of wall time per step ~ N^alpha from 1e4 to 1e6.
#   perf/scaling.sh [BUILD_DIR]   env: OUT=dir PS_TARGET=4e7 NS="1000 10000 100000 1000000"
#                                       TWO_WAY_MAX=100000 THREAD_NS="10000 100000"
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
build=${1:-$root/build/openmp}
exe=$build/coagflow
out=${OUT:-$(mktemp -d /tmp/coagflow-scaling.XXXX)}
ps_target=${PS_TARGET:-4e7}
ns=${NS:-"1000 10000 100000 1000000"}
two_way_max=${TWO_WAY_MAX:-100000}
thread_ns=${THREAD_NS:-"10000 100000"}
mkdir -p "$out"
[ -x "$exe" ] || { echo "no $exe: build coagflow first" >&2; exit 1; }
: > "$out/base.toml"   # the defaults are the paper's base case
csv=$out/scaling.csv
echo "coupling,threads,N,steps,particle_step_ns,steps_per_s" > "$csv"
export OMP_PROC_BIND=false OMP_PLACES=threads

run_one() {  # coupling threads N
  local coupling=$1 threads=$2 n=$3 steps
  # Steps: PS_TARGET / N, at least 200 (two-way: a multiple of 2000, i.e. 2 fluid steps of 1000 sub-steps).
  steps=$(/usr/bin/python3 -c "import math;s=max(200,int(float('$ps_target')/$n));print(s if '$coupling'=='one-way' else max(2000,2000*round(s/2000)))")
  local half_tgphi; half_tgphi=$(/usr/bin/python3 -c "print($steps/2*1e-10*1e5*0.09)")
  local dir=$out/run_${coupling}_t${threads}_n$n
  OMP_NUM_THREADS=$threads "$exe" run "$out/base.toml" -o "$dir" --force \
    --set scene.n_particles=$n --set flow.coupling="\"$coupling\"" --set time.max_steps=$steps \
    --set output.interval_tGphi=$half_tgphi --set output.snapshot_interval_tGphi=1e9 \
    --set output.checkpoint_interval_s=1e9 --set output.progress=false > "$dir.out" 2>&1 || {
      echo "run failed: $dir.out" >&2; tail -3 "$dir.out" >&2; return 0; }
  /usr/bin/python3 - "$dir/timeseries.csv" "$coupling" "$threads" "$n" "$steps" >> "$csv" <<'PY'
import csv, math, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["steps_per_s"] not in ("", "nan", "NaN")]
sps = float(rows[-1]["steps_per_s"])
n = int(sys.argv[4])
print("%s,%s,%d,%s,%.4g,%.4g" % (sys.argv[2], sys.argv[3], n, sys.argv[5], 1e9 / (sps * n), sps))
PY
  tail -n 1 "$csv"
}

for n in $ns; do run_one one-way 2 "$n"; done
for n in $ns; do [ "$n" -le "$two_way_max" ] && run_one two-way 2 "$n"; done
for n in $thread_ns; do run_one one-way 1 "$n"; done
/usr/bin/python3 "$here/plot_scaling.py" "$csv" "$out/scaling.png"
