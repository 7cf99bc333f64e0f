#include "io/read_util.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>

#include "core/check.h"

namespace ironkit::io_internal {

std::string ReadRegularFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec) {
    if (ec == std::errc::no_such_file_or_directory) throw FileError(path, "no such file");
    throw FileError(path, "cannot open file: " + ec.message());
  }
  if (fs::is_directory(st)) throw FileError(path, "is a directory, not a file");
  if (!fs::is_regular_file(st)) throw FileError(path, "not a regular file (device, FIFO or socket)");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw FileError(path, std::string("cannot open file: ") + std::strerror(errno));
  const std::uintmax_t size = fs::file_size(path, ec);
  std::string content;
  if (!ec && size < std::numeric_limits<std::size_t>::max() / 2) content.reserve(static_cast<std::size_t>(size));
  char buf[1 << 16];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) content.append(buf, got);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw FileError(path, "read error");
  if (content.empty()) throw FileError(path, "empty file");
  return content;
}

bool ParseCount(const std::string& text, std::uint64_t max, std::uint64_t* out) {
  if (text.empty() || text.size() > 20) return false;
  std::uint64_t v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
    const auto d = static_cast<std::uint64_t>(c - '0');
    if (v > (std::numeric_limits<std::uint64_t>::max() - d) / 10) return false;
    v = v * 10 + d;
  }
  if (v > max) return false;
  *out = v;
  return true;
}

std::string EscapeForMessage(const std::string& text, std::size_t max_chars) {
  std::string out;
  for (unsigned char c : text) {
    if (out.size() >= max_chars) {
      out += "...";
      break;
    }
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  return out;
}

}  // namespace ironkit::io_internal
