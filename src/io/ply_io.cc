// PLY reader/writer. Written here rather than using pcl::PLYReader because the evaluation
// needs arbitrary vertex properties by name and type (PCL's typed loaders read a uchar `label`
// into PointXYZRGBL as zeros, and drop `scalar_*` fields), and truncated files must be a
// clear error instead of a partially filled cloud.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "core/check.h"
#include "io/read_util.h"
#include "io/scan_io.h"

namespace ironkit {
namespace {

enum class Scalar { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

bool ParseScalar(const std::string& name, Scalar* out) {
  static const std::pair<const char*, Scalar> kNames[] = {
      {"char", Scalar::kInt8},     {"int8", Scalar::kInt8},     {"uchar", Scalar::kUInt8},
      {"uint8", Scalar::kUInt8},   {"short", Scalar::kInt16},   {"int16", Scalar::kInt16},
      {"ushort", Scalar::kUInt16}, {"uint16", Scalar::kUInt16}, {"int", Scalar::kInt32},
      {"int32", Scalar::kInt32},   {"uint", Scalar::kUInt32},   {"uint32", Scalar::kUInt32},
      {"float", Scalar::kFloat32}, {"float32", Scalar::kFloat32}, {"double", Scalar::kFloat64},
      {"float64", Scalar::kFloat64}};
  for (const auto& [n, s] : kNames) {
    if (name == n) {
      *out = s;
      return true;
    }
  }
  return false;
}

int SizeOf(Scalar s) {
  switch (s) {
    case Scalar::kInt8:
    case Scalar::kUInt8: return 1;
    case Scalar::kInt16:
    case Scalar::kUInt16: return 2;
    case Scalar::kInt32:
    case Scalar::kUInt32:
    case Scalar::kFloat32: return 4;
    case Scalar::kFloat64: return 8;
  }
  return 0;
}

struct Property {
  std::string name;
  Scalar type = Scalar::kFloat32;
  bool is_list = false;
  Scalar count_type = Scalar::kUInt8;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> properties;
};

enum class Format { kAscii, kBinaryLE, kBinaryBE };

bool IsInteger(Scalar s) { return s != Scalar::kFloat32 && s != Scalar::kFloat64; }

// Reads typed binary values from a buffer with bounds checks.
class BinaryCursor {
 public:
  BinaryCursor(const char* data, std::size_t size, bool swap, const std::string& file)
      : data_(data), size_(size), swap_(swap), file_(file) {}
  void BeginRecord(const std::string&, std::size_t) {}
  void EndRecord() {}
  double Read(Scalar s) {
    const int n = SizeOf(s);
    if (size_ - pos_ < static_cast<std::size_t>(n)) throw FileError(file_, "truncated: binary data ends early");
    char b[8];
    std::memcpy(b, data_ + pos_, n);
    if (swap_) std::reverse(b, b + n);
    pos_ += n;
    switch (s) {
      case Scalar::kInt8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
      case Scalar::kUInt8: { std::uint8_t v; std::memcpy(&v, b, 1); return v; }
      case Scalar::kInt16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
      case Scalar::kUInt16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
      case Scalar::kInt32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
      case Scalar::kUInt32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
      case Scalar::kFloat32: { float v; std::memcpy(&v, b, 4); return v; }
      case Scalar::kFloat64: { double v; std::memcpy(&v, b, 8); return v; }
    }
    return 0;
  }
  // A list's length, checked against the bytes left before anything is allocated for it.
  std::size_t ReadListCount(const Property& prop) {
    const double n = Read(prop.count_type);
    if (n < 0) throw FileError(file_, "negative list length " + std::to_string(static_cast<long long>(n)) + " in '" + prop.name + "'");
    const auto count = static_cast<std::size_t>(n);
    if (count > (size_ - pos_) / static_cast<std::size_t>(SizeOf(prop.type)))
      throw FileError(file_, "truncated: list '" + prop.name + "' of " + std::to_string(count) +
                                 " items is longer than the " + std::to_string(size_ - pos_) + " bytes left");
    return count;
  }
  void Skip(Scalar s) {
    const auto n = static_cast<std::size_t>(SizeOf(s));
    if (size_ - pos_ < n) throw FileError(file_, "truncated: binary data ends early");
    pos_ += n;
  }
  std::size_t left() const { return size_ - pos_; }
  void Finish() const {
    if (pos_ != size_)
      throw FileError(file_, std::to_string(size_ - pos_) + " bytes of trailing data after the last element "
                             "(the header's counts do not match the body)");
  }

