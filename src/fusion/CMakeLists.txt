# KinectFusion on the CPU (ironkit fuse): sparse TSDF volume, marching cubes, frame-to-model
# ICP, RGB-D sequence reading. Depends on core + io only; PCL only for its marching-cubes
# tables (header, nothing linked).
file(GLOB FUSION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ironkit_fusion ${FUSION_SOURCES})
set_target_properties(ironkit_fusion PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(ironkit_fusion PUBLIC ironkit_core ironkit_io Eigen3::Eigen
  PRIVATE ironkit_warnings ${OpenCV_LIBS} OpenMP::OpenMP_CXX)
target_include_directories(ironkit_fusion SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})
