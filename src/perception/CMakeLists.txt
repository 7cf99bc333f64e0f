file(GLOB PERCEPTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# The ball kernels are compiled once per instruction set (simd_lanes.h), each in its own
# namespace; simd_dispatch.cc picks one at run time.
set(BALL_KERNEL_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/normals_fast.cc
                        ${CMAKE_CURRENT_SOURCE_DIR}/wild_fast.cc
                        ${CMAKE_CURRENT_SOURCE_DIR}/rsd_fast.cc)
list(REMOVE_ITEM PERCEPTION_SOURCES ${BALL_KERNEL_SOURCES})
add_library(ironkit_perception ${PERCEPTION_SOURCES})
set_target_properties(ironkit_perception PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(BALL_KERNEL_LEVELS sse2)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  list(APPEND BALL_KERNEL_LEVELS avx2 avx512)
  target_compile_definitions(ironkit_perception PRIVATE IRONKIT_HAVE_AVX2_KERNELS=1)
endif()
foreach(level IN LISTS BALL_KERNEL_LEVELS)
  set(kernels ironkit_ball_kernels_${level})
  add_library(${kernels} OBJECT ${BALL_KERNEL_SOURCES})
  set_target_properties(${kernels} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_definitions(${kernels} PRIVATE IRONKIT_SIMD_NS=${level} ${PCL_DEFINITIONS})
  # No fused multiply-add anywhere: the ball test must round exactly as FLANN's float code.
  # -O3: measured on the 538k-vertex room scan (2 threads, AVX-512), normals + WiLD took
  # 0.45-0.51 s at -O2 and 0.38 s at -O3 (the lane loops are unrolled and kept in registers).
  target_compile_options(${kernels} PRIVATE -ffp-contract=off -O3)
  if(level STREQUAL "avx2")
    target_compile_options(${kernels} PRIVATE -mavx2)
  elseif(level STREQUAL "avx512")
    # Eigen requires FMA with AVX-512; -ffp-contract=off still keeps our ball test unfused.
    target_compile_options(${kernels} PRIVATE -mavx512f -mavx2 -mfma)
  endif()
  target_link_libraries(${kernels} PRIVATE ironkit_core ironkit_warnings Eigen3::Eigen
                        OpenMP::OpenMP_CXX)
  target_include_directories(${kernels} SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_sources(ironkit_perception PRIVATE $<TARGET_OBJECTS:${kernels}>)
endforeach()

target_link_libraries(ironkit_perception PUBLIC ironkit_core ${OpenCV_LIBS}
  nlohmann_json::nlohmann_json
  PRIVATE ironkit_warnings ${PCL_LIBRARIES} OpenMP::OpenMP_CXX)
target_include_directories(ironkit_perception SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(ironkit_perception PRIVATE ${PCL_DEFINITIONS})
# PCL headers dominate compile time: precompile the common ones once.
target_precompile_headers(ironkit_perception PRIVATE
  <pcl/point_types.h> <pcl/point_cloud.h> <pcl/search/kdtree.h> <opencv2/core.hpp> <vector>)
