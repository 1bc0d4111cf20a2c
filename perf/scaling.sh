#!/usr/bin/env bash
# Cost of the full model per particle-step against N (1e3 ... 1e6, one-way;
# two-way to TWO_WAY_MAX) and against OpenMP threads (1, 2), at the paper's
# base case (phi = 0.09, all physics, implicit hydrodynamics, dt = 1e-10 s).
# Two measures per configuration, because the build machine is shared:
#  - cpu_ns: process CPU time (user + sys) of a run of S steps minus that of a
#    1-step run (set-up cancels), per particle-step. With 1 thread this is the
#    work itself and hardly depends on the machine's load; the exponent is
#    fitted on it.
#  - wall_ns: wall time per particle-step from the run's last output row
#    (pure stepping + one cluster analysis), which needs an idle machine.
# S = max(MIN_STEPS, PS_TARGET / N). Two-way: the fluid steps after every
# block of B particle steps (B = 1000 here) and after the last, partial one,
# so a 1-step run holds one fluid step and a run of S = k B + 1 steps k + 1:
# their difference is exactly k blocks, and the cost per particle-step
# carries the fluid at its real rate (1 fluid step per B particle steps). Writes OUT/scaling.csv and OUT/scaling.png, prints
# the table and the fitted exponent alpha (time per step ~ N^alpha, 1e4-1e6).
#   perf/scaling.sh [BUILD_DIR]   env: OUT=dir PS_TARGET=1e7 MIN_STEPS=40
#     NS="1000 10000 100000 1000000" TWO_WAY_MAX=100000 THREADS="1 2"
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
build=${1:-$root/build/openmp}
exe=$build/coagflow
out=${OUT:-$(mktemp -d /tmp/coagflow-scaling.XXXX)}
ps_target=${PS_TARGET:-1e7}
min_steps=${MIN_STEPS:-40}
ns=${NS:-"1000 10000 100000 1000000"}
two_way_max=${TWO_WAY_MAX:-100000}
threads_list=${THREADS:-"1 2"}
mkdir -p "$out"
[ -x "$exe" ] || { echo "no $exe: build coagflow first" >&2; exit 1; }
: > "$out/base.toml"   # the defaults are the paper's base case
# particle steps per fluid step of the two-way runs
block=$("$exe" check "$out/base.toml" --set flow.coupling='"two-way"' | awk '/particle steps per fluid step/{print $NF}')
csv=$out/scaling.csv
echo "coupling,threads,N,steps,cpu_ns,wall_ns" > "$csv"
export OMP_PROC_BIND=false OMP_PLACES=threads

timed() {  # prints "wall_s cpu_s" of the command (children's user + sys)
  /usr/bin/python3 -c '
import resource, subprocess, sys, time
t = time.time(); rc = subprocess.call(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
u = resource.getrusage(resource.RUSAGE_CHILDREN)
print("%.4f %.4f %d" % (time.time() - t, u.ru_utime + u.ru_stime, rc))' "$@"
}

run_one() {  # coupling threads N
  local coupling=$1 threads=$2 n=$3 steps
  steps=$(/usr/bin/python3 -c "s=max($min_steps,int(float('$ps_target')/$n));b=$block;print(s if '$coupling'=='one-way' else b*max(1,round(s/b))+1)")
  local half_tgphi; half_tgphi=$(/usr/bin/python3 -c "print($steps/2*1e-10*1e5*0.09)")
  local dir=$out/run_${coupling}_t${threads}_n$n
  local common=(--force --set scene.n_particles=$n --set flow.coupling="\"$coupling\""
                --set output.interval_tGphi=$half_tgphi --set output.snapshot_interval_tGphi=1e9
                --set output.checkpoint_interval_s=1e9 --set output.progress=false)
  local t1 tS
  t1=$(OMP_NUM_THREADS=$threads timed "$exe" run "$out/base.toml" -o "$dir.setup" "${common[@]}" --set time.max_steps=1)
  tS=$(OMP_NUM_THREADS=$threads timed "$exe" run "$out/base.toml" -o "$dir" "${common[@]}" --set time.max_steps=$steps)
  [ "${tS##* }" = 0 ] || { echo "run failed ($coupling, $threads threads, N=$n): see $dir/log.txt" >&2; return 0; }
  /usr/bin/python3 - "$dir/timeseries.csv" "$coupling" "$threads" "$n" "$steps" "$t1" "$tS" >> "$csv" <<'PY'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["steps_per_s"] not in ("", "nan", "NaN")]
coupling, threads, n, steps = sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
cpu1, cpuS = float(sys.argv[6].split()[1]), float(sys.argv[7].split()[1])
cpu_ns = 1e9 * (cpuS - cpu1) / ((steps - 1) * n)
# The rate over the last output interval, unless that interval is the short
# tail of a two-way run (its last step and fluid step): then the one before.
row = rows[-1] if rows else None
if len(rows) >= 2 and int(rows[-1]["step"]) - int(rows[-2]["step"]) < 10:
    row = rows[-2]
wall_ns = 1e9 / (float(row["steps_per_s"]) * n) if row else float("nan")
print("%s,%s,%d,%d,%.4g,%.4g" % (coupling, threads, n, steps, cpu_ns, wall_ns))
PY
  tail -n 1 "$csv"
}

for t in $threads_list; do
  for n in $ns; do run_one one-way "$t" "$n"; done
done
for n in $ns; do [ "$n" -le "$two_way_max" ] && run_one two-way 1 "$n"; done
/usr/bin/python3 "$here/plot_scaling.py" "$csv" "$out/scaling.png"
