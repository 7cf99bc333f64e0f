// Making arbitrary bytes (file names, header lines) safe to print on one line or to put in JSON.
#pragma once

#include <string>

namespace ironkit {

// `text` with every byte that is not part of valid UTF-8 written as the four characters \xHH;
// with `one_line`, control characters (newline, tab, NUL, ...) are escaped the same way.
// Valid UTF-8 passes unchanged, so the result is always valid UTF-8.
std::string EscapeInvalidUtf8(const std::string& text, bool one_line = false);

}  // namespace ironkit
