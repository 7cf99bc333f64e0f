// ironkit: one binary, one dispatcher. Each subcommand lives in cmd_<name>.cc.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "cli/commands.h"
#include "core/check.h"
#include "core/text.h"
#include "perception/library_logging.h"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
};

const Command kCommands[] = {
    {"perceive", ironkit::cli::RunPerceive, "run the paper's perception on a scan -> ironing path"},
    {"eval", ironkit::cli::RunEval, "evaluate detectors on labelled datasets (JSI, times, report)"},
    {"synth", ironkit::cli::RunSynth, "make simulated KinectFusion scans with exact ground truth"},
    {"render", ironkit::cli::RunRender, "render figures off-screen (no display needed)"},
    {"iron", ironkit::cli::RunIron, "force-controlled ironing against a mock or recorded arm"},
    {"bench", ironkit::cli::RunBench, "time normals + descriptors against the PCL way"},
    {"descriptor", ironkit::cli::RunDescriptor, "write a per-vertex descriptor as raw float32"},
    {"label", ironkit::cli::RunLabel, "write a labelling page for a scan; import a saved mask"},
    {"dataset", ironkit::cli::RunDataset, "check a dataset folder; write a dataset.json skeleton"},
    {"fuse", ironkit::cli::RunFuse, "fuse an RGB-D sequence into a coloured mesh (KinectFusion, CPU)"},
};

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "ironkit: headless toolkit for robotic-ironing research\n"
               "(Estevez et al., IROS 2017: WiLD wrinkle perception and force-controlled ironing)\n\n"
               "Usage: ironkit <command> [options]   (ironkit <command> --help for details)\n\n"
               "Commands:\n");
  for (const Command& c : kCommands) std::fprintf(out, "  %-11s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    PrintUsage(stdout);
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("ironkit 0.1.0\n");
    return 0;
  }
  ironkit::SetPclConsoleVerbose(std::getenv("IRONKIT_PCL_VERBOSE") != nullptr);
  for (const Command& c : kCommands) {
    if (std::strcmp(argv[1], c.name) != 0) continue;
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const std::exception& e) {
      // One line, valid UTF-8: bytes from file names or headers are shown as \xHH.
      std::fprintf(stderr, "ironkit %s: error: %s\n", c.name, ironkit::EscapeInvalidUtf8(e.what(), true).c_str());
      return 1;
    }
  }
  std::fprintf(stderr, "ironkit: unknown command '%s'\n\n", argv[1]);
  PrintUsage(stderr);
  return 2;
}
