# One GoogleTest executable built from every tests/cpp/test_*.cpp.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB DSRSIC_GTEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
if(NOT DSRSIC_GTEST_SOURCES)
  message(WARNING "dsrsic: no tests/cpp/test_*.cpp found; dsrsic_gtests not built")
  return()
endif()

add_executable(dsrsic_gtests ${DSRSIC_GTEST_SOURCES})
target_link_libraries(dsrsic_gtests PRIVATE dsrsic::dsrsic GTest::gtest_main)
# Direct C++ references for the tests live next to them (tests/cpp/reference/).
target_include_directories(dsrsic_gtests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
set_target_properties(dsrsic_gtests PROPERTIES CXX_EXTENSIONS OFF)
dsrsic_set_warnings(dsrsic_gtests)

# PRE_TEST: list the cases when ctest runs, not as a post-build step.
gtest_discover_tests(dsrsic_gtests
                     TEST_PREFIX "gtest."
                     DISCOVERY_MODE PRE_TEST
                     DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS cpp)
