# Driver for the `cmake_consume` ctest (run with `cmake -P`):
#   1. install component "devel" of the dsrsic build tree into INSTALL_PREFIX,
#   2. configure + build tests/cmake_consume against that prefix only,
#   3. run the consumer executable (it exits non-zero on a wrong answer).
# Required -D: DSRSIC_BUILD_DIR INSTALL_PREFIX CONSUMER_SOURCE_DIR WORK_DIR
#              CMAKE_GENERATOR CMAKE_CXX_COMPILER; optional: DSRSIC_CONFIG CMAKE_MAKE_PROGRAM
cmake_minimum_required(VERSION 3.18)

foreach(var DSRSIC_BUILD_DIR INSTALL_PREFIX CONSUMER_SOURCE_DIR WORK_DIR CMAKE_GENERATOR
            CMAKE_CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consume.cmake: -D${var}=... is required")
  endif()
endforeach()
if(NOT DSRSIC_CONFIG)
  set(DSRSIC_CONFIG Release)
endif()

set(RUN_STEP_TAG cmake_consume)
include("${CMAKE_CURRENT_LIST_DIR}/../cmake/run_step.cmake")

file(REMOVE_RECURSE "${INSTALL_PREFIX}" "${WORK_DIR}")

run_step(install "${CMAKE_COMMAND}" --install "${DSRSIC_BUILD_DIR}" --config "${DSRSIC_CONFIG}"
         --prefix "${INSTALL_PREFIX}" --component devel)

set(configure_args
    -S "${CONSUMER_SOURCE_DIR}" -B "${WORK_DIR}"
    -G "${CMAKE_GENERATOR}"
    "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    "-DCMAKE_BUILD_TYPE=${DSRSIC_CONFIG}"
    "-DCMAKE_PREFIX_PATH=${INSTALL_PREFIX}")
if(CMAKE_MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}")
endif()
run_step(configure "${CMAKE_COMMAND}" ${configure_args})

# The package must come from our fresh prefix, not from some system install.
file(STRINGS "${WORK_DIR}/CMakeCache.txt" dsrsic_dir_line REGEX "^dsrsic_DIR:")
string(REGEX REPLACE "^dsrsic_DIR:[A-Z]+=" "" dsrsic_dir "${dsrsic_dir_line}")
get_filename_component(real_prefix "${INSTALL_PREFIX}" REALPATH)
get_filename_component(real_dsrsic_dir "${dsrsic_dir}" REALPATH)
string(FIND "${real_dsrsic_dir}" "${real_prefix}/" pos)
if(NOT pos EQUAL 0)
  message(FATAL_ERROR "[cmake_consume] dsrsic_DIR=${dsrsic_dir} is not inside ${INSTALL_PREFIX}")
endif()

run_step(build "${CMAKE_COMMAND}" --build "${WORK_DIR}" --config "${DSRSIC_CONFIG}")

file(GLOB_RECURSE consumer_exe LIST_DIRECTORIES false
     "${WORK_DIR}/dsrsic_consume" "${WORK_DIR}/dsrsic_consume.exe")
if(NOT consumer_exe)
  message(FATAL_ERROR "[cmake_consume] built executable dsrsic_consume not found in ${WORK_DIR}")
endif()
list(GET consumer_exe 0 consumer_exe)
run_step(run "${consumer_exe}")
