#!/usr/bin/env bash
# Runs the paper-scale study point by point, cheapest first, JOBS at a time.
#   study/run.sh [SWEEP.toml ...]     (default: the sweeps of study/SWEEPS, group by group)
# Env: COAGFLOW (binary, default build/openmp/coagflow), JOBS (points at a
#      time, default 2, one OpenMP thread each), NICE (default 10).
#
# Each sweep FILE.toml runs into FILE/ beside it (FILE/<point>/ per point,
# FILE/sweep.csv). A finished point is skipped, an interrupted one resumed
# from its checkpoint (written every 2 min), so the study runs over as many
# sittings as it needs; stop it at any time with Ctrl-C or `kill PID` (the
# script's process: it stops its points with it).
# study/SWEEPS has one group of sweeps a line: the groups run in that order,
# the points of a group cheapest first (study/queue.py: particle-steps), so a
# sitting finishes as many points as it can. A point's CPU time (user +
# sys, summed over its sittings) goes to FILE/<point>.cpu. A finished point
# keeps its small outputs (summary.json, timeseries.csv, scene.toml, log.txt)
# and, if FILE.keep_snapshots names it (one point a line), its snapshots (the
# first and the last state); checkpoints and other snapshots are deleted.
set -euo pipefail
# The whole script is one function, read before it runs: editing this file
# while a study runs does not disturb it.
main() {
cd "$(dirname "$0")/.."
BIN=$(realpath "${COAGFLOW:-build/openmp/coagflow}")
JOBS=${JOBS:-2}
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive OMP_PROC_BIND=false
queue=$(mktemp)
trap 'rm -f "$queue"' EXIT
# A TERM or Ctrl-C stops the whole study: xargs before it starts the next
# point, and the points running (each keeps its checkpoint). The list is
# taken whole first, top down, since a killed parent's children move away.
descendants() { local c; for c in $(pgrep -P "$1"); do echo "$c"; descendants "$c"; done; }
# xargs first, so that no point starts; then the solvers only: each one's
# /usr/bin/time then writes the sitting's CPU time, which its run_point adds
# to the point's .cpu (killed too, time would write nothing and the
# sitting's CPU would be lost).
stop_points() {
  local all p
  all=$(descendants $$)
  for p in $all; do [ "$(ps -o comm= -p "$p")" = xargs ] && kill -TERM "$p"; done
  for p in $all; do [ "$(readlink -f "/proc/$p/exe")" = "$BIN" ] && kill -TERM "$p"; done
  return 0
}
trap 'trap - TERM INT; stop_points 2> /dev/null; exit 143' TERM INT
# study/SWEEPS: one group of sweeps a line, the groups in order, each
# group's points cheapest first (study/queue.py).
if [ $# -eq 0 ]; then
  mapfile -t GROUPS_ < <(grep -v '^#' study/SWEEPS | sed '/^ *$/d')
else
  GROUPS_=("$*")
fi
SWEEPS=()
for group in "${GROUPS_[@]}"; do
  files=()
  for f in $group; do
    [ $# -eq 0 ] && f=study/$f
    files+=("$f")
    "$BIN" check "$f" > /dev/null
    # A kept snapshot named after no point would be deleted unnoticed.
    keep=${f%.toml}.keep_snapshots
    if [ -f "$keep" ]; then
      missing=$(grep -vxF -f <("$BIN" sweep "$f" --list) "$keep" || true)
      if [ -n "$missing" ]; then
        echo "study/run.sh: $keep names points that $f does not have: $missing" >&2
        echo "  (the names are those of \`coagflow sweep $f --list\`)" >&2
        exit 2
      fi
    fi
  done
  SWEEPS+=("${files[@]}")
  /usr/bin/python3 study/queue.py "$BIN" "${files[@]}" >> "$queue"
done
echo "study: $(wc -l < "$queue") points in ${#SWEEPS[@]} sweeps, $JOBS at a time"

run_point() {
  local sweep=$1 out=$2 name=$3
  local dir="$out/$name"
  if [ -f "$dir/summary.json" ] && grep -q '"status": *"finished"' "$dir/summary.json"; then return 0; fi
  mkdir -p "$out"
  echo "$(date -u +%FT%TZ) start $out/$name"
  local rc=0
  /usr/bin/time -f "%U %S" -o "$dir.time" nice -n "${NICE:-10}" \
    "$BIN" sweep "$sweep" -o "$out" --point "$name" > "$dir.log" 2>&1 || rc=$?
  # (a stopped point's time writes "Command terminated by signal 15" first)
  awk '$1 ~ /^[0-9.]+$/ { print $1 + $2 }' "$dir.time" >> "$dir.cpu" && rm -f "$dir.time"
  if [ -f "$dir/summary.json" ] && grep -q '"status": *"finished"' "$dir/summary.json"; then
    rm -f "$dir/checkpoint.h5"
    grep -qxF "$name" "$out.keep_snapshots" 2>/dev/null || rm -f "$dir/snapshots.h5" "$dir/snapshots.xdmf"
    echo "$(date -u +%FT%TZ) done  $out/$name ($(awk '{ s += $1 } END { printf "%.0f", s }' "$dir.cpu") s CPU)"
  else
    echo "$(date -u +%FT%TZ) not finished (exit $rc): $out/$name, see $dir.log"
  fi
}
export -f run_point
export BIN

# One line a point: xargs runs JOBS of them at a time.
# In the background and waited for, so that the trap above runs at once.
awk '{ print $1, $2, $3 }' "$queue" | xargs -P "$JOBS" -L 1 bash -c 'run_point "$0" "$1" "$2"' &
wait $!

for sweep in "${SWEEPS[@]}"; do
  "$BIN" sweep "$sweep" -o "${sweep%.toml}" --collect > /dev/null 2>&1 || true
done
echo "study: tables collected"
}
# One line, so that bash has read the exit before main runs: it reads on
# from the file only after a line has run, and the file may have changed.
main "$@"; exit $?
