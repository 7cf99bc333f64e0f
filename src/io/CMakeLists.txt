add_library(ironkit_io ply_io.cc pcd_io.cc read_scan.cc image_io.cc)
target_link_libraries(ironkit_io PUBLIC ironkit_core ${OpenCV_LIBS}
  PRIVATE ironkit_warnings OpenImageIO::OpenImageIO ${PCL_LIBRARIES})
target_include_directories(ironkit_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} PRIVATE ${PCL_INCLUDE_DIRS})
