// Placeholder until its module lands; replaced by the module owner.
#include <cstdio>

#include "cli/commands.h"

namespace ironkit::cli {
int RunDescriptor(int, char**) {
  std::fprintf(stderr, "ironkit descriptor: not implemented yet\n");
  return 2;
}
}  // namespace ironkit::cli
