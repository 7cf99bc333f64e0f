# The layers of ironkit, lowest first: the one place their order is written (ARCHITECTURE.md
# draws it). A library links only libraries of LOWER layers, never one of its own layer or one
# above (issue 24 item 4: control links core and KDL only, so a driver for a real arm pulls in
# neither PCL, OpenCV nor the scene generator; the closed-loop experiment sits above control,
# perception and synth). The ctest `layers` (tests/check_layers.cmake) checks the link graph
# that ironkit_record_links() writes at the end of the configure step.
set(IRONKIT_LAYERS core io_control perception_synth_fusion eval_closed_loop_render render_module apps)
set(IRONKIT_LAYER_core ironkit_core)
set(IRONKIT_LAYER_io_control ironkit_io ironkit_io_asan ironkit_image_module ironkit_control)
set(IRONKIT_LAYER_perception_synth_fusion ironkit_perception ironkit_synth ironkit_fusion
    ironkit_ball_kernels_sse2 ironkit_ball_kernels_avx2 ironkit_ball_kernels_avx512)
set(IRONKIT_LAYER_eval_closed_loop_render ironkit_eval ironkit_eval_asan ironkit_closed_loop ironkit_render
    ironkit_render_client)
set(IRONKIT_LAYER_render_module ironkit_render_module)
set(IRONKIT_LAYER_apps ironkit ironkit_python)
# Build settings, no code: any layer may link them.
set(IRONKIT_LAYER_FREE ironkit_warnings)

# Writes FILE: for every library of the project (and the ironkit executable) the ironkit_*
# targets it links (LINK_LIBRARIES and INTERFACE_LINK_LIBRARIES, generator expressions
# included), as set(IRONKIT_LINKS_<target> ...) lines and IRONKIT_LINKED_TARGETS.
function(ironkit_record_links file)
  set(_dirs ${PROJECT_SOURCE_DIR})
  set(_targets)
  while(_dirs)
    list(POP_FRONT _dirs _dir)
    get_property(_sub DIRECTORY ${_dir} PROPERTY SUBDIRECTORIES)
    list(APPEND _dirs ${_sub})
    get_property(_t DIRECTORY ${_dir} PROPERTY BUILDSYSTEM_TARGETS)
    list(APPEND _targets ${_t})
  endwhile()
  set(_out "# Written by ironkit_record_links (cmake/layers.cmake); read by tests/check_layers.cmake.\n")
  set(_recorded)
  foreach(_t IN LISTS _targets)
    get_target_property(_type ${_t} TYPE)
    if(NOT _type MATCHES "LIBRARY$" AND NOT _t STREQUAL "ironkit")
      continue()  # tests, benchmarks and tools are executables at the top
    endif()
    if(_type STREQUAL "INTERFACE_LIBRARY" AND NOT _t MATCHES "^ironkit_")
      continue()
    endif()
    set(_links)
    foreach(_prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
      get_target_property(_v ${_t} ${_prop})
      if(_v)
        string(REGEX MATCHALL "ironkit_[A-Za-z0-9_]+" _found "${_v}")
        list(APPEND _links ${_found})
      endif()
    endforeach()
    list(REMOVE_DUPLICATES _links)
    string(APPEND _out "set(IRONKIT_LINKS_${_t} \"${_links}\")\n")
    list(APPEND _recorded ${_t})
  endforeach()
  string(APPEND _out "set(IRONKIT_LINKED_TARGETS \"${_recorded}\")\n")
  file(WRITE ${file} "${_out}")
endfunction()
