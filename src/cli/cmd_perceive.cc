// Placeholder until its module lands; replaced by the module owner.
#include <cstdio>

#include "cli/commands.h"

namespace ironkit::cli {
int RunPerceive(int, char**) {
  std::fprintf(stderr, "ironkit perceive: not implemented yet\n");
  return 2;
}
}  // namespace ironkit::cli
