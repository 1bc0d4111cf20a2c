#!/usr/bin/env bash
# On a GPU machine (no network needed): runs the CUDA build's tests and the
# kernel benchmarks, then prints a short table. The binaries come from
# `BENCH=1 BUNDLE=1 scripts/build_cuda.sh` on the build machine (sm_80 code +
# PTX, JIT-compiled by the driver on sm_90), carried as the one file
# build/cuda/gpu-bundle.tar.xz (stripped binaries + runtime-libs, the shared
# libraries they need: HDF5, fmt, ...), which this script unpacks.
#   perf/gpu.sh [BUILD_DIR]     (default build/cuda)
#   env: OUT=dir (default $OUT or BUILD_DIR/gpu-results)  BENCH_FILTER=regex
#        BENCH_MIN_TIME=0.2  TEST_TIMEOUT=120  SKIP_TESTS=1  SKIP_BENCH=1
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/cuda}
# Carried as one file (BUNDLE=1 scripts/build_cuda.sh): unpack it in place.
if [ ! -x "$build/coagflow" ] && [ -f "$build/gpu-bundle.tar.xz" ]; then
  tar xJf "$build/gpu-bundle.tar.xz" -C "$build" && echo "unpacked $build/gpu-bundle.tar.xz"
fi
# The tests find the sources and the program through the paths they were
# built with (COAGFLOW_SOURCE_DIR, COAGFLOW_BINARY_DIR; the bundle records
# them in built_root): point those at this copy.
built_root=$(cat "$build/built_root" 2>/dev/null || echo "$root")
if [ "$root" != "$built_root" ] && [ ! -e "$built_root" ] && mkdir -p "$(dirname "$built_root")" 2>/dev/null; then
  ln -s "$root" "$built_root" && echo "linked $built_root -> $root (the tests' built-in paths)"
fi
out=${OUT:-$build/gpu-results}
mkdir -p "$out"
[ -d "$build/runtime-libs" ] && export LD_LIBRARY_PATH="$build/runtime-libs${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export OMP_PROC_BIND=false
filter=${BENCH_FILTER:-'NeighborBuild/.*|PairForces/(dilute|cubic)_(all|jkr_only)/|WallForces/repulsive|ImplicitSolve|FluidStep|Deposition|Interpolation|ClusterLabels/(label|analyse)_cubic|FullStep/(dilute|cubic)_implicit'}

{ nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader 2>/dev/null || echo "nvidia-smi: none"; } |
  tee "$out/gpu.txt"
missing=$(for f in "$build"/coagflow "$build"/tests/test_* "$build"/perf/coagflow_bench; do
            [ -x "$f" ] && ldd "$f" 2>/dev/null | grep "not found"; done | sort -u)
[ -n "$missing" ] && echo "missing shared libraries (rebuild with BUNDLE=1):" && echo "$missing"

# ---- tests: every GoogleTest executable, from the build's tests/ folder (some read data from the source tree).
: > "$out/tests.csv"
if [ "${SKIP_TESTS:-0}" != 1 ]; then
  for t in "$build"/tests/test_*; do
    [ -x "$t" ] || continue
    name=$(basename "$t")
    (cd "$build/tests" && timeout "${TEST_TIMEOUT:-120}" "$t" --gtest_brief=1 > "$out/$name.log" 2>&1)
    rc=$?
    passed=$(grep -Eo '\[  PASSED  \] [0-9]+' "$out/$name.log" | grep -Eo '[0-9]+$' || echo 0)
    failed=$(grep -Eo '\[  FAILED  \] [0-9]+ test' "$out/$name.log" | grep -Eo '[0-9]+' | head -1 || true)
    echo "$name,$rc,${passed:-0},${failed:-0}" >> "$out/tests.csv"
  done
fi

# ---- benchmarks
if [ "${SKIP_BENCH:-0}" != 1 ] && [ -x "$build/perf/coagflow_bench" ]; then
  "$build/perf/coagflow_bench" --benchmark_filter="$filter" --benchmark_min_time="${BENCH_MIN_TIME:-0.2}" \
    --benchmark_out="$out/bench.json" --benchmark_out_format=json > "$out/bench.txt" 2>&1
  echo "benchmarks exit code $?"
fi

/usr/bin/env python3 - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
tests = [l.strip().split(",") for l in open(os.path.join(out, "tests.csv")) if l.strip()]
if tests:
    print("\n%-34s %4s %6s %6s" % ("test executable", "rc", "passed", "failed"))
    for name, rc, p, f in tests:
        print("%-34s %4s %6s %6s" % (name, rc, p, f))
    bad = [t[0] for t in tests if t[1] != "0"]
    print("tests: %d executables, %d failed%s" % (len(tests), len(bad), (": " + " ".join(bad)) if bad else ""))
path = os.path.join(out, "bench.json")
if os.path.exists(path):
    try:
        j = json.load(open(path))
    except ValueError:
        j = {"benchmarks": []}
    ctx = j.get("context", {})
    print("\nbenchmarks on %s (%s, %s)" % (ctx.get("kokkos_exec_space", "?"), ctx.get("precision", "?"),
                                         ctx.get("host_name", "?")))
    print("%-52s %10s %12s" % ("benchmark", "ms/iter", "M part/s"))
    for b in j.get("benchmarks", []):
        if "error_message" in b:
            print("%-52s error: %s" % (b["name"], b["error_message"][:60]))
            continue
        ms = b["real_time"] * {"ms": 1, "us": 1e-3, "ns": 1e-6, "s": 1e3}[b.get("time_unit", "ns")]
        print("%-52s %10.3f %12.2f" % (b["name"], ms, b.get("items_per_second", 0) / 1e6))
PY
echo "results in $out"
