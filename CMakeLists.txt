cmake_minimum_required(VERSION 3.18)
project(ironkit VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

option(IRONKIT_BUILD_TESTS "Build GoogleTest suite" ON)
option(IRONKIT_BUILD_BENCH "Build Google Benchmark microbenchmarks" ON)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(PCL 1.12 REQUIRED COMPONENTS common io search kdtree sample_consensus segmentation features filters surface)
find_package(OpenCV REQUIRED COMPONENTS core imgproc ximgproc)
find_package(OpenImageIO REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(orocos_kdl REQUIRED)

# Warnings for our code only (PCL/VTK headers are included as SYSTEM).
add_library(ironkit_warnings INTERFACE)
target_compile_options(ironkit_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)

# Layers (dependencies point one way):
#   core -> io -> perception -> eval ; synth, control, render beside, never below.
add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/perception)
add_subdirectory(src/synth)
add_subdirectory(src/control)
add_subdirectory(eval)
add_subdirectory(render)
add_subdirectory(src/cli)

if(IRONKIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(IRONKIT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
