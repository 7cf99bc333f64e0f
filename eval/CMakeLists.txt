# ironkit_eval: datasets, labels, JSI, threshold sweep, gates and report writers.
# Depends on io and perception only (never on render: figures come in as file paths).
file(GLOB EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ironkit_eval ${EVAL_SOURCES})
set_target_properties(ironkit_eval PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(ironkit_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ironkit_eval PUBLIC ironkit_io ironkit_perception ${OpenCV_LIBS} nlohmann_json::nlohmann_json
  PRIVATE ironkit_warnings)
target_include_directories(ironkit_eval SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# CI accuracy check (issue 12 item 3): the README's main command on datasets/paper10 (tuning
# split datasets/tune, as there), gated twice:
#  - absolute: the committed floors eval/floors/paper10.json (per descriptor: mean JSI and
#    every scan's JSI). No set-up command writes that file; it changes only by a deliberate
#    commit that says why, so a regression that lands with a regenerated report still fails.
#  - relative: a mean JSI more than 0.02 below the committed reference report
#    reports/paper10/results.json (descriptors present in both files).
set(IRONKIT_PAPER10_FLOORS ${PROJECT_SOURCE_DIR}/eval/floors/paper10.json)
set(IRONKIT_PAPER10_REFERENCE ${PROJECT_SOURCE_DIR}/reports/paper10/results.json)
if(IRONKIT_BUILD_TESTS AND CMAKE_VERSION VERSION_GREATER_EQUAL 3.19
   AND EXISTS ${IRONKIT_PAPER10_FLOORS}
   AND EXISTS ${PROJECT_SOURCE_DIR}/datasets/paper10)
  enable_testing()
  file(READ ${IRONKIT_PAPER10_FLOORS} _floors)
  string(JSON _count LENGTH "${_floors}" descriptors)
  set(_reference "{}")
  if(EXISTS ${IRONKIT_PAPER10_REFERENCE})
    file(READ ${IRONKIT_PAPER10_REFERENCE} _reference)
  endif()
  set(_gates)
  set(_descriptors)
  math(EXPR _last "${_count} - 1")
  foreach(i RANGE ${_last})
    string(JSON _name MEMBER "${_floors}" descriptors ${i})
    list(APPEND _descriptors ${_name})
    string(JSON _ref ERROR_VARIABLE _no_ref GET "${_reference}" summary ${_name} mean_jsi)
    if(NOT _no_ref)
      list(APPEND _gates --require "${_name}.mean_jsi>=ref.${_name}.mean_jsi-0.02")
    endif()
  endforeach()
  if(_gates)
    list(PREPEND _gates --reference ${IRONKIT_PAPER10_REFERENCE})
  endif()
  string(REPLACE ";" "," _descriptor_list "${_descriptors}")
  # Configure again when the floors or the reference report change.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${IRONKIT_PAPER10_FLOORS})
  if(EXISTS ${IRONKIT_PAPER10_REFERENCE})
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${IRONKIT_PAPER10_REFERENCE})
  endif()
  add_test(NAME eval_paper10_accuracy
    COMMAND ironkit eval datasets/paper10 --tune datasets/tune -o ${CMAKE_BINARY_DIR}/eval_paper10
      --descriptors ${_descriptor_list} --no-figures
      --floors ${IRONKIT_PAPER10_FLOORS} ${_gates}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(eval_paper10_accuracy PROPERTIES TIMEOUT 3600 LABELS accuracy)
endif()
