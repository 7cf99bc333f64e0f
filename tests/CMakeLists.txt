include(GoogleTest)
# One test binary per module: tests/<module>_*_test.cc -> ironkit_<module>_tests, so one
# module's broken test never blocks another's. Modules add their libraries below.
set(IRONKIT_TEST_DATA_DIR ${PROJECT_SOURCE_DIR})
function(ironkit_module_tests module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}_*_test.cc)
  if(NOT sources)
    return()
  endif()
  add_executable(ironkit_${module}_tests ${sources})
  target_link_libraries(ironkit_${module}_tests PRIVATE ironkit_warnings GTest::gtest_main ${ARGN})
  target_compile_definitions(ironkit_${module}_tests PRIVATE
    IRONKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    IRONKIT_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    IRONKIT_BINARY="$<TARGET_FILE:ironkit>")
  add_dependencies(ironkit_${module}_tests ironkit)
  gtest_discover_tests(ironkit_${module}_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "DISPLAY=" LABELS ${module})
endfunction()

ironkit_module_tests(core ironkit_core)
ironkit_module_tests(io ironkit_io)
ironkit_module_tests(perception ironkit_perception ironkit_io opencv_ximgproc)
ironkit_module_tests(cli ironkit_io nlohmann_json::nlohmann_json)
if(TARGET ironkit_synth)
  ironkit_module_tests(synth ironkit_synth ironkit_io)
endif()
if(TARGET ironkit_eval)
  ironkit_module_tests(eval ironkit_eval ironkit_io)
endif()
if(TARGET ironkit_control)
  ironkit_module_tests(control ironkit_control)
endif()
if(TARGET ironkit_render)
  ironkit_module_tests(render ironkit_render ironkit_io)
endif()

# `ironkit eval --slurm` on a throw-away one-node Slurm cluster (slurm-wlm + munge, started and
# stopped by the script in a scratch folder); skipped (exit 77) without the binaries or root.
add_test(NAME slurm_eval COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_eval_test.sh $<TARGET_FILE:ironkit>)
set_tests_properties(slurm_eval PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 900 RUN_SERIAL TRUE)

# The labelling page in a real browser: Debian's headless chromium driven by puppeteer-core
# (tests/browser, installed with `npm ci` by scripts/install-deps.sh). Skipped without chromium.
add_test(NAME browser_label_page
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/browser/label_page_test.sh $<TARGET_FILE:ironkit>
    ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/browser_label_page)
set_tests_properties(browser_label_page PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 300)

# The README walkthrough (frames -> label -> import -> check -> eval) on generated frames.
if(TARGET ironkit_synth)
  add_executable(write_frames tools/write_frames.cc)
  target_link_libraries(write_frames PRIVATE ironkit_warnings ironkit_synth ironkit_io)
  add_test(NAME walkthrough
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/walkthrough_test.sh $<TARGET_FILE:ironkit>
      $<TARGET_FILE:write_frames> ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/walkthrough)
  set_tests_properties(walkthrough PROPERTIES TIMEOUT 600)
endif()

# Robustness corpus (issue 13): small bad files generated at test time by
# tests/robustness/make_corpus.py, replayed against the CLI (exit code, one-line message naming
# the file, memory ceiling). Debian's python3 (standard library only).
find_program(IRONKIT_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(IRONKIT_SYSTEM_PYTHON3)
  add_test(NAME robustness_corpus
    COMMAND ${IRONKIT_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/robustness/run_corpus.py
            $<TARGET_FILE:ironkit> ${CMAKE_CURRENT_BINARY_DIR}/robustness_corpus --make)
  set_tests_properties(robustness_corpus PROPERTIES LABELS robustness TIMEOUT 900 ENVIRONMENT "DISPLAY=")
endif()

# Sanitizer run of the reader and evaluation tests (issue 13; scripts/sanitize.sh turns it on):
# io and eval compiled a second time with ASan + UBSan into *_asan libraries and test binaries
# in this same build directory, linked against the ordinary perception/core libraries, so a
# sanitizer build costs ~20 extra compilations instead of a second full build. Tests appear
# as asan.<Suite>.<Test> with the label `sanitize`.
option(IRONKIT_SANITIZE_TESTS "build asan.* copies of the io and eval tests (ASan + UBSan)" OFF)
if(IRONKIT_SANITIZE_TESTS AND TARGET ironkit_eval)
  set(_san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  file(GLOB _io_src CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/io/*.cc)
  add_library(ironkit_io_asan STATIC ${_io_src})
  target_link_libraries(ironkit_io_asan PUBLIC ironkit_core ${OpenCV_LIBS}
    PRIVATE ironkit_warnings OpenImageIO::OpenImageIO ${PCL_LIBRARIES})
  target_include_directories(ironkit_io_asan SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} PRIVATE ${PCL_INCLUDE_DIRS})
  file(GLOB _eval_src CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/eval/*.cc)
  add_library(ironkit_eval_asan STATIC ${_eval_src})
  target_include_directories(ironkit_eval_asan PUBLIC ${PROJECT_SOURCE_DIR})
  target_include_directories(ironkit_eval_asan SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(ironkit_eval_asan PUBLIC ironkit_io_asan ironkit_perception ${OpenCV_LIBS}
    PRIVATE ironkit_warnings nlohmann_json::nlohmann_json)
  foreach(_lib ironkit_io_asan ironkit_eval_asan)
    target_compile_options(${_lib} PRIVATE ${_san})
    target_link_options(${_lib} INTERFACE -fsanitize=address,undefined)
  endforeach()
  foreach(_module io eval)
    file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_module}_*_test.cc)
    add_executable(ironkit_${_module}_tests_asan ${_tests})
    target_compile_options(ironkit_${_module}_tests_asan PRIVATE ${_san})
    target_link_libraries(ironkit_${_module}_tests_asan PRIVATE ironkit_warnings GTest::gtest_main
      ironkit_${_module}_asan ironkit_io_asan nlohmann_json::nlohmann_json)
    target_compile_definitions(ironkit_${_module}_tests_asan PRIVATE
      IRONKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      IRONKIT_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
      IRONKIT_BINARY="$<TARGET_FILE:ironkit>")
    add_dependencies(ironkit_${_module}_tests_asan ironkit)
    gtest_discover_tests(ironkit_${_module}_tests_asan TEST_PREFIX "asan." DISCOVERY_TIMEOUT 120
      PROPERTIES LABELS sanitize ENVIRONMENT
        "DISPLAY=;ASAN_OPTIONS=abort_on_error=1:detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
  endforeach()
endif()