 private:
  const char* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool swap_;
  std::string file_;
};

// Reads ascii records: one element per line, whitespace-separated values (CRLF accepted).
class AsciiCursor {
 public:
  AsciiCursor(const char* data, std::size_t size, const std::string& file, int first_line)
      : p_(data), end_(data + size), file_(file), line_(first_line - 1) {}
  // Moves to the next non-blank line, which must hold `element` record `index`.
  void BeginRecord(const std::string& element, std::size_t index) {
    element_ = &element;
    index_ = index;
    while (p_ < end_) {
      const char* q = p_;
      while (q < end_ && IsBlank(*q)) ++q;
      if (q < end_ && *q == '\n') {
        p_ = q + 1;
        ++line_;
        continue;
      }
      p_ = q;
      break;
    }
    ++line_;
    if (p_ >= end_)
      throw FileError(file_, "truncated: ascii data ends at " + element + " " + std::to_string(index) +
                                 " of the header's count");
  }
  double Read(Scalar) {
    while (p_ < end_ && IsBlank(*p_)) ++p_;
    if (p_ >= end_ || *p_ == '\n')
      throw FileError(file_, "truncated or malformed: " + *element_ + " " + std::to_string(index_) + " (line " +
                                 std::to_string(line_) + ") has too few values");
    const char* start = p_;
    while (p_ < end_ && !IsBlank(*p_) && *p_ != '\n') ++p_;
    const std::string token(start, p_);
    char* stop = nullptr;
    const double v = std::strtod(token.c_str(), &stop);
    if (stop == token.c_str() || *stop != '\0')
      throw FileError(file_, "malformed ascii value '" + io_internal::EscapeForMessage(token, 40) + "' at line " +
                                 std::to_string(line_));
    return v;
  }
  std::size_t ReadListCount(const Property& prop) {
    const double n = Read(prop.count_type);
    if (!(n >= 0) || n != std::floor(n))
      throw FileError(file_, "bad list length at line " + std::to_string(line_) + " in '" + prop.name + "'");
    // Each item takes at least two bytes ("0 ").
    if (n > static_cast<double>(end_ - p_) / 2 + 1)
      throw FileError(file_, "truncated: list '" + prop.name + "' at line " + std::to_string(line_) +
                                 " is longer than the data left");
    return static_cast<std::size_t>(n);
  }
  void Skip(Scalar s) { Read(s); }
  void EndRecord() {
    while (p_ < end_ && IsBlank(*p_)) ++p_;
    if (p_ < end_ && *p_ != '\n')
      throw FileError(file_, "malformed: " + *element_ + " " + std::to_string(index_) + " (line " +
                                 std::to_string(line_) + ") has more values than the header's properties");
    if (p_ < end_) ++p_;
  }
  std::size_t left() const { return static_cast<std::size_t>(end_ - p_); }
  void Finish() const {
    for (const char* q = p_; q < end_; ++q)
      if (!IsBlank(*q) && *q != '\n')
        throw FileError(file_, "trailing data after the last element (line " + std::to_string(line_ + 1) +
                                   "; the header's counts do not match the body)");
  }

