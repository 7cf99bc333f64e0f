# TEO arm model (KDL), arm interface with mock and recorded arms, and the ironing controller.
# Depends on core (and KDL) only: a driver for a real arm pulls in neither perception nor the
# scene generator (issue 24 item 4; the closed-loop experiment is src/closed_loop).
# orocos-KDL stays inside the .cc files (see teo_arm.h).
file(GLOB CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ironkit_control ${CONTROL_SOURCES})
target_link_libraries(ironkit_control PUBLIC ironkit_core
  nlohmann_json::nlohmann_json PRIVATE ironkit_warnings ${orocos_kdl_LIBRARIES})
target_include_directories(ironkit_control SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
