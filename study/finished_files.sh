#!/usr/bin/env bash
# The files of the study's finished points, for `git add $(study/finished_files.sh)`:
# each finished point's summary.json, timeseries.csv, scene.toml, log.txt,
# its CPU time (<point>.cpu), the kept snapshots of Fig. 8 and every sweep.csv.
cd "$(dirname "$0")/.."
for summary in study/*/*/summary.json study/*/*/*/summary.json; do
  [ -f "$summary" ] && grep -q '"status": *"finished"' "$summary" || continue
  dir=$(dirname "$summary")
  for f in summary.json timeseries.csv scene.toml log.txt snapshots.h5 snapshots.xdmf; do
    [ -f "$dir/$f" ] && echo "$dir/$f"
  done
  [ -f "$dir.cpu" ] && echo "$dir.cpu"
done
ls study/*/sweep.csv study/*/*/sweep.csv 2>/dev/null || true
