#!/usr/bin/env bash
# CPU-sized reproduction of Kroupa et al. Figs. 2-11: all sweeps, then the figures.
#   examples/paper/run_cpu.sh [OUT]        (default OUT = paper_cpu.run, git-ignored)
# Two queues run side by side, one OpenMP thread each (2 cores). About 1.2e6
# particle steps of N = 300 in all (~5 CPU-minutes when the machine is idle;
# it took ~35 min on a heavily shared 2-core machine). Finished runs are
# skipped and interrupted ones resumed, so it can be restarted after a kill.
# Figures: docs/figures/*.png; numbers: OUT/numbers.json.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
bin="${COAGFLOW:-$repo/build/openmp/coagflow}"
[ -x "$bin" ] || bin="$(command -v coagflow)"
out="$(mkdir -p "${1:-paper_cpu.run}" && cd "${1:-paper_cpu.run}" && pwd)"
cpu="$here/cpu"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive

sweep() { "$bin" sweep "$cpu/$1.toml" -o "$out/$2" >>"$out/$2.log" 2>&1 || echo "sweep $1 ended with code $? (see $out/$2.log)"; }

# queue 1: bulk coagulation (one-way), priorities 1-4 of the issue
( sweep fig02_03_10_shear_rate shear_rate
  sweep fig06_07_surface_potential surface_potential
  sweep fig04_particle_size particle_size ) &
q1=$!
# queue 2: fouling, gamma, and the two-way viscosity runs
( sweep fig08_09_10_fouling fouling
  sweep fig03_surface_energy surface_energy
  sweep fig02_03_viscosity viscosity
  sweep fig11_wall_energy wall_energy
  sweep fig05_volume_fraction volume_fraction ) &
q2=$!
wait "$q1" "$q2"

/usr/bin/python3 "$repo/scripts/plot_paper.py" "$out" -o "$repo/docs/figures"
