// PCD reader (ascii, binary, binary_compressed), written here instead of going through
// pcl::PCDReader: PCL's header parser crashes on short or foreign files and trusts the header's
// sizes (gigabytes allocated for a lying WIDTH). Every size is checked against the bytes in
// the file before anything is allocated. Fields are taken by name, so extra fields (label,
// scalar_*) survive with their values, in any FIELDS order.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "core/check.h"
#include "io/read_util.h"
#include "io/scan_io.h"

namespace ironkit {
namespace {

using io_internal::EscapeForMessage;

struct Field {
  std::string name;
  char type = 'F';      // F, I, U
  int size = 4;         // bytes of one value
  std::size_t count = 1;
  std::size_t offset = 0;  // within a point (AoS)
};

double ReadValue(const Field& f, const unsigned char* p) {
  switch (f.type) {
    case 'F':
      if (f.size == 4) { float v; std::memcpy(&v, p, 4); return v; }
      { double v; std::memcpy(&v, p, 8); return v; }
    case 'I':
      if (f.size == 1) { std::int8_t v; std::memcpy(&v, p, 1); return v; }
      if (f.size == 2) { std::int16_t v; std::memcpy(&v, p, 2); return v; }
      { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    default:
      if (f.size == 1) { std::uint8_t v; std::memcpy(&v, p, 1); return v; }
      if (f.size == 2) { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
      { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
  }
}

// Writes ascii value `v` (already parsed) in the field's binary representation.
bool StoreValue(const Field& f, const std::string& token, unsigned char* p) {
  char* stop = nullptr;
  if (f.type == 'F') {
    const double v = std::strtod(token.c_str(), &stop);
    if (stop == token.c_str() || *stop != '\0') return false;
    if (f.size == 4) { const auto x = static_cast<float>(v); std::memcpy(p, &x, 4); }
    else std::memcpy(p, &v, 8);
    return true;
  }
  // Integers: whole numbers in the type's range (PCL writes packed rgb of TYPE U as an integer).
  errno = 0;
  const long long v = std::strtoll(token.c_str(), &stop, 10);
  if (stop == token.c_str() || *stop != '\0' || errno == ERANGE) return false;
  const int bits = 8 * f.size;
  const long long lo = f.type == 'I' ? -(1LL << (bits - 1)) : 0;
  const long long hi = f.type == 'I' ? (1LL << (bits - 1)) - 1 : (1LL << bits) - 1;
  if (v < lo || v > hi) return false;
  if (f.size == 1) { const auto x = static_cast<std::uint8_t>(v); std::memcpy(p, &x, 1); }
  else if (f.size == 2) { const auto x = static_cast<std::uint16_t>(v); std::memcpy(p, &x, 2); }
  else { const auto x = static_cast<std::uint32_t>(v); std::memcpy(p, &x, 4); }
  return true;
}

// LZF decompression (the format of PCL's binary_compressed), bounds-checked on both sides.
// Returns the number of bytes decoded, or 0 when the stream is malformed or does not fit in
// out_len. With out == nullptr nothing is written: a dry run over the same checks (every back
// reference within what is decoded so far), so a header's uncompressed size can be confirmed
// before that many bytes are allocated.
std::size_t LzfDecompress(const unsigned char* in, std::size_t in_len, unsigned char* out, std::size_t out_len) {
  const unsigned char* ip = in;
  const unsigned char* const in_end = in + in_len;
  std::size_t done = 0;  // bytes decoded
  while (ip < in_end) {
    std::size_t ctrl = *ip++;
    if (ctrl < 32) {  // literal run of ctrl + 1 bytes
      const std::size_t len = ctrl + 1;
      if (static_cast<std::size_t>(in_end - ip) < len || out_len - done < len) return 0;
      if (out) std::memcpy(out + done, ip, len);
      done += len;
      ip += len;
    } else {  // back reference
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_end) return 0;
        len += *ip++;
      }
      if (ip >= in_end) return 0;
      const std::size_t back = ((ctrl & 0x1f) << 8) + *ip++ + 1;
      len += 2;
      if (back > done || out_len - done < len) return 0;
      if (out)
        for (std::size_t k = 0; k < len; ++k) out[done + k] = out[done - back + k];  // may overlap
      done += len;
    }
  }
  return done;
}

std::vector<std::string> Tokens(const std::string& line) {
  std::istringstream ls(line);
  std::vector<std::string> t;
  for (std::string w; ls >> w;) t.push_back(w);
  return t;
}

}  // namespace

Scan ReadPcd(const std::string& path) {
  const std::string content = io_internal::ReadRegularFile(path);
  // ---- header
  std::vector<std::string> names, sizes, types, counts;
  std::uint64_t width = 0, height = 0, points = 0;
  bool have_width = false, have_height = false, have_points = false;
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  // PCL's default origin without VIEWPOINT
  std::string data;
  std::size_t pos = 0;
  int line_no = 0;
  const auto bad = [&](const std::string& line, const std::string& why) {
    return FileError(path, "PCD header line " + std::to_string(line_no) + " '" + EscapeForMessage(line) + "': " + why);
  };
  constexpr std::uint64_t kMaxCount = std::numeric_limits<std::uint32_t>::max();
  while (data.empty()) {
    const std::size_t eol = content.find('\n', pos);
    if (eol == std::string::npos || line_no > 1000)
      throw FileError(path, line_no == 0 && content.compare(0, 1, "#") != 0 && content.compare(0, 7, "VERSION") != 0
                                ? "not a PCD file (no PCD header)"
                                : "not a PCD file or truncated header (no DATA line)");
    std::string line = content.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> t = Tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string& key = t[0];
    const std::vector<std::string> rest(t.begin() + 1, t.end());
    const auto count_value = [&](std::uint64_t* out) {
      std::uint64_t v = 0;
      if (rest.size() != 1 || !io_internal::ParseCount(rest[0], kMaxCount, &v))
        throw bad(line, "expected one whole number below 2^32");
      *out = v;
    };
    if (key == "VERSION") {
    } else if (key == "FIELDS" || key == "COLUMNS") {
      names = rest;
    } else if (key == "SIZE") {
      sizes = rest;
    } else if (key == "TYPE") {
      types = rest;
    } else if (key == "COUNT") {
      counts = rest;
    } else if (key == "WIDTH") {
      count_value(&width);
      have_width = true;
    } else if (key == "HEIGHT") {
      count_value(&height);
      have_height = true;
    } else if (key == "POINTS") {
      count_value(&points);
      have_points = true;
    } else if (key == "VIEWPOINT") {
      // tx ty tz qw qx qy qz: the sensor position is the translation.
      char* stop = nullptr;
      for (int k = 0; k < 3 && k < static_cast<int>(rest.size()); ++k) {
        const float v = std::strtof(rest[k].c_str(), &stop);
        if (*stop != '\0' || !std::isfinite(v)) throw bad(line, "VIEWPOINT expects 7 finite numbers");
        viewpoint[k] = v;
      }
      if (rest.size() != 7) throw bad(line, "VIEWPOINT expects 7 finite numbers");
    } else if (key == "DATA") {
      if (rest.size() != 1 || (rest[0] != "ascii" && rest[0] != "binary" && rest[0] != "binary_compressed"))
        throw bad(line, "DATA must be ascii, binary or binary_compressed");
      data = rest[0];
    } else {
      throw bad(line, line_no == 1 ? "not a PCD file" : "unknown PCD header keyword");
    }
  }
  if (names.empty()) throw FileError(path, "PCD header has no FIELDS");
  if (sizes.size() != names.size() || types.size() != names.size())
    throw FileError(path, "PCD header has " + std::to_string(names.size()) + " FIELDS but " + std::to_string(sizes.size()) +
                              " SIZE and " + std::to_string(types.size()) + " TYPE entries");
  if (!counts.empty() && counts.size() != names.size())
    throw FileError(path, "PCD header has " + std::to_string(names.size()) + " FIELDS but " + std::to_string(counts.size()) +
                              " COUNT entries");
  if (!have_width) throw FileError(path, "PCD header has no WIDTH");
  if (!have_height) height = 1;
  const std::uint64_t n64 = width * height;  // both < 2^32: no overflow in 64 bits
  if (n64 == 0) throw FileError(path, "empty cloud: 0 points (WIDTH x HEIGHT)");
  if (n64 > kMaxCount)
    throw FileError(path, "WIDTH x HEIGHT = " + std::to_string(n64) + " points is more than 2^32 - 1");
  if (have_points && points != n64)
    throw FileError(path, "POINTS " + std::to_string(points) + " disagrees with WIDTH x HEIGHT = " + std::to_string(n64));
  std::vector<Field> fields(names.size());
  std::size_t step = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    Field& f = fields[i];
    f.name = names[i];
    std::uint64_t size = 0, count = 1;
    if (!io_internal::ParseCount(sizes[i], 8, &size)) throw FileError(path, "field '" + EscapeForMessage(f.name) + "' has SIZE '" + EscapeForMessage(sizes[i]) + "'");
    if (!counts.empty() && (!io_internal::ParseCount(counts[i], 1 << 20, &count) || count == 0))
      throw FileError(path, "field '" + EscapeForMessage(f.name) + "' has COUNT '" + EscapeForMessage(counts[i]) + "' (must be 1 to 2^20)");
    f.size = static_cast<int>(size);
    f.count = static_cast<std::size_t>(count);
    f.type = types[i].size() == 1 ? types[i][0] : '?';
    const bool ok = (f.type == 'F' && (f.size == 4 || f.size == 8)) ||
                    ((f.type == 'I' || f.type == 'U') && (f.size == 1 || f.size == 2 || f.size == 4));
    if (!ok)
      throw FileError(path, "field '" + EscapeForMessage(f.name) + "' has TYPE '" + EscapeForMessage(types[i]) + "' with SIZE " +
                                sizes[i] + " (supported: F 4/8, I or U 1/2/4)");
    for (std::size_t j = 0; j < i; ++j)
      if (fields[j].name == f.name && f.name != "_") throw FileError(path, "field '" + EscapeForMessage(f.name) + "' appears twice in FIELDS");
    f.offset = step;
    step += f.count * static_cast<std::size_t>(f.size);
    if (step > (1u << 24)) throw FileError(path, "a point of more than 16 MB (SIZE x COUNT)");
  }
  const auto n = static_cast<std::size_t>(n64);
  const std::size_t left = content.size() - pos;
  const auto* body = reinterpret_cast<const unsigned char*>(content.data()) + pos;

