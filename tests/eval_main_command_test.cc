// The main command is one command (issue 12 item 3): scripts/setup.sh main runs what
// datasets/README.md documents, the committed reference report records that same command,
// and the CI floors were measured with it.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

std::string Read(const std::string& rel) {
  std::ifstream in(std::string(IRONKIT_SOURCE_DIR) + "/" + rel);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Trim(std::string s) {
  s.erase(0, s.find_first_not_of(" \t"));
  s.erase(s.find_last_not_of(" \t\r") + 1);
  return s;
}

TEST(MainCommand, SetupReadmeReportAndFloorsAgree) {
  // scripts/setup.sh: the `ironkit eval` line, binary path dropped.
  std::string setup;
  {
    std::stringstream ss(Read("scripts/setup.sh"));
    for (std::string line; std::getline(ss, line);)
      if (line.find("src/cli/ironkit eval ") != std::string::npos)
        setup = "ironkit" + Trim(line).substr(Trim(line).find(" eval "));
  }
  ASSERT_FALSE(setup.empty());
  // datasets/README.md: the indented line after "Main command".
  std::string readme;
  {
    std::stringstream ss(Read("datasets/README.md"));
    bool after = false;
    for (std::string line; std::getline(ss, line);) {
      if (line.rfind("Main command", 0) == 0) after = true;
      else if (after && line.rfind("    ironkit eval ", 0) == 0) {
        readme = Trim(line);
        break;
      }
    }
  }
  EXPECT_EQ(readme, setup);
  const std::string report = Read("reports/paper10/results.json");
  if (report.empty()) GTEST_SKIP() << "no committed reference report";
  EXPECT_EQ(nlohmann::json::parse(report)["command"].get<std::string>(), setup)
      << "regenerate reports/paper10 with the main command (scripts/setup.sh main)";
  EXPECT_EQ(nlohmann::json::parse(Read("eval/floors/paper10.json"))["command"].get<std::string>(), setup);
}

}  // namespace
