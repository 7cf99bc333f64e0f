// Tests write only under the build tree (issue 24 item 6): the temporary folder a test sees
// (tests/test_tmpdir.cc) lies inside the build tree, so files a test makes with
// temp_directory_path() (e.g. eval_floors_test's ironkit_floors_*.json) never land in /tmp.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <string>

namespace {

TEST(TestTmpdir, TemporaryFilesGoUnderTheBuildTree) {
  namespace fs = std::filesystem;
  const fs::path tmp = fs::weakly_canonical(fs::temp_directory_path());
  const fs::path build = fs::weakly_canonical(IRONKIT_BUILD_TREE);
  const auto [b, t] = std::mismatch(build.begin(), build.end(), tmp.begin(), tmp.end());
  EXPECT_TRUE(b == build.end()) << "temp_directory_path() is " << tmp << ", outside the build tree " << build;
  const char* env = ::getenv("TMPDIR");  // inherited by the ironkit processes the tests start
  ASSERT_NE(env, nullptr);
  EXPECT_EQ(fs::weakly_canonical(env), tmp);
}

}  // namespace
