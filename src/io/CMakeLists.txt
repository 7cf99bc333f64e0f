file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# OpenImageIO (image files) lives in a module opened on first use (io_modules.h), so
# ironkit_io itself does not link it. The PLY and PCD readers are our own code.
# PNG files are READ by ironkit_io itself through libpng (png_read.cc, issue 27: our own error
# handlers, sizes checked before allocating), TIFF files through libtiff (tiff_read.cc), so
# reading a depth frame, colour image or mask never maps the module (~120 MB resident, ~0.5-5 s
# to load).
set(IO_IMAGE_MODULE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/image_io.cc ${CMAKE_CURRENT_SOURCE_DIR}/image_module_entry.cc)
list(REMOVE_ITEM IO_SOURCES ${IO_IMAGE_MODULE_SOURCES})
add_library(ironkit_io ${IO_SOURCES})
set_target_properties(ironkit_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(ironkit_io PUBLIC ironkit_core ${OpenCV_LIBS} PRIVATE ironkit_warnings nlohmann_json::nlohmann_json
  PNG::PNG TIFF::TIFF)
target_include_directories(ironkit_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

ironkit_add_module(ironkit_image_module ${IO_IMAGE_MODULE_SOURCES})
target_link_libraries(ironkit_image_module PRIVATE ironkit_core ironkit_warnings OpenImageIO::OpenImageIO ${OpenCV_LIBS})
target_include_directories(ironkit_image_module SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(ironkit_io ironkit_image_module)
