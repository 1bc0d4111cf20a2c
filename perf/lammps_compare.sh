#!/usr/bin/env bash
# Side-by-side with LAMMPS (Debian package `lammps`, pair_style granular):
# the same spheres, box, time step and contact model (JKR + damping + Mindlin
# sliding + SDS rolling + Marshall twisting) with Stokes drag, no DLVO,
# lubrication or fluid, on two scenes written by make_compare_scenes.py:
#   dilute: N = 5000 random at phi = 0.09;  cubic: 20x10x25 touching block.
# Runs are interleaved (LAMMPS, coagflow, LAMMPS, ...) so both see the same
# machine load; the medians of RUNS runs and their ratio are printed and
# written to OUT/lammps_compare.csv.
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
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
  lmp_cmd=(mpirun -np "$cores" --bind-to none lmp)
fi
export OMP_NUM_THREADS=$cores OMP_PROC_BIND=false OMP_PLACES=threads

results=$out/raw.csv
echo "scene,code,run,particle_steps_per_s" > "$results"
for scene in dilute cubic; do
  if [ $scene = dilute ]; then steps=${STEPS_DILUTE:-4000}; else steps=${STEPS_CUBIC:-400}; fi
  L=$(cat "$out/$scene.box")
  for r in $(seq 1 "$runs"); do
    (cd "$out" && "${lmp_cmd[@]}" -in "$here/lammps/in.granular" -var data "$scene.data" -var steps "$steps" \
       -log "lammps_${scene}_$r.log" -screen none)
    /usr/bin/python3 - "$out/lammps_${scene}_$r.log" "$scene" "$r" >> "$results" <<'PY'
import re, sys
m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", open(sys.argv[1]).read())
t, p, s, n = float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))
print("%s,lammps,%s,%.6g" % (sys.argv[2], sys.argv[3], n * s / t))
PY
    "$exe" run "$here/lammps/compare.toml" -o "$out/coagflow_${scene}_$r" --force \
      --set scene.positions="$out/$scene.csv" --set scene.box="$L" --set time.max_steps="$steps" \
      --set time.integrator="\"$integrator\"" > "$out/coagflow_${scene}_$r.out" 2>&1
    /usr/bin/python3 - "$out/coagflow_${scene}_$r/summary.json" "$scene" "$r" >> "$results" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
n = j.get("n_particles") or j.get("N") or 5000
print("%s,coagflow,%s,%.6g" % (sys.argv[2], sys.argv[3], j["steps_per_s"] * n))
PY
  done
done

/usr/bin/python3 - "$results" "$out/lammps_compare.csv" "$cores" "$integrator" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
cores, integ = sys.argv[3], sys.argv[4]
with open(sys.argv[2], "w") as f:
    f.write("scene,lammps_Mps,coagflow_Mps,ratio,runs\n")
    print("%d cores each; coagflow integrator %s; median particle-steps/s (M)" % (int(cores), integ))
    print("%-8s %10s %10s %8s" % ("scene", "LAMMPS", "coagflow", "ratio"))
    for scene in ("dilute", "cubic"):
        lam = [float(r["particle_steps_per_s"]) for r in rows if r["scene"] == scene and r["code"] == "lammps"]
        coa = [float(r["particle_steps_per_s"]) for r in rows if r["scene"] == scene and r["code"] == "coagflow"]
        ml, mc = statistics.median(lam), statistics.median(coa)
        print("%-8s %10.3f %10.3f %8.2f" % (scene, ml / 1e6, mc / 1e6, mc / ml))
        f.write("%s,%.4f,%.4f,%.3f,%d\n" % (scene, ml / 1e6, mc / 1e6, mc / ml, len(lam)))
print("raw runs:", sys.argv[1])
PY
