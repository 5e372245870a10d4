# Included from the top-level CMakeLists.txt when DSRSIC_BUILD_TESTS=ON.
# `ctest` is the single test entry point: GoogleTest cases, one ctest per
# pytest file, and a consumer build against the installed CMake package.

# --- C++ (GoogleTest) --------------------------------------------------------
add_subdirectory(cpp)

# --- Python: one ctest per tests/python/test_*.py -----------------------------
# Runs in the repo root so pyproject's [tool.pytest.ini_options] applies.
# Without DSRSIC_BUILD_PYTHON the interpreter must already have dsrsic_cpp
# installed (scripts/run.sh does `pip install .` first); with it, the package
# staged in <build>/python is put first on PYTHONPATH.
file(GLOB DSRSIC_PYTEST_FILES CONFIGURE_DEPENDS
     "${PROJECT_SOURCE_DIR}/tests/python/test_*.py")
foreach(test_file IN LISTS DSRSIC_PYTEST_FILES)
  get_filename_component(test_stem "${test_file}" NAME_WE)
  add_test(NAME pytest.${test_stem}
           COMMAND "${Python_EXECUTABLE}" -m pytest -ra --strict-markers "${test_file}"
           WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  # pytest exit code 5 = "no tests collected" -> reported as skipped by ctest.
  set_tests_properties(pytest.${test_stem} PROPERTIES SKIP_RETURN_CODE 5 LABELS python)
  # tests/python/conftest.py writes this pytest's peak RSS there; scripts/run.sh reports the largest.
  set_property(TEST pytest.${test_stem} APPEND PROPERTY
               ENVIRONMENT "DSRSIC_RSS_DIR=${PROJECT_BINARY_DIR}/pytest_rss")
  # One BLAS thread per pytest: the NumPy references' matrix products gain nothing from a second thread on
  # CI's 2 cores while ctest runs other work, and threaded OpenBLAS made test_literal 6x slower under load.
  set_property(TEST pytest.${test_stem} APPEND PROPERTY ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
  if(DSRSIC_PYTHON_STAGE_DIR)
    set_property(TEST pytest.${test_stem} APPEND PROPERTY
                 ENVIRONMENT "PYTHONPATH=${DSRSIC_PYTHON_STAGE_DIR}")
  endif()
endforeach()

# --- Consumer: install component devel, build tests/cmake_consume against it --
add_test(NAME cmake_consume
         COMMAND "${CMAKE_COMMAND}"
                 "-DDSRSIC_BUILD_DIR=${PROJECT_BINARY_DIR}"
                 "-DDSRSIC_CONFIG=$<CONFIG>"
                 "-DINSTALL_PREFIX=${PROJECT_BINARY_DIR}/_install"
                 "-DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/cmake_consume"
                 "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cmake_consume"
                 "-DCMAKE_GENERATOR=${CMAKE_GENERATOR}"
                 "-DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
                 "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/cmake_consume/run_consume.cmake")
set_tests_properties(cmake_consume PROPERTIES LABELS cmake TIMEOUT 600)

# --- Serial build: the library and GoogleTests without OpenMP, warnings as errors, profile hooks on -----
add_test(NAME serial_build
         COMMAND "${CMAKE_COMMAND}"
                 "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}"
                 "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/serial_build"
                 "-DCMAKE_GENERATOR=${CMAKE_GENERATOR}"
                 "-DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
                 "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/serial_build/run_serial.cmake")
set_tests_properties(serial_build PROPERTIES LABELS cmake TIMEOUT 1800)
