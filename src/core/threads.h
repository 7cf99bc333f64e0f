// Thread-count policy shared by all parallel stages: 0 means "all cores".
#pragma once

namespace ironkit {

int ResolveThreads(int requested);  // -> >= 1
void SetDefaultThreads(int threads);  // what 0 resolves to (CLI --threads)
int DefaultThreads();

}  // namespace ironkit
