// Helpers of the end-to-end tests that run the ironkit binary: run it, and a fixture with a
// fresh temporary folder per test.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace ironkit::testing {

struct RunResult {
  int exit_code = -1;
  bool signaled = false;
  std::string output;  // stdout + stderr
};

// `env`: variable assignments for the run only, e.g. "LD_DEBUG=files".
inline RunResult RunIronkit(const std::string& args, const std::string& env = "") {
  RunResult r;
  const std::string cmd = (env.empty() ? "" : env + " ") + std::string(IRONKIT_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int status = pclose(p);
  r.signaled = WIFSIGNALED(status);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// A fresh folder per test (named after the prefix, the process and the test), removed after.
class TempDirTest : public ::testing::Test {
 protected:
  explicit TempDirTest(const std::string& prefix = "ironkit_cli_") : prefix_(prefix) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           (prefix_ + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string prefix_;
  std::filesystem::path dir_;
};

}  // namespace ironkit::testing
