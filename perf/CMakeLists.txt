include(${CMAKE_CURRENT_SOURCE_DIR}/benchmarks.cmake)
