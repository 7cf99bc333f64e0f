# ironkit_eval: datasets, labels, JSI, threshold sweep, gates and report writers.
# Depends on io and perception only (never on render: figures come in as file paths).
file(GLOB EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ironkit_eval ${EVAL_SOURCES})
set_target_properties(ironkit_eval PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(ironkit_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ironkit_eval PUBLIC ironkit_io ironkit_perception ${OpenCV_LIBS} nlohmann_json::nlohmann_json
  PRIVATE ironkit_warnings)
target_include_directories(ironkit_eval SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# CI accuracy check: `ironkit eval datasets/paper10` (the README's main command, tuning split
# datasets/tune as there) gated against the committed reference report: it fails (exit 3)
# when a descriptor's mean JSI drops more than 0.02 below reports/paper10/results.json.
set(IRONKIT_PAPER10_REFERENCE ${PROJECT_SOURCE_DIR}/reports/paper10/results.json)
if(IRONKIT_BUILD_TESTS AND CMAKE_VERSION VERSION_GREATER_EQUAL 3.19
   AND EXISTS ${IRONKIT_PAPER10_REFERENCE}
   AND EXISTS ${PROJECT_SOURCE_DIR}/datasets/paper10)
  enable_testing()
  file(READ ${IRONKIT_PAPER10_REFERENCE} _reference)
  string(JSON _count LENGTH "${_reference}" summary)
  set(_gates)
  set(_descriptors)
  math(EXPR _last "${_count} - 1")
  foreach(i RANGE ${_last})
    string(JSON _name MEMBER "${_reference}" summary ${i})
    list(APPEND _descriptors ${_name})
    list(APPEND _gates --require "${_name}.mean_jsi>=ref.${_name}.mean_jsi-0.02")
  endforeach()
  string(REPLACE ";" "," _descriptor_list "${_descriptors}")
  # Configure again when the reference report changes.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${IRONKIT_PAPER10_REFERENCE})
  add_test(NAME eval_paper10_accuracy
    COMMAND ironkit eval datasets/paper10 -o ${CMAKE_BINARY_DIR}/eval_paper10
      --descriptors ${_descriptor_list} --no-figures
      --reference ${IRONKIT_PAPER10_REFERENCE} ${_gates}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(eval_paper10_accuracy PROPERTIES TIMEOUT 3600 LABELS accuracy)
endif()