 private:
  static bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
  const char* p_;
  const char* end_;
  std::string file_;
  int line_;
  const std::string* element_ = nullptr;
  std::size_t index_ = 0;
};

bool IsLittleEndianHost() {
  const std::uint16_t one = 1;
  std::uint8_t b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

template <typename Cursor>
void ReadBody(Cursor& cur, const std::vector<Element>& elements, const std::string& path,
              Scan& scan) {
  for (const Element& el : elements) {
    if (el.name == "vertex") {
      const auto find = [&](const char* n) -> int {
        for (std::size_t i = 0; i < el.properties.size(); ++i)
          if (el.properties[i].name == n && !el.properties[i].is_list) return static_cast<int>(i);
        return -1;
      };
      const int ix = find("x"), iy = find("y"), iz = find("z");
      if (ix < 0 || iy < 0 || iz < 0) throw FileError(path, "vertex element lacks x, y or z");
      int ir = find("red"), ig = find("green"), ib = find("blue");
      if (ir < 0) { ir = find("r"); ig = find("g"); ib = find("b"); }
      const bool has_rgb = ir >= 0 && ig >= 0 && ib >= 0;
      const int inx = find("nx"), iny = find("ny"), inz = find("nz");
      const bool has_n = inx >= 0 && iny >= 0 && inz >= 0;
      std::vector<int> extra;  // properties stored by name
      for (std::size_t i = 0; i < el.properties.size(); ++i) {
        const int ii = static_cast<int>(i);
        if (el.properties[i].is_list) continue;
        if (ii == ix || ii == iy || ii == iz || ii == inx || ii == iny || ii == inz) continue;
        if (has_rgb && (ii == ir || ii == ig || ii == ib)) continue;
        extra.push_back(ii);
      }
      std::vector<std::vector<double>*> extra_out;
      for (int e : extra) {
        auto& v = scan.vertex_properties[el.properties[e].name];
        v.assign(el.count, 0.0);
        extra_out.push_back(&v);
      }
      scan.input_vertex_count = el.count;
      scan.points.reserve(el.count);
      scan.input_index.reserve(el.count);
      if (has_rgb) scan.colors.reserve(el.count);
      if (has_n) scan.normals.reserve(el.count);
      std::vector<double> row(el.properties.size());
      for (std::size_t v = 0; v < el.count; ++v) {
        cur.BeginRecord(el.name, v);
        for (std::size_t p = 0; p < el.properties.size(); ++p) {
          const Property& prop = el.properties[p];
          if (prop.is_list) {
            const std::size_t n = cur.ReadListCount(prop);
            for (std::size_t k = 0; k < n; ++k) cur.Skip(prop.type);
            row[p] = 0;
          } else {
            row[p] = cur.Read(prop.type);
          }
        }
        cur.EndRecord();
        for (std::size_t e = 0; e < extra.size(); ++e) (*extra_out[e])[v] = row[extra[e]];
        const Vec3f pt(static_cast<float>(row[ix]), static_cast<float>(row[iy]),
                       static_cast<float>(row[iz]));
        if (!io_internal::IsUsablePoint(pt)) {
          ++scan.dropped_nonfinite;
          continue;
        }
        scan.points.push_back(pt);
        scan.input_index.push_back(static_cast<std::uint32_t>(v));
        if (has_rgb) {
          const auto to8 = [&](int i) {
            // Colours stored as float in [0,1] are rescaled; integer types are taken as 0-255.
            double c = row[i];
            if (!IsInteger(el.properties[i].type)) c *= 255.0;
            if (!std::isfinite(c)) c = 0;
            return static_cast<std::uint8_t>(std::clamp(c, 0.0, 255.0) + 0.5);
          };
          scan.colors.push_back({to8(ir), to8(ig), to8(ib)});
        }
        if (has_n)
          scan.normals.emplace_back(static_cast<float>(row[inx]), static_cast<float>(row[iny]),
                                    static_cast<float>(row[inz]));
      }
    } else if (el.name == "face") {
      const Property* list = nullptr;
      for (const Property& p : el.properties)
        if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) list = &p;
      std::vector<std::uint32_t> idx;
      for (std::size_t f = 0; f < el.count; ++f) {
        cur.BeginRecord(el.name, f);
        for (const Property& prop : el.properties) {
          if (!prop.is_list) {
            cur.Skip(prop.type);
            continue;
          }
          const std::size_t n = cur.ReadListCount(prop);
          idx.resize(n);
          for (std::size_t k = 0; k < n; ++k) {
            const double i = cur.Read(prop.type);
            if (!(i >= 0) || i >= 4294967295.0)
              throw FileError(path, "face " + std::to_string(f) + " has vertex index " +
                                        std::to_string(static_cast<long long>(i)) + " (negative or too large)");
            idx[k] = static_cast<std::uint32_t>(i);
          }
          if (&prop != list) continue;
          for (std::size_t k = 2; k < n; ++k)  // fan-triangulate polygons
            scan.faces.push_back({idx[0], idx[k - 1], idx[k]});
        }
        cur.EndRecord();
      }
    } else {
      for (std::size_t i = 0; i < el.count; ++i) {
        cur.BeginRecord(el.name, i);
        for (const Property& prop : el.properties) {
          if (prop.is_list) {
            const std::size_t n = cur.ReadListCount(prop);
            for (std::size_t k = 0; k < n; ++k) cur.Skip(prop.type);
          } else {
            cur.Skip(prop.type);
          }
        }
        cur.EndRecord();
      }
    }
  }
  cur.Finish();
  for (std::size_t f = 0; f < scan.faces.size(); ++f)
    for (std::uint32_t t : scan.faces[f])
      if (t >= scan.input_vertex_count)
        throw FileError(path, "face " + std::to_string(f) + " references vertex " + std::to_string(t) + " of " +
                                  std::to_string(scan.input_vertex_count));
}

// The smallest number of bytes (binary) or characters (ascii: "v " per value) one record of
// `el` can take; lists count as empty.
std::size_t MinRecordSize(const Element& el, Format format) {
  std::size_t s = 0;
  for (const Property& p : el.properties)
    s += format == Format::kAscii ? 2 : static_cast<std::size_t>(SizeOf(p.is_list ? p.count_type : p.type));
  return s;
}

}  // namespace

Scan ReadPly(const std::string& path) {
  using io_internal::EscapeForMessage;
  const std::string content = io_internal::ReadRegularFile(path);
  if (content.compare(0, 4, "ply\n") != 0 && content.compare(0, 5, "ply\r\n") != 0)
    throw FileError(path, "not a PLY file (first line is not 'ply')");

  // Header.
  std::size_t pos = 0;
  Format format = Format::kAscii;
  bool have_format = false;
  std::vector<Element> elements;
  bool ended = false;
  int line_no = 0;
  const auto bad_line = [&](const std::string& line, const std::string& why) {
    return FileError(path, "header line " + std::to_string(line_no) + " '" + EscapeForMessage(line) + "': " + why);
  };
  while (pos < content.size()) {
    std::size_t eol = content.find('\n', pos);
    if (eol == std::string::npos) break;
    std::string line = content.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string word, extra;
    ls >> word;
    if (line_no == 1) continue;  // "ply", checked above
    if (word == "comment" || word == "obj_info" || word.empty()) continue;
    if (word == "format") {
      std::string f, version;
      ls >> f >> version;
      if (have_format) throw bad_line(line, "a second format line");
      if (f == "ascii") format = Format::kAscii;
      else if (f == "binary_little_endian") format = Format::kBinaryLE;
      else if (f == "binary_big_endian") format = Format::kBinaryBE;
      else throw bad_line(line, "unknown PLY format");
      if (version != "1.0" || (ls >> extra)) throw bad_line(line, "expected 'format " + f + " 1.0'");
      have_format = true;
    } else if (word == "element") {
      Element el;
      std::string count_text;
      ls >> el.name >> count_text;
      std::uint64_t count = 0;
      if (el.name.empty() || (ls >> extra) ||
          !io_internal::ParseCount(count_text, std::numeric_limits<std::uint32_t>::max(), &count))
        throw bad_line(line, "expected 'element NAME COUNT' with COUNT a whole number below 2^32");
      for (const Element& e : elements)
        if (e.name == el.name) throw bad_line(line, "a second '" + el.name + "' element");
      el.count = static_cast<std::size_t>(count);
      elements.push_back(el);
    } else if (word == "property") {
      if (elements.empty()) throw bad_line(line, "property before any element");
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") {
        std::string ct, it;
        ls >> ct >> it >> p.name;
        if (!ParseScalar(ct, &p.count_type) || !ParseScalar(it, &p.type))
          throw bad_line(line, "unknown list types");
        if (!IsInteger(p.count_type)) throw bad_line(line, "a list's length type must be an integer type");
        p.is_list = true;
      } else {
        if (!ParseScalar(t, &p.type)) throw bad_line(line, "unknown property type");
        ls >> p.name;
      }
      if (p.name.empty() || (ls >> extra)) throw bad_line(line, "expected 'property TYPE NAME'");
      for (const Property& q : elements.back().properties)
        if (q.name == p.name)
          throw bad_line(line, "property '" + p.name + "' appears twice in element '" + elements.back().name + "'");
      elements.back().properties.push_back(p);
    } else if (word == "end_header") {
      ended = true;
      break;
    } else {
      throw bad_line(line, "unknown header keyword");
    }
  }
  if (!ended) throw FileError(path, "truncated or malformed header (no end_header line)");
  if (!have_format) throw FileError(path, "header has no format line");
  const auto vertex_it = std::find_if(elements.begin(), elements.end(),
                                      [](const Element& e) { return e.name == "vertex"; });
  if (vertex_it == elements.end()) throw FileError(path, "no vertex element");
  if (vertex_it->count == 0) throw FileError(path, "empty cloud: 0 vertices");

