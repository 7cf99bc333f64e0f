include(GoogleTest)
# One test binary per module: tests/<module>_*_test.cc -> ironkit_<module>_tests, so one
# module's broken test never blocks another's. Modules add their libraries below.
set(IRONKIT_TEST_DATA_DIR ${PROJECT_SOURCE_DIR})
# Tests write only under the build tree (issue 24 item 6): every test gets TMPDIR=
# build/tests/tmp/<name> (test binaries set it themselves before main, test_tmpdir.cc; scripts
# get it from ctest), so temp_directory_path(), mktemp, Python's tempfile and the ironkit
# processes they start write there.
set(IRONKIT_TEST_TMP_ROOT ${CMAKE_CURRENT_BINARY_DIR}/tmp)
function(ironkit_test_tmpdir target)  # TMPDIR of a test binary: IRONKIT_TEST_TMP_ROOT/<target>
  target_sources(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests/test_tmpdir.cc)
  target_compile_definitions(${target} PRIVATE IRONKIT_TEST_TMP_DIR="${IRONKIT_TEST_TMP_ROOT}/${target}"
    IRONKIT_BUILD_TREE="${CMAKE_BINARY_DIR}")
endfunction()
function(ironkit_script_tmpdir test)  # TMPDIR of a ctest script: IRONKIT_TEST_TMP_ROOT/<test>
  file(MAKE_DIRECTORY ${IRONKIT_TEST_TMP_ROOT}/${test})
  set_property(TEST ${test} APPEND PROPERTY ENVIRONMENT "TMPDIR=${IRONKIT_TEST_TMP_ROOT}/${test}")
endfunction()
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
  ironkit_test_tmpdir(ironkit_${module}_tests)
  add_dependencies(ironkit_${module}_tests ironkit)
  gtest_discover_tests(ironkit_${module}_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "DISPLAY=" LABELS ${module})
endfunction()

ironkit_module_tests(core ironkit_core)
# OpenImageIO: the image-writer test compares our PNG/TIFF files with OpenImageIO's.
ironkit_module_tests(io ironkit_io OpenImageIO::OpenImageIO)
ironkit_module_tests(perception ironkit_perception ironkit_io opencv_ximgproc)
if(TARGET ironkit_synth)
  target_link_libraries(ironkit_perception_tests PRIVATE ironkit_synth)  # generated scenes (garment_segmenter test)
endif()
ironkit_module_tests(cli ironkit_io nlohmann_json::nlohmann_json)
if(TARGET ironkit_synth)
  ironkit_module_tests(synth ironkit_synth ironkit_io)
