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
    PROPERTIES ENVIRONMENT "DISPLAY=")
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
