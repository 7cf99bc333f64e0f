# `import ironkit` (pybind11 + numpy, Debian's /usr/bin/python3). Built into
# ${CMAKE_BINARY_DIR}/python; scripts/setup.sh puts that folder on /usr/bin/python3's path
# (a .pth file in its site-packages). perceive_output.cc and scan_input.cc are compiled in again
# so that Python takes its options and reads scans and depth frames the same way as `ironkit perceive`.
add_library(ironkit_python MODULE ironkit_module.cc ${PROJECT_SOURCE_DIR}/src/cli/perceive_output.cc
  ${PROJECT_SOURCE_DIR}/src/cli/scan_input.cc)
target_link_libraries(ironkit_python PRIVATE pybind11::module ironkit_core ironkit_io ironkit_fusion ironkit_perception
  ironkit_eval nlohmann_json::nlohmann_json CLI11::CLI11 ironkit_warnings)
set_target_properties(ironkit_python PROPERTIES
  OUTPUT_NAME ironkit
  PREFIX "${PYTHON_MODULE_PREFIX}"
  SUFFIX "${PYTHON_MODULE_EXTENSION}"
  CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_options(ironkit_python PRIVATE LINKER:-Bsymbolic LINKER:--as-needed)
