# Minimal downstream project: uses the *installed* dsrsic CMake package.
cmake_minimum_required(VERSION 3.18...3.31)
project(dsrsic_consume LANGUAGES CXX)

find_package(dsrsic REQUIRED)
message(STATUS "dsrsic ${dsrsic_VERSION} from ${dsrsic_DIR}")

add_executable(dsrsic_consume main.cpp)
target_link_libraries(dsrsic_consume PRIVATE dsrsic::dsrsic)
