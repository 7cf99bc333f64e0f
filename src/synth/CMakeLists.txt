# Simulated scenes, RGB-D scanner, TSDF fusion (OpenCV core/imgproc only inside .cc files).
file(GLOB SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ironkit_synth ${SYNTH_SOURCES})
# nlohmann_json is PUBLIC only so that the synth tests can read dataset.json (header-only).
target_link_libraries(ironkit_synth PUBLIC ironkit_core ironkit_io nlohmann_json::nlohmann_json
  PRIVATE ironkit_warnings ${OpenCV_LIBS} OpenMP::OpenMP_CXX)
target_include_directories(ironkit_synth SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
