// One logging facade. Progress lines go to stderr only when it is a terminal (or forced).
#pragma once

#include <string>

namespace ironkit::log {

enum class Level { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3, kQuiet = 4 };

void SetLevel(Level level);
Level GetLevel();
void Debug(const std::string& msg);
void Info(const std::string& msg);
void Warning(const std::string& msg);
void Error(const std::string& msg);
// A progress line ("[perceive] normals ... 0.41 s"), shown when stderr is a terminal or
// progress is forced on; never mixed into stdout.
void Progress(const std::string& msg);
void SetProgress(bool on);
bool ProgressEnabled();

}  // namespace ironkit::log
