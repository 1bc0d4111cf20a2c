# Performance programs and benchmarks (built with -DCOAGFLOW_BUILD_PERF=ON).

# stable_dt: largest stable particle step of the explicit and implicit
# integrators and their cost per step (docs/integrators.md).
add_executable(stable_dt stable_dt.cpp)
target_link_libraries(stable_dt PRIVATE coagflow_lib)
target_compile_options(stable_dt PRIVATE ${COAGFLOW_WARNING_FLAGS})
include(${CMAKE_CURRENT_SOURCE_DIR}/benchmarks.cmake)
