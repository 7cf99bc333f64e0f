# Simulated scenes, RGB-D scanner, TSDF fusion (OpenCV core/imgproc only inside .cc files).
file(GLOB SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ironkit_synth ${SYNTH_SOURCES})
target_link_libraries(ironkit_synth PUBLIC ironkit_core ironkit_io
  PRIVATE ironkit_warnings ${OpenCV_LIBS} OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
target_include_directories(ironkit_synth SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
