file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ironkit_io ${IO_SOURCES})
target_link_libraries(ironkit_io PUBLIC ironkit_core ${OpenCV_LIBS}
  PRIVATE ironkit_warnings OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json ${PCL_LIBRARIES})
target_include_directories(ironkit_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} PRIVATE ${PCL_INCLUDE_DIRS})