  // ---- body into an AoS buffer of n * step bytes
  std::vector<unsigned char> owned;
  const unsigned char* aos = nullptr;
  if (data == "binary") {
    if (left / step < n)
      throw FileError(path, "truncated PCD: " + std::to_string(n) + " points of " + std::to_string(step) +
                                " bytes need " + std::to_string(n * step) + " bytes, the file has " + std::to_string(left));
    if (left != n * step)
      throw FileError(path, std::to_string(left - n * step) + " bytes of trailing data after " + std::to_string(n) +
                                " points (WIDTH x HEIGHT disagrees with the data)");
    aos = body;
  } else if (data == "binary_compressed") {
    if (left < 8) throw FileError(path, "truncated PCD: no compressed-size words after DATA");
    std::uint32_t csize, usize;
    std::memcpy(&csize, body, 4);
    std::memcpy(&usize, body + 4, 4);
    if (usize != n * step)
      throw FileError(path, "binary_compressed uncompressed size " + std::to_string(usize) + " disagrees with WIDTH x HEIGHT x point size = " +
                                std::to_string(n * step));
    if (csize == 0 || csize > left - 8)
      throw FileError(path, "truncated or malformed PCD: compressed size " + std::to_string(csize) + ", " +
                                std::to_string(left - 8) + " bytes follow");
    // Decode once without writing, so a lying uncompressed size allocates nothing.
    const auto corrupt = [&] {
      return FileError(path, "corrupt binary_compressed data (LZF stream does not decompress to " +
                                 std::to_string(usize) + " bytes)");
    };
    if (LzfDecompress(body + 8, csize, nullptr, usize) != usize) throw corrupt();
    // PCL pads the file with zero bytes after the payload; anything else there is data the
    // header does not account for (a wrong compressed size, or two files run together).
    const unsigned char* const tail = body + 8 + csize;
    const std::size_t tail_size = left - 8 - csize;
    if (std::any_of(tail, tail + tail_size, [](unsigned char b) { return b != 0; }))
      throw FileError(path, "data after the compressed payload: " + std::to_string(tail_size) +
                                " bytes follow its " + std::to_string(csize) + " bytes and not all are zero padding");
    std::vector<unsigned char> soa(usize);
    if (LzfDecompress(body + 8, csize, soa.data(), soa.size()) != usize) throw corrupt();
    // Field-major (each field's values for all points, in FIELDS order) -> point-major.
    owned.resize(n * step);
    std::size_t src = 0;
    for (const Field& f : fields) {
      const std::size_t fs = f.count * static_cast<std::size_t>(f.size);
      for (std::size_t i = 0; i < n; ++i, src += fs) std::memcpy(&owned[i * step + f.offset], &soa[src], fs);
    }
    aos = owned.data();
  } else {  // ascii: one point per line
    std::size_t values_per_point = 0;
    for (const Field& f : fields) values_per_point += f.count;
    if (left / 2 / values_per_point < n)
      throw FileError(path, "truncated PCD: " + std::to_string(n) + " points of " + std::to_string(values_per_point) +
                                " values cannot fit in the " + std::to_string(left) + " bytes left");
    owned.assign(n * step, 0);
    const char* p = content.data() + pos;
    const char* const end = content.data() + content.size();
    std::size_t row = 0;
    int line = line_no;
    std::vector<std::string> tok;
    while (p < end) {
      const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      if (!eol) eol = end;
      ++line;
      std::string text(p, eol);
      p = eol < end ? eol + 1 : end;
      tok = Tokens(text);
      if (tok.empty()) continue;
      if (row >= n)
        throw FileError(path, "trailing data at line " + std::to_string(line) + ": more than the header's " + std::to_string(n) + " points");
      if (tok.size() != values_per_point)
        throw FileError(path, "point " + std::to_string(row) + " (line " + std::to_string(line) + ") has " + std::to_string(tok.size()) +
                                  " values, expected " + std::to_string(values_per_point) + (p >= end ? " (truncated?)" : ""));
      std::size_t k = 0;
      for (const Field& f : fields)
        for (std::size_t c = 0; c < f.count; ++c, ++k)
          if (!StoreValue(f, tok[k], &owned[row * step + f.offset + c * static_cast<std::size_t>(f.size)]))
            throw FileError(path, "malformed value '" + EscapeForMessage(tok[k], 40) + "' for field '" + EscapeForMessage(f.name) +
                                      "' at line " + std::to_string(line));
      ++row;
    }
    if (row != n)
      throw FileError(path, "truncated PCD: " + std::to_string(row) + " of the header's " + std::to_string(n) + " points");
    aos = owned.data();
  }

