# Every tests/test_*.cpp is one GoogleTest executable, so a broken file
# does not stop the others from building; CTest lists each test case.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB COAGFLOW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${COAGFLOW_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/kokkos_main.cpp)
  target_link_libraries(${name} PRIVATE coagflow_lib GTest::gtest)
  target_compile_options(${name} PRIVATE ${COAGFLOW_WARNING_FLAGS})
  target_compile_definitions(${name} PRIVATE COAGFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             COAGFLOW_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2;OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
endforeach()
# The tests that two code paths give the same bits (docs/determinism.md) run
# on 1 and 4 threads too (names ending in .threads1 and .threads4).
foreach(name test_contact_records test_fused_steps test_home_shares test_pair_kernel test_spatial_sort)
  foreach(threads 1 4)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_SUFFIX ".threads${threads}"
                         PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=${threads};OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
  endforeach()
endforeach()
# End-to-end tests run the program itself.
if(TARGET coagflow AND TARGET test_cli_run)
  add_dependencies(test_cli_run coagflow)
endif()
# Checks written in Python (numpy, h5py): they run the program and read its
# run folder with readers of their own. The interpreter must have numpy,
# h5py and matplotlib (Debian's python3-numpy, python3-h5py and
# python3-matplotlib, from scripts/setup.sh): a python3 ahead in PATH (pyenv,
# a virtual environment) may lack them.
if(TARGET coagflow)
  set(COAGFLOW_PYTHON "" CACHE FILEPATH "python3 with numpy and h5py, for the script tests")
  if(NOT COAGFLOW_PYTHON)
    find_program(COAGFLOW_PYTHON_IN_PATH NAMES python3)
    foreach(candidate ${COAGFLOW_PYTHON_IN_PATH} /usr/bin/python3)
      execute_process(COMMAND ${candidate} -c "import numpy, h5py, tomllib, matplotlib" RESULT_VARIABLE no_modules
                      OUTPUT_QUIET ERROR_QUIET)
      if(no_modules EQUAL 0)
        set(COAGFLOW_PYTHON ${candidate} CACHE FILEPATH "python3 with numpy and h5py, for the script tests" FORCE)
        break()
      endif()
    endforeach()
  endif()
  if(NOT COAGFLOW_PYTHON)
    message(FATAL_ERROR "no python3 (3.11 or newer) with numpy and h5py for the script tests: run scripts/setup.sh, "
                        "or pass -DCOAGFLOW_PYTHON=/path/to/python3, or -DCOAGFLOW_BUILD_TESTS=OFF")
  endif()
  set(COAGFLOW_SCRIPT_TESTS
      "ClusterCounts.MatchABruteForceReferenceFromTheSnapshots=cluster_reference.py"
      "Summary.RecomputedFromTheTimeSeries=summary_reference.py"
      "Events.ExplainTheTimeSeriesAndSurviveAResume=events_reference.py"
      "Rates.OrthokineticLimitAndIndependentCounts=rates_reference.py"
      "SceneFuzz.EveryMutatedSceneEndsAsTheInterfaceSays=scene_fuzz.py"
      "Determinism.ThreadCountsChangeOnlyWhatTheContractAllows=threads_agree.py"
      "PlotRun.PicturesHoldTheRunsData=plot_run_check.py")
  # A device-layout build (COAGFLOW_DEVICE_LAYOUT, core/layout.hpp) checks
  # that it gives the host layout's bits, against the host-layout build in
  # COAGFLOW_REFERENCE_BUILD (the device-layout preset names build/openmp).
  set(COAGFLOW_REFERENCE_BUILD "" CACHE PATH "A host-layout build folder for the layout comparison test")
  foreach(entry ${COAGFLOW_SCRIPT_TESTS})
    string(REPLACE "=" ";" parts ${entry})
    list(GET parts 0 name)
    list(GET parts 1 script)
    add_test(NAME ${name} COMMAND ${COAGFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${script} $<TARGET_FILE:coagflow>
                                  ${CMAKE_CURRENT_BINARY_DIR}/script_work/${name})
  endforeach()
  add_test(NAME Layers.DependenciesRunOneWay
           COMMAND ${COAGFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/layers_check.py ${CMAKE_SOURCE_DIR})
  if(COAGFLOW_DEVICE_LAYOUT AND COAGFLOW_REFERENCE_BUILD)
    add_test(NAME Layouts.DeviceLayoutGivesTheHostLayoutsBits
             COMMAND ${COAGFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/layouts_agree.py $<TARGET_FILE:coagflow>
                     ${COAGFLOW_REFERENCE_BUILD}/coagflow ${CMAKE_CURRENT_BINARY_DIR}/script_work/layouts_agree)
  endif()
endif()
