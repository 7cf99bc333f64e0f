// Placeholder until its module lands; replaced by the module owner.
#include <cstdio>

#include "cli/commands.h"

namespace ironkit::cli {
int RunEval(int, char**) {
  std::fprintf(stderr, "ironkit eval: not implemented yet\n");
  return 2;
}
}  // namespace ironkit::cli
