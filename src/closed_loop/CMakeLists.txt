# The closed-loop ironing experiment (paper II-B, Table II): scenes (synthetic, flattened by the
# mock as it irons; stored scans), perception in the loop, the loop and its tables. It sits
# above control, perception and synth (issue 24 item 4: control depends on core and KDL only).
file(GLOB CLOSED_LOOP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ironkit_closed_loop ${CLOSED_LOOP_SOURCES})
target_link_libraries(ironkit_closed_loop PUBLIC ironkit_control ironkit_perception ironkit_synth
  nlohmann_json::nlohmann_json PRIVATE ironkit_warnings)
