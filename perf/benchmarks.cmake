# Google Benchmark micro-benchmarks of each kernel (perf/bench_*.cpp), one
# executable so that `coagflow_bench --benchmark_filter=...` picks kernels.
find_package(benchmark REQUIRED)
file(GLOB COAGFLOW_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(coagflow_bench ${COAGFLOW_BENCH_SOURCES})
target_link_libraries(coagflow_bench PRIVATE coagflow_lib benchmark::benchmark)
target_compile_options(coagflow_bench PRIVATE ${COAGFLOW_WARNING_FLAGS})
