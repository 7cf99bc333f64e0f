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
# The toolkit links core + imgproc only: ximgproc maps ~145 libraries (GDAL, codecs) and cost
# 0.2 s at every start (issue 15); the thinning it gave is perception/thinning.h. Tests that
# compare against OpenCV's thinning link opencv_ximgproc themselves.
set(OpenCV_LIBS opencv_core opencv_imgproc)
find_package(OpenImageIO REQUIRED)
# PNG and TIFF on the common path without OpenImageIO's module (src/io/image_write_light.h).
find_package(PNG REQUIRED)
find_package(TIFF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(orocos_kdl REQUIRED)

# Warnings for our code only (PCL/VTK headers are included as SYSTEM).
add_library(ironkit_warnings INTERFACE)
target_compile_options(ironkit_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)

# Modules: shared libraries opened with dlopen on first use (core/module_loader.h), so that
# commands that need no image files or figures never map OpenImageIO, VTK or OSMesa.
# Libraries linked into a module are built position-independent.
set(IRONKIT_MODULE_OUTPUT_DIR ${CMAKE_BINARY_DIR}/modules)
function(ironkit_add_module name)
  add_library(${name} MODULE ${ARGN})
  set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${IRONKIT_MODULE_OUTPUT_DIR})
  # -Bsymbolic: the module's own functions bind to themselves, never to a same-named
  # forwarder of the process that opens it.
  target_link_options(${name} PRIVATE LINKER:-Bsymbolic LINKER:--no-undefined)
endfunction()

# Layers (dependencies point one way; the order is cmake/layers.cmake, checked by the ctest
# `layers`): core -> io -> perception -> eval ; synth, render beside; control on core only;
# closed_loop above control, perception and synth; fusion (core + io) beside perception.
add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/fusion)
add_subdirectory(src/perception)
add_subdirectory(src/synth)
add_subdirectory(src/control)
add_subdirectory(src/closed_loop)
add_subdirectory(eval)
add_subdirectory(render)
add_subdirectory(src/cli)
# Python module (`import ironkit`): Debian's /usr/bin/python3 and pybind11 (pybind11-dev).
option(IRONKIT_BUILD_PYTHON "Build the Python module (pybind11)" ON)
if(IRONKIT_BUILD_PYTHON)
  if(NOT DEFINED PYTHON_EXECUTABLE)
    set(PYTHON_EXECUTABLE /usr/bin/python3)
  endif()
  set(Python3_EXECUTABLE ${PYTHON_EXECUTABLE})
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG)
  if(pybind11_FOUND AND Python3_FOUND)
    add_subdirectory(src/python)
  else()
    message(WARNING "Python module disabled: needs pybind11-dev and python3-dev (scripts/install-deps.sh)")
  endif()
endif()

if(IRONKIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(IRONKIT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# The link graph of every library, for the ctest `layers` (cmake/layers.cmake, issue 24 item 4).
include(cmake/layers.cmake)
ironkit_record_links(${CMAKE_BINARY_DIR}/layer_links.cmake)
