// One function per subcommand: parse its own flags (CLI11), validate, call the library,
// return an exit code (0 ok, 1 error, 2 usage, 3 accuracy gate failed).
#pragma once

namespace ironkit::cli {

int RunPerceive(int argc, char** argv);
int RunEval(int argc, char** argv);
int RunSynth(int argc, char** argv);
int RunRender(int argc, char** argv);
int RunIron(int argc, char** argv);
int RunBench(int argc, char** argv);
int RunDescriptor(int argc, char** argv);
int RunLabel(int argc, char** argv);
int RunDataset(int argc, char** argv);
int RunFuse(int argc, char** argv);

}  // namespace ironkit::cli
