# Every tests/test_*.cpp is one GoogleTest executable, so a broken file
# does not stop the others from building; CTest lists each test case.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB COAGFLOW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${COAGFLOW_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/kokkos_main.cpp)
  target_link_libraries(${name} PRIVATE coagflow_lib GTest::gtest)
  target_compile_definitions(${name} PRIVATE COAGFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             COAGFLOW_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2;OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
endforeach()
# End-to-end tests run the program itself.
if(TARGET coagflow AND TARGET test_cli_run)
  add_dependencies(test_cli_run coagflow)
endif()
