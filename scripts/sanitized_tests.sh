#!/usr/bin/env bash
# A representative part of the test suite under AddressSanitizer and
# UndefinedBehaviorSanitizer (the `debug` preset: -O0, -fsanitize=address,
# undefined, -fno-sanitize-recover, so any report fails its test). CI runs
# this; `ctest --preset debug` after a full `cmake --build --preset debug`
# runs the whole suite the same way.
#   scripts/sanitized_tests.sh            the representative part
#   FULL=1 scripts/sanitized_tests.sh     every test (about 3x longer)
# The part: every force law, the pair and wall kernels with contact records
# and vector batches, the neighbour list, the fused steps, the implicit
# solve, the fluid and its coupling, scene and file I/O, the program end to
# end and a quarter of the scene fuzzer's cases (every exit path of the
# scene reader).
set -euo pipefail
cd "$(dirname "$0")/.."

targets=(coagflow test_jkr test_tangential test_lubrication_laws test_vdw_edl_hydration test_dlvo_join
         test_force_continuity test_pair_kernel test_contact_records test_contact_store test_neighbor_list
         test_fused_steps test_wall_contact test_lubrication_dynamics test_stability test_fluid_coupling
         test_fluid_two_way test_cluster_labels test_scene_io test_io test_cli_run)
tests='^(Jkr|Hertz|Tangential|Sliding|Rolling|Twisting|Lubrication|VanDerWaals|DoubleLayer|Hydration|DlvoJoin|ForceContinuity|PairKernel|ContactRecords|ContactStore|NeighborList|Configurations|FusedSteps|WallContact|ImplicitStability|ExplicitStability|FluidCoupling|TwoWay|ClusterLabels|SceneIo|SceneDocs|DerivedScales|AtomicFile|SnapshotWriter|Checkpoint|Timeseries|KilledWriter|Cli)'

cmake --preset debug
if [ "${FULL:-0}" = 1 ]; then
  cmake --build --preset debug
  ctest --preset debug
else
  cmake --build --preset debug --target "${targets[@]}"
  ctest --preset debug -R "$tests"
fi
# The fuzzer needs only the standard library of Python 3.11 (tomllib).
"${COAGFLOW_PYTHON:-/usr/bin/python3}" tests/scene_fuzz.py build/debug/coagflow build/debug/fuzz_work --cases 300
