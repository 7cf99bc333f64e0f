file(GLOB PERCEPTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ironkit_perception ${PERCEPTION_SOURCES})
target_link_libraries(ironkit_perception PUBLIC ironkit_core ${OpenCV_LIBS}
  nlohmann_json::nlohmann_json
  PRIVATE ironkit_warnings ${PCL_LIBRARIES} OpenMP::OpenMP_CXX)
target_include_directories(ironkit_perception SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(ironkit_perception PRIVATE ${PCL_DEFINITIONS})
# PCL headers dominate compile time: precompile the common ones once.
target_precompile_headers(ironkit_perception PRIVATE
  <pcl/point_types.h> <pcl/point_cloud.h> <pcl/search/kdtree.h> <opencv2/core.hpp> <vector>)
