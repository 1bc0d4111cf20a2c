#!/usr/bin/env bash
# Compile-only CUDA build (no GPU needed): the library, the program, every
# test and (BENCH=1) the benchmarks, with the CUDA Kokkos 3.4 that
# `scripts/setup.sh --cuda` builds (nvidia-cuda-toolkit 11.8, g++-11, sm_80;
# sm_80 code carries PTX, which a newer driver JIT-compiles for sm_90).
#   scripts/build_cuda.sh [extra cmake configure args]
#   env: TARGETS="coagflow" (only these targets)  BENCH=1 (also perf/coagflow_bench)  JOBS=2  BUNDLE=1 (copy the
#        shared libraries the binaries need into build/cuda/runtime-libs, for
#        a GPU machine without network, and pack binaries + libraries into
#        build/cuda/gpu-bundle.tar.xz, the one file to carry there; perf/gpu.sh uses it)
# Keeps /usr/bin (CUDA 11.8's nvcc) ahead of /usr/local/cuda/bin (CUDA 13
# does not build Kokkos 3.4).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cache=${COAGFLOW_CACHE:-$HOME/.cache/coagflow}
[ -f "$cache/kokkos-cuda/.done" ] || "$root/scripts/setup.sh" --cuda
export PATH=/usr/bin:$PATH NVCC_WRAPPER_DEFAULT_COMPILER=g++-11
cd "$root"
perf=OFF
[ "${BENCH:-0}" = 1 ] && perf=ON
# The cache's Kokkos and compiler wrapper (the preset names the default cache).
cmake --preset cuda -DCOAGFLOW_BUILD_PERF=$perf -DCMAKE_PREFIX_PATH="$cache/kokkos-cuda" \
  -DCMAKE_CXX_COMPILER="$cache/kokkos-src/bin/nvcc_wrapper" "$@"
# TARGETS: what to compile (default everything; CI compiles the library and
# the program, which hold every kernel, to stay inside its time budget).
if [ -n "${TARGETS:-}" ]; then
  # shellcheck disable=SC2086
  cmake --build --preset cuda -j "${JOBS:-2}" --target $TARGETS
else
  cmake --build --preset cuda -j "${JOBS:-2}"
fi
echo "build_cuda: built into $root/build/cuda"
if [ "${BUNDLE:-0}" = 1 ]; then
  libs=$root/build/cuda/runtime-libs
  mkdir -p "$libs"
  for exe in build/cuda/coagflow build/cuda/tests/test_* build/cuda/perf/coagflow_bench; do
    [ -x "$exe" ] || continue
    # Everything but glibc itself and the CUDA driver, which the GPU machine has.
    ldd "$exe" | awk '/=> \//{print $3}' | grep -Ev '/(libc|libm|libdl|librt|libpthread|ld-linux[^/]*|libcuda)\.so' |
      xargs -r -I{} cp -Lu {} "$libs/"
  done
  echo "build_cuda: runtime libraries in $libs ($(du -sh "$libs" | cut -f1))"
  # One compressed file for the GPU machine: the device tool carries at most
  # 64 MiB, and the unstripped binaries alone are ~100 MB. Stripped copies of
  # the program, every test and the benchmarks, plus runtime-libs (~15 MB xz).
  stage=$(mktemp -d)
  mkdir -p "$stage/tests" "$stage/perf"
  cp build/cuda/coagflow "$stage/"
  for t in build/cuda/tests/test_*; do [ -x "$t" ] && [ -f "$t" ] && cp "$t" "$stage/tests/"; done
  [ -x build/cuda/perf/coagflow_bench ] && cp build/cuda/perf/coagflow_bench "$stage/perf/"
  strip --strip-unneeded "$stage/coagflow" "$stage"/tests/* "$stage"/perf/* 2>/dev/null || true
  cp -r "$libs" "$stage/runtime-libs"
  echo "$root" > "$stage/built_root"  # the source path baked into the tests
  tar cJf build/cuda/gpu-bundle.tar.xz -C "$stage" .
  rm -rf "$stage"
  echo "build_cuda: GPU bundle build/cuda/gpu-bundle.tar.xz ($(du -sh build/cuda/gpu-bundle.tar.xz | cut -f1));" \
       "on the GPU machine: perf/gpu.sh (it unpacks the bundle into build/cuda)"
fi
