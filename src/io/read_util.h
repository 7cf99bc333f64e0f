// Helpers shared by the scan readers (internal to src/io): reading a whole regular file with
// clear errors, strict integer parsing of header fields, and escaping bytes for messages.
#pragma once

#include <cstdint>
#include <string>

#include "core/scan.h"

namespace ironkit::io_internal {

// Readers drop vertices with a coordinate beyond this (metres) as well as NaN/inf ones, and
// count them in Scan::dropped_nonfinite: no scanner of a room reports them, and a 1e38
// outlier would size spatial grids from its extent.
constexpr float kMaxAbsCoordinate = 1e6f;
inline bool IsUsablePoint(const Vec3f& p) { return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxAbsCoordinate; }

// The whole file. @throws FileError: missing, a directory, not a regular file (device, FIFO,
// symlink loop), unreadable, or empty.
std::string ReadRegularFile(const std::string& path);

// Strict decimal parse of an unsigned count: digits only (no sign, exponent, trailing junk),
// no wrap-around. Returns false when `text` is not such a number or exceeds `max`.
bool ParseCount(const std::string& text, std::uint64_t max, std::uint64_t* out);

// `text` with bytes that are not printable ASCII written as \xHH, cut to `max_chars` (with
// "..." appended) so a header line quoted in an error stays one readable line.
std::string EscapeForMessage(const std::string& text, std::size_t max_chars = 80);

}  // namespace ironkit::io_internal