endif()
if(TARGET ironkit_synth)
  ironkit_module_tests(fusion ironkit_fusion ironkit_synth ironkit_io)
  if(TARGET ironkit_fusion_tests)
    target_compile_definitions(ironkit_fusion_tests PRIVATE IRONKIT_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/fusion_tests")
  endif()
endif()
if(TARGET ironkit_eval)
  ironkit_module_tests(eval ironkit_eval ironkit_io)
endif()
if(TARGET ironkit_control)
  ironkit_module_tests(control ironkit_control)
endif()
if(TARGET ironkit_closed_loop)
  ironkit_module_tests(closed_loop ironkit_closed_loop)
endif()
if(TARGET ironkit_render)
  ironkit_module_tests(render ironkit_render ironkit_io)
endif()

# Layers that hold (issue 24 item 4): no library links one of its own layer or above
# (the order: cmake/layers.cmake; the link graph: build/layer_links.cmake, written at configure).
add_test(NAME layers COMMAND ${CMAKE_COMMAND} -DLAYERS=${PROJECT_SOURCE_DIR}/cmake/layers.cmake
  -DLINKS=${CMAKE_BINARY_DIR}/layer_links.cmake -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(layers PROPERTIES LABELS architecture)

# `ironkit eval --slurm` on a throw-away one-node Slurm cluster (slurm-wlm + munge, started and
# stopped by the script in a scratch folder); skipped (exit 77) without the binaries or root.
add_test(NAME slurm_eval COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_eval_test.sh $<TARGET_FILE:ironkit>)
set_tests_properties(slurm_eval PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 900 RUN_SERIAL TRUE)
ironkit_script_tmpdir(slurm_eval)

# The labelling page in a real browser: Debian's headless chromium driven by puppeteer-core
# (tests/browser, installed with `npm ci` by scripts/install-deps.sh). Skipped without chromium.
add_test(NAME browser_label_page
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/browser/label_page_test.sh $<TARGET_FILE:ironkit>
    ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/browser_label_page)
set_tests_properties(browser_label_page PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 300)
ironkit_script_tmpdir(browser_label_page)

# The real development set (datasets/real-dev: real frames in ../shared, blind hand labels in the
# project) scored with every detector; skipped (77) when ../shared/data/real is absent.
add_test(NAME eval_real_dev
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/real_dev_test.sh $<TARGET_FILE:ironkit>
    ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/eval_real_dev)
set_tests_properties(eval_real_dev PROPERTIES LABELS real SKIP_RETURN_CODE 77 TIMEOUT 1800)
ironkit_script_tmpdir(eval_real_dev)

# The README walkthrough (frames -> label -> import -> check -> eval) on generated frames.
if(TARGET ironkit_synth)
  add_executable(write_frames tools/write_frames.cc)
  target_link_libraries(write_frames PRIVATE ironkit_warnings ironkit_synth ironkit_io)
  add_test(NAME walkthrough
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/walkthrough_test.sh $<TARGET_FILE:ironkit>
      $<TARGET_FILE:write_frames> ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/walkthrough)
  set_tests_properties(walkthrough PROPERTIES TIMEOUT 600)
  ironkit_script_tmpdir(walkthrough)
  # The README's fuse walkthrough (synth --sequence -> fuse -> perceive -> label -> eval).
  add_test(NAME fuse_walkthrough
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/fuse_walkthrough_test.sh $<TARGET_FILE:ironkit>
      ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/fuse_walkthrough)
  set_tests_properties(fuse_walkthrough PROPERTIES TIMEOUT 1200)
  ironkit_script_tmpdir(fuse_walkthrough)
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
  ironkit_script_tmpdir(robustness_corpus)
endif()

# Sanitizer run of the reader and evaluation tests (issue 13; scripts/sanitize.sh turns it on):
# io and eval compiled a second time with ASan + UBSan into *_asan libraries and test binaries
# in this same build directory, linked against the ordinary core/perception libraries, so a
# sanitizer build costs ~25 extra steps instead of a second full build. The copies take their
# sources, include directories, definitions and link libraries from ironkit_io / ironkit_eval
# themselves, so they follow those libraries' CMakeLists (the image module stays the ordinary
# one, opened at run time). Tests appear as asan.<Suite>.<Test> with the label `sanitize`.
option(IRONKIT_SANITIZE_TESTS "build asan.* copies of the io and eval tests (ASan + UBSan)" OFF)
if(IRONKIT_SANITIZE_TESTS AND TARGET ironkit_eval)
  set(_san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  foreach(_lib io eval)
    set(_orig ironkit_${_lib})
    get_target_property(_dir ${_orig} SOURCE_DIR)
    get_target_property(_sources ${_orig} SOURCES)
    set(_abs)
    foreach(_s IN LISTS _sources)
      if(NOT IS_ABSOLUTE "${_s}")
        set(_s "${_dir}/${_s}")
      endif()
      list(APPEND _abs "${_s}")
    endforeach()
    add_library(${_orig}_asan STATIC ${_abs})
    foreach(_prop INCLUDE_DIRECTORIES COMPILE_DEFINITIONS COMPILE_OPTIONS INTERFACE_INCLUDE_DIRECTORIES
                  INTERFACE_SYSTEM_INCLUDE_DIRECTORIES INTERFACE_COMPILE_DEFINITIONS)
      get_target_property(_v ${_orig} ${_prop})
      if(_v)
        set_property(TARGET ${_orig}_asan PROPERTY ${_prop} "${_v}")
      endif()
    endforeach()
    # Link what the original links (private ones as well: a static library passes them on),
    # with the sanitized io in place of the ordinary one.
    get_target_property(_links ${_orig} LINK_LIBRARIES)
    list(TRANSFORM _links REPLACE "^ironkit_io$" "ironkit_io_asan")
    target_link_libraries(${_orig}_asan PUBLIC ${_links})
    get_target_property(_deps ${_orig} MANUALLY_ADDED_DEPENDENCIES)
    if(_deps)
      add_dependencies(${_orig}_asan ${_deps})
    endif()
    target_compile_options(${_orig}_asan PRIVATE ${_san})
    target_link_options(${_orig}_asan INTERFACE -fsanitize=address,undefined)
  endforeach()
  foreach(_module io eval)
    file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_module}_*_test.cc)
    add_executable(ironkit_${_module}_tests_asan ${_tests})
    ironkit_test_tmpdir(ironkit_${_module}_tests_asan)
    target_compile_options(ironkit_${_module}_tests_asan PRIVATE ${_san})
    target_link_libraries(ironkit_${_module}_tests_asan PRIVATE ironkit_warnings GTest::gtest_main
      ironkit_${_module}_asan ironkit_io_asan nlohmann_json::nlohmann_json)
    if(_module STREQUAL "io")  # as the ordinary io tests: the image-writer test reads back with OpenImageIO
      target_link_libraries(ironkit_io_tests_asan PRIVATE OpenImageIO::OpenImageIO)
    endif()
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
