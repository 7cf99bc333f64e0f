add_library(ironkit_core scan.cc log.cc text.cc threads.cc)
target_include_directories(ironkit_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ironkit_core PUBLIC Eigen3::Eigen PRIVATE ironkit_warnings)
