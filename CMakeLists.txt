cmake_minimum_required(VERSION 3.18...3.31)

# ---------------------------------------------------------------------------
# Version: defined once, in pyproject.toml.  scikit-build-core passes it as
# SKBUILD_PROJECT_VERSION; a plain CMake build reads the same line itself.
# ---------------------------------------------------------------------------
if(DEFINED SKBUILD_PROJECT_VERSION)
  set(_dsrsic_version "${SKBUILD_PROJECT_VERSION}")
else()
  file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _dsrsic_version_line
       REGEX "^version[ \t]*=" LIMIT_COUNT 1)
  string(REGEX MATCH "[0-9]+(\\.[0-9]+)*" _dsrsic_version "${_dsrsic_version_line}")
endif()
if(NOT _dsrsic_version)
  message(FATAL_ERROR "dsrsic: could not read `version = \"...\"` from pyproject.toml")
endif()

project(dsrsic VERSION ${_dsrsic_version} LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---------------------------------------------------------------------------
# Options (all DSRSIC_-prefixed, all here)
# ---------------------------------------------------------------------------
option(DSRSIC_USE_OPENMP "Parallelise with OpenMP (results are thread-count invariant)" ON)
option(DSRSIC_BUILD_TESTS "Build GoogleTest suite and register C++, pytest and consumer ctests" OFF)
option(DSRSIC_BUILD_PYTHON "Build the pybind11 module dsrsic_cpp._core" OFF)
option(DSRSIC_WARNINGS_AS_ERRORS "Treat compiler warnings as errors on dsrsic targets" OFF)
option(DSRSIC_MULTIVERSION "Build AVX2/FMA clones of the hot kernels, chosen at load time (GCC, x86-64 Linux)" ON)
option(DSRSIC_BUILD_BENCHMARKS "Build the C++ benchmark executables (benchmarks/bench_*.cpp)" OFF)
option(DSRSIC_TEAM_PROFILE "Time every team loop of a CPI (detail/team_profile.hpp; bench_stages --team-profile); slower, for diagnosis only" OFF)

# Never derive DSRSIC_BUILD_PYTHON from ${SKBUILD}: a wheel without _core would
# build "successfully".  pyproject.toml sets it ON; refuse anything else.
if(DEFINED SKBUILD AND NOT DSRSIC_BUILD_PYTHON)
  message(FATAL_ERROR "dsrsic: building a wheel (SKBUILD) requires DSRSIC_BUILD_PYTHON=ON")
endif()

get_property(_dsrsic_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(NOT _dsrsic_multi_config AND NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS Debug Release RelWithDebInfo MinSizeRel)
endif()

# Warnings for our own targets only (dependencies come in as SYSTEM includes).
function(dsrsic_set_warnings target)
  if(MSVC)
    target_compile_options(${target} PRIVATE /W4 $<$<BOOL:${DSRSIC_WARNINGS_AS_ERRORS}>:/WX>)
  else()
    # a serial build (no OpenMP) ignores the omp pragmas by design: no warning for each of them
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic
                           $<$<NOT:$<BOOL:${DSRSIC_HAVE_OPENMP}>>:-Wno-unknown-pragmas>
                           $<$<BOOL:${DSRSIC_WARNINGS_AS_ERRORS}>:-Werror>)
  endif()
endfunction()

# ---------------------------------------------------------------------------
# Dependencies
# ---------------------------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

set(DSRSIC_HAVE_OPENMP OFF)
if(DSRSIC_USE_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
  if(OpenMP_CXX_FOUND)
    set(DSRSIC_HAVE_OPENMP ON)
  else()
    message(WARNING "dsrsic: DSRSIC_USE_OPENMP=ON but OpenMP for CXX was not found; building serial")
  endif()
endif()

# ---------------------------------------------------------------------------
# C++ library: dsrsic_core (exported as dsrsic::dsrsic)
# ---------------------------------------------------------------------------
file(GLOB DSRSIC_CORE_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/cpp/src/*.cpp"
     "${PROJECT_SOURCE_DIR}/cpp/src/methods/*.cpp")  # baselines: one .cpp per method
if(NOT DSRSIC_CORE_SOURCES)
  message(FATAL_ERROR "dsrsic: no library sources found in cpp/src/*.cpp")
endif()

add_library(dsrsic_core STATIC ${DSRSIC_CORE_SOURCES})
add_library(dsrsic::dsrsic ALIAS dsrsic_core)
target_compile_features(dsrsic_core PUBLIC cxx_std_17)
target_include_directories(dsrsic_core
  PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/cpp/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE
    ${PROJECT_SOURCE_DIR}/cpp/src)
target_link_libraries(dsrsic_core PUBLIC Eigen3::Eigen)
# We parallelise ourselves (Options::n_threads); keep Eigen single-threaded.
target_compile_definitions(dsrsic_core
  PUBLIC EIGEN_DONT_PARALLELIZE
  PRIVATE $<$<BOOL:${DSRSIC_MULTIVERSION}>:DSRSIC_USE_MULTIVERSION>
  PRIVATE DSRSIC_VERSION_STRING="${PROJECT_VERSION}"  # for dsrsic::version()
  PUBLIC $<$<BOOL:${DSRSIC_TEAM_PROFILE}>:DSRSIC_TEAM_PROFILE>)
if(DSRSIC_HAVE_OPENMP)
  target_link_libraries(dsrsic_core PUBLIC OpenMP::OpenMP_CXX)
endif()
set_target_properties(dsrsic_core PROPERTIES
  EXPORT_NAME dsrsic
  POSITION_INDEPENDENT_CODE ON
  CXX_EXTENSIONS OFF
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
dsrsic_set_warnings(dsrsic_core)

# ---------------------------------------------------------------------------
# Python interpreter (tests) / development module (bindings)
# ---------------------------------------------------------------------------
set(_dsrsic_python_components "")
if(DSRSIC_BUILD_TESTS)
  list(APPEND _dsrsic_python_components Interpreter)
endif()
if(DSRSIC_BUILD_PYTHON)
  list(APPEND _dsrsic_python_components Interpreter Development.Module)
endif()
if(_dsrsic_python_components)
  list(REMOVE_DUPLICATES _dsrsic_python_components)
  find_package(Python 3.9 REQUIRED COMPONENTS ${_dsrsic_python_components})
endif()

# ---------------------------------------------------------------------------
# Python extension: dsrsic_cpp._core
# ---------------------------------------------------------------------------
if(DSRSIC_BUILD_PYTHON)
  if(NOT DEFINED SKBUILD)
    # Plain CMake build: locate pybind11 from the chosen interpreter's pip install.
    execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
                    OUTPUT_VARIABLE _dsrsic_pybind11_dir
                    OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _dsrsic_rc ERROR_QUIET)
    if(_dsrsic_rc EQUAL 0)
      list(APPEND CMAKE_PREFIX_PATH "${_dsrsic_pybind11_dir}")
    endif()
  endif()
  find_package(pybind11 3 CONFIG REQUIRED)

  file(GLOB DSRSIC_BINDING_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/bindings/*.cpp")
  if(NOT DSRSIC_BINDING_SOURCES)
    message(FATAL_ERROR "dsrsic: DSRSIC_BUILD_PYTHON=ON but no bindings/*.cpp found")
  endif()
  pybind11_add_module(_core MODULE ${DSRSIC_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE dsrsic_core)
  target_compile_definitions(_core PRIVATE DSRSIC_VERSION_STRING="${PROJECT_VERSION}")
  dsrsic_set_warnings(_core)

  if(DEFINED SKBUILD)
    # Wheel: only this component is installed (pyproject install.components).
    install(TARGETS _core LIBRARY DESTINATION dsrsic_cpp COMPONENT python)
  else()
    # Plain build: stage an importable package in <build>/python for ctest.
    set(DSRSIC_PYTHON_STAGE_DIR "${PROJECT_BINARY_DIR}/python")
    set_target_properties(_core PROPERTIES
      LIBRARY_OUTPUT_DIRECTORY "${DSRSIC_PYTHON_STAGE_DIR}/dsrsic_cpp$<0:>")
    add_custom_target(dsrsic_stage_python ALL
      COMMAND "${CMAKE_COMMAND}" -E copy_directory
              "${PROJECT_SOURCE_DIR}/python/dsrsic_cpp" "${DSRSIC_PYTHON_STAGE_DIR}/dsrsic_cpp"
      COMMENT "Staging python/dsrsic_cpp into ${DSRSIC_PYTHON_STAGE_DIR}"
      VERBATIM)
    add_dependencies(_core dsrsic_stage_python)
  endif()
endif()

# ---------------------------------------------------------------------------
# Install + exported CMake package (component "devel", never in the wheel)
# ---------------------------------------------------------------------------
set(DSRSIC_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/dsrsic")

install(TARGETS dsrsic_core
  EXPORT dsrsicTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT devel
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY "${PROJECT_SOURCE_DIR}/cpp/include/"
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  COMPONENT devel
  FILES_MATCHING PATTERN "*.hpp")
install(EXPORT dsrsicTargets
  NAMESPACE dsrsic::
  DESTINATION ${DSRSIC_INSTALL_CMAKEDIR}
  COMPONENT devel)

configure_package_config_file(
  "${PROJECT_SOURCE_DIR}/cmake/dsrsicConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/dsrsicConfig.cmake"
  INSTALL_DESTINATION ${DSRSIC_INSTALL_CMAKEDIR})
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/dsrsicConfigVersion.cmake"
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMajorVersion)
install(FILES
  "${PROJECT_BINARY_DIR}/dsrsicConfig.cmake"
  "${PROJECT_BINARY_DIR}/dsrsicConfigVersion.cmake"
  DESTINATION ${DSRSIC_INSTALL_CMAKEDIR}
  COMPONENT devel)

# ---------------------------------------------------------------------------
# Tests
# ---------------------------------------------------------------------------
if(DSRSIC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---------------------------------------------------------------------------
# C++ benchmarks (benchmarks/README.md); never installed
# ---------------------------------------------------------------------------
if(DSRSIC_BUILD_BENCHMARKS)
  add_executable(bench_fft "${PROJECT_SOURCE_DIR}/benchmarks/bench_fft.cpp")
  target_link_libraries(bench_fft PRIVATE dsrsic_core)
  set_target_properties(bench_fft PROPERTIES
    CXX_EXTENSIONS OFF
    RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/benchmarks")
  dsrsic_set_warnings(bench_fft)
  add_executable(bench_kernels "${PROJECT_SOURCE_DIR}/benchmarks/bench_kernels.cpp")
  target_link_libraries(bench_kernels PRIVATE dsrsic_core)
  set_target_properties(bench_kernels PROPERTIES
    CXX_EXTENSIONS OFF
    RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/benchmarks")
  dsrsic_set_warnings(bench_kernels)
  add_executable(bench_stages "${PROJECT_SOURCE_DIR}/benchmarks/bench_stages.cpp")
  target_link_libraries(bench_stages PRIVATE dsrsic_core)
  set_target_properties(bench_stages PROPERTIES
    CXX_EXTENSIONS OFF
    RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/benchmarks")
  dsrsic_set_warnings(bench_stages)
endif()

# ---------------------------------------------------------------------------
# Summary
# ---------------------------------------------------------------------------
if(_dsrsic_multi_config)
  set(_dsrsic_build_type "multi-config")
else()
  set(_dsrsic_build_type "${CMAKE_BUILD_TYPE}")
endif()
message(STATUS "")
message(STATUS "dsrsic ${PROJECT_VERSION} configuration")
message(STATUS "  build type ............... ${_dsrsic_build_type}")
message(STATUS "  C++ compiler ............. ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
message(STATUS "  Eigen3 ................... ${Eigen3_VERSION} (${Eigen3_DIR})")
message(STATUS "  DSRSIC_USE_OPENMP ........ ${DSRSIC_USE_OPENMP} (found: ${DSRSIC_HAVE_OPENMP})")
message(STATUS "  DSRSIC_MULTIVERSION ...... ${DSRSIC_MULTIVERSION}")
message(STATUS "  DSRSIC_TEAM_PROFILE ...... ${DSRSIC_TEAM_PROFILE}")
message(STATUS "  DSRSIC_BUILD_TESTS ....... ${DSRSIC_BUILD_TESTS}")
message(STATUS "  DSRSIC_BUILD_PYTHON ...... ${DSRSIC_BUILD_PYTHON}")
message(STATUS "  DSRSIC_BUILD_BENCHMARKS .. ${DSRSIC_BUILD_BENCHMARKS}")
message(STATUS "  DSRSIC_WARNINGS_AS_ERRORS  ${DSRSIC_WARNINGS_AS_ERRORS}")
if(DEFINED SKBUILD)
  message(STATUS "  scikit-build-core ........ ${SKBUILD_CORE_VERSION} (wheel build)")
endif()
if(Python_EXECUTABLE)
  message(STATUS "  Python ................... ${Python_EXECUTABLE} (${Python_VERSION})")
endif()
message(STATUS "  install prefix ........... ${CMAKE_INSTALL_PREFIX}")
message(STATUS "")
