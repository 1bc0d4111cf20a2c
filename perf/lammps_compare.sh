#!/usr/bin/env bash
# Side-by-side with LAMMPS (Debian package `lammps`, pair_style granular):
# the same spheres, box, time step and contact model (JKR + damping + Mindlin
# sliding + SDS rolling + Marshall twisting) with Stokes drag, no DLVO,
# lubrication or fluid, on two scenes written by make_compare_scenes.py:
#   dilute: N = 5000 random at phi = 0.09;  cubic: 20x10x25 touching block.
# Two measures, each the median of RUNS runs, interleaved (LAMMPS, coagflow,
# LAMMPS, ...) so both codes see the same machine load:
#  - wall: particle-steps per second of wall time, CORES cores each (LAMMPS
#    `mpirun -np CORES`, one OpenMP thread per rank; coagflow CORES threads);
#    LAMMPS's loop time, coagflow's summary steps_per_s. Needs an idle machine.
#  - cpu: particle-steps per CPU-second on one core (process user + sys time
#    of an S-step run minus a 1-step run, so set-up cancels). Hardly depends
#    on the load of a shared machine.
# The table goes to stdout and OUT/lammps_compare.csv.
#   perf/lammps_compare.sh [BUILD_DIR]     (default build/openmp)
#   env: RUNS=5 CORES=2 STEPS_DILUTE=4000 STEPS_CUBIC=400 OUT=dir
#        INTEGRATOR=explicit (coagflow's time.integrator; LAMMPS is Verlet)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
build=${1:-$root/build/openmp}
exe=$build/coagflow
runs=${RUNS:-5}
cores=${CORES:-2}
integrator=${INTEGRATOR:-explicit}
out=${OUT:-$(mktemp -d /tmp/coagflow-lammps.XXXX)}
mkdir -p "$out"
[ -x "$exe" ] || { echo "no $exe: build coagflow first" >&2; exit 1; }
command -v lmp >/dev/null || { echo "no lmp: apt-get install -y lammps" >&2; exit 1; }
/usr/bin/python3 "$here/make_compare_scenes.py" "$out"

# LAMMPS on `cores` MPI ranks when mpirun exists (pair granular has no OMP variant).
lmp_cmd=(lmp)
if [ "$cores" -gt 1 ] && command -v mpirun >/dev/null; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  # Oversubscribing makes Open MPI yield in every wait: on a loaded machine
  # LAMMPS then spends 80% of its loop in Comm. Only when ranks > cores.
  [ "$cores" -gt "$(nproc)" ] && export OMPI_MCA_rmaps_base_oversubscribe=1
  lmp_cmd=(mpirun -np "$cores" --bind-to none lmp)
fi
export OMP_PROC_BIND=false OMP_PLACES=threads
timed_cpu() {  # CPU seconds (children's user + sys) of the command
  /usr/bin/python3 -c '
import resource, subprocess, sys
subprocess.check_call(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
u = resource.getrusage(resource.RUSAGE_CHILDREN)
print("%.4f" % (u.ru_utime + u.ru_stime))' "$@"
}

results=$out/raw.csv
echo "scene,code,run,particle_steps_per_s" > "$results"
for scene in dilute cubic; do
  if [ $scene = dilute ]; then steps=${STEPS_DILUTE:-4000}; else steps=${STEPS_CUBIC:-400}; fi
  L=$(cat "$out/$scene.box")
  for r in $(seq 1 "$runs"); do
    (cd "$out" && OMP_NUM_THREADS=1 "${lmp_cmd[@]}" -in "$here/lammps/in.granular" -var data "$scene.data" -var steps "$steps" \
       -log "lammps_${scene}_$r.log" -screen none)
    /usr/bin/python3 - "$out/lammps_${scene}_$r.log" "$scene" "$r" >> "$results" <<'PY'
import re, sys
m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", open(sys.argv[1]).read())
t, p, s, n = float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))
print("%s,lammps,%s,%.6g" % (sys.argv[2], sys.argv[3], n * s / t))
PY
    OMP_NUM_THREADS=$cores "$exe" run "$here/lammps/compare.toml" -o "$out/coagflow_${scene}_$r" --force \
      --set scene.positions="$out/$scene.csv" --set scene.box="$L" --set time.max_steps="$steps" \
      --set time.integrator="\"$integrator\"" > "$out/coagflow_${scene}_$r.out" 2>&1
    /usr/bin/python3 - "$out/coagflow_${scene}_$r/summary.json" "$scene" "$r" >> "$results" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
n = j.get("n_particles") or j.get("N") or 5000
print("%s,coagflow,%s,%.6g" % (sys.argv[2], sys.argv[3], j["steps_per_s"] * n))
PY
    # One core, CPU time: S steps minus 1 step.
    lam_cpu=() coa_cpu=()
    for s_ in 1 "$steps"; do
      lam_cpu+=("$(cd "$out" && OMP_NUM_THREADS=1 timed_cpu lmp -in "$here/lammps/in.granular" -var data "$scene.data" \
                   -var steps "$s_" -log none -screen none)")
      coa_cpu+=("$(OMP_NUM_THREADS=1 timed_cpu "$exe" run "$here/lammps/compare.toml" -o "$out/coagflow_cpu_$scene" --force \
                   --set scene.positions="$out/$scene.csv" --set scene.box="$L" --set time.max_steps="$s_" \
                   --set time.integrator="\"$integrator\"")")
    done
    /usr/bin/python3 -c "
n, s = 5000, $steps
print('%s,lammps_cpu,$r,%.6g' % ('$scene', n * (s - 1) / (${lam_cpu[1]} - ${lam_cpu[0]})))
print('%s,coagflow_cpu,$r,%.6g' % ('$scene', n * (s - 1) / (${coa_cpu[1]} - ${coa_cpu[0]})))" >> "$results"
  done
done

/usr/bin/python3 - "$results" "$out/lammps_compare.csv" "$cores" "$integrator" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
cores, integ = sys.argv[3], sys.argv[4]
with open(sys.argv[2], "w") as f:
    f.write("scene,measure,lammps_Mps,coagflow_Mps,ratio,runs\n")
    print("coagflow integrator %s; median million particle-steps per second" % integ)
    print("%-8s %-22s %10s %10s %8s" % ("scene", "measure", "LAMMPS", "coagflow", "ratio"))
    for scene in ("dilute", "cubic"):
        for suffix, label in (("", "wall_%s_cores_each" % cores), ("_cpu", "per_cpu_second_1_core")):
            lam = [float(r["particle_steps_per_s"]) for r in rows if r["scene"] == scene and r["code"] == "lammps" + suffix]
            coa = [float(r["particle_steps_per_s"]) for r in rows if r["scene"] == scene and r["code"] == "coagflow" + suffix]
            ml, mc = statistics.median(lam), statistics.median(coa)
            print("%-8s %-22s %10.3f %10.3f %8.2f" % (scene, label, ml / 1e6, mc / 1e6, mc / ml))
            f.write("%s,%s,%.4f,%.4f,%.3f,%d\n" % (scene, label, ml / 1e6, mc / 1e6, mc / ml, len(lam)))
print("raw runs:", sys.argv[1])
PY