  // ---- fields by name
  const auto find = [&](const char* name) -> const Field* {
    for (const Field& f : fields)
      if (f.name == name) return &f;
    return nullptr;
  };
  const Field *fx = find("x"), *fy = find("y"), *fz = find("z");
  if (!fx || !fy || !fz) throw FileError(path, "PCD lacks x, y or z field");
  const Field* frgb = find("rgb");
  if (!frgb) frgb = find("rgba");
  if (frgb && frgb->size != 4) frgb = nullptr;
  const Field *fnx = find("normal_x"), *fny = find("normal_y"), *fnz = find("normal_z");
  const bool has_n = fnx && fny && fnz;

  Scan scan;
  scan.source = path;
  scan.input_vertex_count = n;
  scan.sensor_origin = viewpoint;  // VIEWPOINT tx ty tz (0 0 0 when absent, as PCL reads it)
  std::vector<const Field*> extra;
  std::vector<std::vector<double>*> extra_out;
  for (const Field& f : fields) {
    if (&f == fx || &f == fy || &f == fz || &f == frgb || &f == fnx || &f == fny || &f == fnz) continue;
    if (f.name == "_" || f.count != 1) continue;  // padding, or multi-value (histogram) fields
    extra.push_back(&f);
    auto& v = scan.vertex_properties[f.name];
    v.assign(n, 0.0);
    extra_out.push_back(&v);
  }
  scan.points.reserve(n);
  scan.input_index.reserve(n);
  if (frgb) scan.colors.reserve(n);
  if (has_n) scan.normals.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char* p = aos + i * step;
    for (std::size_t e = 0; e < extra.size(); ++e) (*extra_out[e])[i] = ReadValue(*extra[e], p + extra[e]->offset);
    const Vec3f pt(static_cast<float>(ReadValue(*fx, p + fx->offset)), static_cast<float>(ReadValue(*fy, p + fy->offset)),
                   static_cast<float>(ReadValue(*fz, p + fz->offset)));
    if (!io_internal::IsUsablePoint(pt)) {
      ++scan.dropped_nonfinite;
      continue;
    }
    scan.points.push_back(pt);
    scan.input_index.push_back(static_cast<std::uint32_t>(i));
    if (frgb) {
      std::uint32_t packed;
      std::memcpy(&packed, p + frgb->offset, 4);
      scan.colors.push_back({static_cast<std::uint8_t>((packed >> 16) & 0xff), static_cast<std::uint8_t>((packed >> 8) & 0xff),
                             static_cast<std::uint8_t>(packed & 0xff)});
    }
    if (has_n)
      scan.normals.emplace_back(static_cast<float>(ReadValue(*fnx, p + fnx->offset)),
                                static_cast<float>(ReadValue(*fny, p + fny->offset)),
                                static_cast<float>(ReadValue(*fnz, p + fnz->offset)));
  }
  if (scan.points.empty())
    throw FileError(path, "no finite point: all " + std::to_string(n) + " points are NaN/inf or beyond 1e6 m");
  return scan;
}

}  // namespace ironkit
