# The one binary: main.cc dispatches to cmd_<name>.cc, one file per subcommand.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(ironkit ${CLI_SOURCES})
target_link_libraries(ironkit PRIVATE ironkit_warnings ironkit_core ironkit_io ironkit_fusion ironkit_perception
  nlohmann_json::nlohmann_json CLI11::CLI11)
# --as-needed: no library the executable does not call into is mapped at start (issue 15).
target_link_options(ironkit PRIVATE LINKER:--as-needed)
# Figures through the render module, opened on first use (render/module_api.h).
foreach(lib ironkit_eval ironkit_synth ironkit_control ironkit_closed_loop ironkit_render_client)
  if(TARGET ${lib})
    target_link_libraries(ironkit PRIVATE ${lib})
  endif()
endforeach()
# eval_support.cc renders per-scan report figures when the render module is built.
if(TARGET ironkit_render_client)
  target_compile_definitions(ironkit PRIVATE IRONKIT_HAVE_RENDER)
endif()
