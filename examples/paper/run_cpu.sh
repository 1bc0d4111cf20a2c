#!/usr/bin/env bash
# CPU-sized reproduction of Kroupa et al. Figs. 2-11: all sweeps, then the figures.
#   examples/paper/run_cpu.sh [OUT]        (default OUT = paper_cpu.run, git-ignored)
#   COAGFLOW=/path/to/coagflow examples/paper/run_cpu.sh OUT   (another binary)
# Two queues run side by side, one OpenMP thread each (2 cores): 33 runs of
# N = 300, about 1.5e7 particle steps (1.3e7 one-way, 0.24e7 two-way).
# Measured: 11 min wall on the 2-core machine (2026-12-23, docs/VALIDATION.md,
# "How to reproduce"). Finished runs are skipped and interrupted ones
# resumed, so it can be restarted after a kill.
# Figures: docs/figures/cpu_sized/*.png; numbers: OUT/numbers.json; timings: OUT/timing.log.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
bin="${COAGFLOW:-$repo/build/openmp/coagflow}"
[ -x "$bin" ] || bin="$(command -v coagflow)"
out="$(mkdir -p "${1:-paper_cpu.run}" && cd "${1:-paper_cpu.run}" && pwd)"
cpu="$here/cpu"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive

stamp() { echo "$(date -u +%FT%TZ) $*" >>"$out/timing.log"; }
sweep() {
  local t0=$SECONDS
  stamp "start $2"
  "$bin" sweep "$cpu/$1.toml" -o "$out/$2" >>"$out/$2.log" 2>&1 || echo "sweep $1 ended with code $? (see $out/$2.log)"
  stamp "end   $2 ($((SECONDS - t0)) s)"
}
stamp "run_cpu.sh start, binary $bin"
t_all=$SECONDS

# queue 1: fouling (the longest sweep) and the one-way bulk kinetics
( sweep fig08_09_10_fouling fouling
  sweep fig02_03_10_shear_rate shear_rate
  sweep fig06_07_surface_potential surface_potential
  sweep fig06_strong_potential strong_potential ) &
q1=$!
# queue 2: the two-way viscosity runs, gamma and Rp (and Fig. 7 at the paper's Rp, gamma)
( sweep fig11_wall_energy wall_energy
  sweep fig02_03_viscosity viscosity
  sweep fig05_volume_fraction volume_fraction
  sweep fig03_surface_energy surface_energy
  sweep fig04_particle_size particle_size
  sweep fig07_paper_conditions paper_conditions ) &
q2=$!
wait "$q1" "$q2"
stamp "all sweeps done ($((SECONDS - t_all)) s)"

/usr/bin/python3 "$repo/scripts/plot_paper.py" "$out" -o "$repo/docs/figures/cpu_sized"
stamp "figures done ($((SECONDS - t_all)) s)"
