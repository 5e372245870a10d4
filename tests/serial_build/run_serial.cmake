# Driver for the `serial_build` ctest (run with `cmake -P`): the library and its GoogleTests built as a
# platform without OpenMP builds them (DSRSIC_USE_OPENMP=OFF: every omp pragma ignored, every team of one),
# with warnings as errors and the team-loop profile hooks compiled in (DSRSIC_TEAM_PROFILE=ON), then the
# GoogleTests run. It guards the serial fallbacks of detail/openmp.hpp and the profile header, which the
# default build does not compile.
# Required -D: SOURCE_DIR WORK_DIR CMAKE_GENERATOR CMAKE_CXX_COMPILER; optional: CMAKE_MAKE_PROGRAM JOBS
cmake_minimum_required(VERSION 3.18)

foreach(var SOURCE_DIR WORK_DIR CMAKE_GENERATOR CMAKE_CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_serial.cmake: -D${var}=... is required")
  endif()
endforeach()
if(NOT JOBS)
  set(JOBS 2)
endif()

set(RUN_STEP_TAG serial_build)
include("${CMAKE_CURRENT_LIST_DIR}/../cmake/run_step.cmake")

set(configure_args
    -S "${SOURCE_DIR}" -B "${WORK_DIR}"
    -G "${CMAKE_GENERATOR}"
    "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    -DCMAKE_BUILD_TYPE=Release
    -DDSRSIC_USE_OPENMP=OFF
    -DDSRSIC_TEAM_PROFILE=ON
    -DDSRSIC_WARNINGS_AS_ERRORS=ON
    -DDSRSIC_BUILD_TESTS=ON
    -DDSRSIC_BUILD_PYTHON=OFF)
if(CMAKE_MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}")
endif()
run_step(configure "${CMAKE_COMMAND}" ${configure_args})

# The serial configuration must really be serial.
file(STRINGS "${WORK_DIR}/CMakeCache.txt" openmp_line REGEX "^DSRSIC_USE_OPENMP:")
if(NOT openmp_line MATCHES "=OFF$")
  message(FATAL_ERROR "[serial_build] DSRSIC_USE_OPENMP is not OFF in ${WORK_DIR}: ${openmp_line}")
endif()

run_step(build "${CMAKE_COMMAND}" --build "${WORK_DIR}" --target dsrsic_gtests -j "${JOBS}")

file(GLOB_RECURSE gtests LIST_DIRECTORIES false "${WORK_DIR}/dsrsic_gtests" "${WORK_DIR}/dsrsic_gtests.exe")
if(NOT gtests)
  message(FATAL_ERROR "[serial_build] dsrsic_gtests not found in ${WORK_DIR}")
endif()
list(GET gtests 0 gtest_exe)
run_step(gtests "${gtest_exe}" --gtest_brief=1)
