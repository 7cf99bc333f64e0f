# Headless figures (VTK + OSMesa, no X display). VTK, OSMesa and GLEW stay inside render/*.cc;
# the public headers (render/figures.h) take plain data. Nothing in the toolkit depends on it.
find_package(VTK COMPONENTS CommonCore CommonDataModel CommonColor RenderingCore RenderingOpenGL2
  RenderingFreeType RenderingAnnotation RenderingContext2D RenderingContextOpenGL2 ChartsCore
  InteractionStyle QUIET)
find_library(IRONKIT_OSMESA_LIBRARY NAMES OSMesa)
find_path(IRONKIT_OSMESA_INCLUDE_DIR GL/osmesa.h)
if(NOT VTK_FOUND OR NOT IRONKIT_OSMESA_LIBRARY OR NOT IRONKIT_OSMESA_INCLUDE_DIR)
  message(WARNING "ironkit_render disabled: needs VTK 9 (libvtk9-dev) and OSMesa (libosmesa6-dev)")
  return()
endif()

file(GLOB RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM RENDER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/module_entry.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/figures_client.cc)
add_library(ironkit_render STATIC ${RENDER_SOURCES})
set_target_properties(ironkit_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(ironkit_render PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(ironkit_render SYSTEM PRIVATE ${IRONKIT_OSMESA_INCLUDE_DIR})
# libOSMesa comes before the VTK libraries on every link line: OpenGL 1.x entry points
# (glClear, glViewport, ...) are linked directly, not through GLEW, and must resolve to Mesa's
# OSMesa implementation rather than the GLX/GLVND libGL that VTK also pulls in.
target_link_libraries(ironkit_render
  PUBLIC ironkit_core ironkit_io ironkit_perception ${IRONKIT_OSMESA_LIBRARY}
  PRIVATE ironkit_warnings ${VTK_LIBRARIES} OpenImageIO::OpenImageIO ${CMAKE_DL_LIBS})
# offscreen_context.cc defines glXGetProcAddress(ARB) and glewInit to interpose on libGLEW
# (see the comment there). The executable must export them so that libGLEW/libvtk*, loaded
# later, bind to these definitions instead of libGL's / libGLEW's own.
# Executables only: in a shared library (the render module) the same option would undo
# -Bsymbolic for these symbols and bind the module's references to the executable's forwarders.
set(_exe "$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>")
target_link_options(ironkit_render INTERFACE
  "$<${_exe}:LINKER:--export-dynamic-symbol=glXGetProcAddressARB>"
  "$<${_exe}:LINKER:--export-dynamic-symbol=glXGetProcAddress>"
  "$<${_exe}:LINKER:--export-dynamic-symbol=glewInit>")
vtk_module_autoinit(TARGETS ironkit_render MODULES ${VTK_LIBRARIES})

# The ironkit executable does not link ironkit_render (the tests do): it links
# ironkit_render_client, whose figures.h functions forward to libironkit_render_module.so,
# opened on the first render (module_api.h). The executable exports the same three GL entry
# points, forwarding to the module's.
ironkit_add_module(ironkit_render_module ${CMAKE_CURRENT_SOURCE_DIR}/module_entry.cc)
target_link_libraries(ironkit_render_module PRIVATE ironkit_render ironkit_warnings)
target_include_directories(ironkit_render_module SYSTEM PRIVATE ${IRONKIT_OSMESA_INCLUDE_DIR})
# figure_options.cc (option checks, figure names; no VTK) is in both: options are checked before
# the module is opened.
add_library(ironkit_render_client STATIC ${CMAKE_CURRENT_SOURCE_DIR}/figures_client.cc
            ${CMAKE_CURRENT_SOURCE_DIR}/figure_options.cc)
target_include_directories(ironkit_render_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ironkit_render_client PUBLIC ironkit_core ironkit_io ironkit_perception
  PRIVATE ironkit_warnings)
target_link_options(ironkit_render_client INTERFACE
  "LINKER:--export-dynamic-symbol=glXGetProcAddressARB"
  "LINKER:--export-dynamic-symbol=glXGetProcAddress"
  "LINKER:--export-dynamic-symbol=glewInit")
add_dependencies(ironkit_render_client ironkit_render_module)
