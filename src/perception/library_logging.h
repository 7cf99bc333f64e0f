#pragma once

namespace ironkit {

// PCL prints to stderr on its own ("RANSAC found no model" for an expected "no plane"); the
// toolkit reports through its own statuses instead. verbose = true restores PCL's messages.
void SetPclConsoleVerbose(bool verbose);

}  // namespace ironkit