  // Sizes against the bytes present, before anything is allocated.
  const std::size_t body_size = content.size() - pos;
  {
    std::size_t need = 0;
    for (const Element& el : elements) {
      if (el.properties.empty() && el.count > 0)
        throw FileError(path, "element '" + el.name + "' has " + std::to_string(el.count) + " records but no properties");
      const std::size_t rec = MinRecordSize(el, format);
      const std::size_t left = body_size - std::min(need, body_size);
      if (rec > 0 && el.count > left / rec)
        throw FileError(path, "truncated: the header's " + std::to_string(el.count) + " " + el.name + " records need at least " +
                                  std::to_string(static_cast<unsigned long long>(el.count) * rec) + (format == Format::kAscii ? " characters" : " bytes") +
                                  ", the file has " + std::to_string(left) + " left");
      need += el.count * rec;
    }
  }

  Scan scan;
  scan.source = path;
  const char* body = content.data() + pos;
  if (format == Format::kAscii) {
    AsciiCursor cur(body, body_size, path, line_no + 1);
    ReadBody(cur, elements, path, scan);
  } else {
    const bool swap = (format == Format::kBinaryLE) != IsLittleEndianHost();
    BinaryCursor cur(body, body_size, swap, path);
    ReadBody(cur, elements, path, scan);
  }
  if (scan.points.empty())
    throw FileError(path, "no finite point: all " + std::to_string(scan.input_vertex_count) +
                              " vertices are NaN/inf or beyond 1e6 m");
  return scan;
}

void WritePly(const std::string& path, const PlyMesh& mesh, bool binary) {
  const std::size_t n = mesh.points.size();
  if (!mesh.colors.empty() && mesh.colors.size() != n)
    throw FileError(path, "colors size " + std::to_string(mesh.colors.size()) + " != points " + std::to_string(n));
  if (!mesh.normals.empty() && mesh.normals.size() != n)
    throw FileError(path, "normals size " + std::to_string(mesh.normals.size()) + " != points " + std::to_string(n));
  for (const PlyProperty& p : mesh.properties)
    if (p.values.size() != n)
      throw FileError(path, "property '" + p.name + "' has " + std::to_string(p.values.size()) +
                                " values for " + std::to_string(n) + " points");
  std::ofstream out(path, std::ios::binary);
  if (!out) throw FileError(path, "cannot open for writing");
  const auto type_name = [](PlyProperty::Type t) {
    switch (t) {
      case PlyProperty::Type::kUChar: return "uchar";
      case PlyProperty::Type::kInt: return "int";
      case PlyProperty::Type::kUInt: return "uint";
      case PlyProperty::Type::kFloat: return "float";
      case PlyProperty::Type::kDouble: return "double";
    }
    return "float";
  };
  out << "ply\nformat " << (binary ? "binary_little_endian" : "ascii") << " 1.0\n";
  out << "comment written by ironkit\n";
  out << "element vertex " << n << "\n";
  out << "property float x\nproperty float y\nproperty float z\n";
  if (!mesh.normals.empty()) out << "property float nx\nproperty float ny\nproperty float nz\n";
  if (!mesh.colors.empty()) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  for (const PlyProperty& p : mesh.properties) out << "property " << type_name(p.type) << " " << p.name << "\n";
  if (!mesh.faces.empty()) out << "element face " << mesh.faces.size() << "\nproperty list uchar int vertex_indices\n";
  out << "end_header\n";
  if (binary) {
    if (!IsLittleEndianHost()) throw FileError(path, "binary PLY writing needs a little-endian host");
    std::string buf;
    buf.reserve(n * (12 + 12 + 3 + 4 * mesh.properties.size()));
    const auto put = [&buf](const void* p, std::size_t s) { buf.append(static_cast<const char*>(p), s); };
    for (std::size_t i = 0; i < n; ++i) {
      put(mesh.points[i].data(), 12);
      if (!mesh.normals.empty()) put(mesh.normals[i].data(), 12);
      if (!mesh.colors.empty()) put(mesh.colors[i].data(), 3);
      for (const PlyProperty& p : mesh.properties) {
        const double v = p.values[i];
        switch (p.type) {
          case PlyProperty::Type::kUChar: { auto x = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)); put(&x, 1); break; }
          case PlyProperty::Type::kInt: { auto x = static_cast<std::int32_t>(v); put(&x, 4); break; }
          case PlyProperty::Type::kUInt: { auto x = static_cast<std::uint32_t>(v); put(&x, 4); break; }
          case PlyProperty::Type::kFloat: { auto x = static_cast<float>(v); put(&x, 4); break; }
          case PlyProperty::Type::kDouble: put(&v, 8); break;
        }
      }
    }
    for (const auto& f : mesh.faces) {
      const std::uint8_t three = 3;
      put(&three, 1);
      for (std::uint32_t idx : f) {
        auto x = static_cast<std::int32_t>(idx);
        put(&x, 4);
      }
    }
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  } else {
    out.precision(9);
    for (std::size_t i = 0; i < n; ++i) {
      out << mesh.points[i].x() << ' ' << mesh.points[i].y() << ' ' << mesh.points[i].z();
      if (!mesh.normals.empty()) out << ' ' << mesh.normals[i].x() << ' ' << mesh.normals[i].y() << ' ' << mesh.normals[i].z();
      if (!mesh.colors.empty()) out << ' ' << int(mesh.colors[i][0]) << ' ' << int(mesh.colors[i][1]) << ' ' << int(mesh.colors[i][2]);
      for (const PlyProperty& p : mesh.properties) {
        if (p.type == PlyProperty::Type::kFloat || p.type == PlyProperty::Type::kDouble) out << ' ' << p.values[i];
        else out << ' ' << static_cast<long long>(p.values[i]);
      }
      out << '\n';
    }
    for (const auto& f : mesh.faces) out << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
  }
  if (!out) throw FileError(path, "write failed (disk full?)");
}

}  // namespace ironkit
