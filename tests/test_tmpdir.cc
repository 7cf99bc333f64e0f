// Tests write only under the build tree (issue 24 item 6). Linked into every test binary
// (tests/CMakeLists.txt): before main, TMPDIR is set to that binary's own folder of the build
// tree, so std::filesystem::temp_directory_path(), mkstemp and tempfile users, and every ironkit
// process a test starts (it inherits the environment) write there, never in /tmp.
#include <stdlib.h>

#include <filesystem>
#include <system_error>

namespace {
const bool kTestTmpdirSet = [] {
  std::error_code ec;
  std::filesystem::create_directories(IRONKIT_TEST_TMP_DIR, ec);
  ::setenv("TMPDIR", IRONKIT_TEST_TMP_DIR, 1);
  return true;
}();
}  // namespace
