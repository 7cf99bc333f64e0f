# TEO arm model (KDL), arm interface with mock and recorded arms, the ironing controller, and
# the closed-loop experiment (closed_loop.h; its scenes use synth and perception).
# orocos-KDL stays inside the .cc files (see teo_arm.h).
file(GLOB CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ironkit_control ${CONTROL_SOURCES})
target_link_libraries(ironkit_control PUBLIC ironkit_core ironkit_perception ironkit_synth
  nlohmann_json::nlohmann_json PRIVATE ironkit_warnings ${orocos_kdl_LIBRARIES})
target_include_directories(ironkit_control SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
