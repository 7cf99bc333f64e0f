add_library(ironkit_core scan.cc log.cc text.cc threads.cc module_loader.cc)
set_target_properties(ironkit_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(ironkit_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ironkit_core PUBLIC Eigen3::Eigen PRIVATE ironkit_warnings ${CMAKE_DL_LIBS})
set_source_files_properties(module_loader.cc PROPERTIES
  COMPILE_DEFINITIONS IRONKIT_MODULE_DIR="${IRONKIT_MODULE_OUTPUT_DIR}")
