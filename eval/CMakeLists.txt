# ironkit_eval: datasets, labels, JSI, threshold sweep, gates and report writers.
# Depends on io and perception only (never on render: figures come in as file paths).
file(GLOB EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ironkit_eval ${EVAL_SOURCES})
set_target_properties(ironkit_eval PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(ironkit_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ironkit_eval PUBLIC ironkit_io ironkit_perception ${OpenCV_LIBS} nlohmann_json::nlohmann_json
  PRIVATE ironkit_warnings)
target_include_directories(ironkit_eval SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# CI accuracy check (issue 12 item 3, issue 23 item 5): the README's main command on
# datasets/paper10 (tuning split datasets/tune, as there), gated ONLY by the committed,
# pre-registered floors eval/floors/paper10.json (per descriptor: mean JSI and every scan's JSI,
# with why and the date they were set). No set-up command writes that file; it changes only by a
# deliberate commit that says why. No gate reads a file the main command regenerates (the old
# relative gate against reports/paper10/results.json compared the code with itself): the test
# eval_gates_are_fixed_floors checks this test's command line.
set(IRONKIT_PAPER10_FLOORS ${PROJECT_SOURCE_DIR}/eval/floors/paper10.json)
if(IRONKIT_BUILD_TESTS AND CMAKE_VERSION VERSION_GREATER_EQUAL 3.19
   AND EXISTS ${IRONKIT_PAPER10_FLOORS}
   AND EXISTS ${PROJECT_SOURCE_DIR}/datasets/paper10)
  enable_testing()
  file(READ ${IRONKIT_PAPER10_FLOORS} _floors)
  string(JSON _count LENGTH "${_floors}" descriptors)
  set(_descriptors)
  math(EXPR _last "${_count} - 1")
  foreach(i RANGE ${_last})
    string(JSON _name MEMBER "${_floors}" descriptors ${i})
    list(APPEND _descriptors ${_name})
  endforeach()
  string(REPLACE ";" "," _descriptor_list "${_descriptors}")
  # Configure again when the floors change.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${IRONKIT_PAPER10_FLOORS})
  add_test(NAME eval_paper10_accuracy
    COMMAND ironkit eval datasets/paper10 --tune datasets/tune -o ${CMAKE_BINARY_DIR}/eval_paper10
      --descriptors ${_descriptor_list} --no-figures
      --floors ${IRONKIT_PAPER10_FLOORS}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(eval_paper10_accuracy PROPERTIES TIMEOUT 3600 LABELS accuracy)
  # The gates of eval_paper10_accuracy read only fixed files (issue 23 item 5).
  add_test(NAME eval_gates_are_fixed_floors
    COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND} -DBUILD=${CMAKE_BINARY_DIR}
      -DGENERATED=${PROJECT_SOURCE_DIR}/reports -P ${PROJECT_SOURCE_DIR}/tests/check_gates_fixed.cmake)
  set_tests_properties(eval_gates_are_fixed_floors PROPERTIES LABELS eval)
endif()
