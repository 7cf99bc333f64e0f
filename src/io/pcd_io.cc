// PCD through PCL's reader (ascii, binary, binary_compressed), fields taken by name from the
// untyped PCLPointCloud2 so extra fields (label, scalar_*) survive with their values.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/check.h"
#include "io/scan_io.h"

namespace ironkit {
namespace {

double ReadField(const pcl::PCLPointField& f, const std::uint8_t* p) {
  switch (f.datatype) {
    case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::UINT8: { std::uint8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return std::nan("");
  }
}

int FieldSize(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8: return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16: return 2;
    case pcl::PCLPointField::FLOAT64: return 8;
    default: return 4;
  }
}

}  // namespace

Scan ReadPcd(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw FileError(path, "cannot open file (missing or not a regular file)");
  if (std::filesystem::file_size(path, ec) == 0) throw FileError(path, "empty file");
  {
    std::ifstream in(path, std::ios::binary);
    std::string first;
    std::getline(in, first);
    if (!in) throw FileError(path, "cannot read file");
  }
  pcl::PCLPointCloud2 cloud;
  pcl::PCDReader reader;
  int rc = -1;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  try {
    Eigen::Quaternionf orientation;
    int version = 0;
    rc = reader.read(path, cloud, origin, orientation, version);
  } catch (const std::exception& e) {
    throw FileError(path, std::string("malformed PCD: ") + e.what());
  }
  if (rc < 0) throw FileError(path, "malformed or truncated PCD (PCL reader failed, code " + std::to_string(rc) + ")");
  const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (n == 0) throw FileError(path, "empty cloud: 0 points");
  if (cloud.data.size() < n * cloud.point_step)
    throw FileError(path, "truncated PCD: data shorter than width*height*point_step");

  const auto find = [&](const char* name) -> const pcl::PCLPointField* {
    for (const auto& f : cloud.fields)
      if (f.name == name) return &f;
    return nullptr;
  };
  const auto *fx = find("x"), *fy = find("y"), *fz = find("z");
  if (!fx || !fy || !fz) throw FileError(path, "PCD lacks x, y or z field");
  const pcl::PCLPointField* frgb = find("rgb");
  if (!frgb) frgb = find("rgba");
  const auto *fnx = find("normal_x"), *fny = find("normal_y"), *fnz = find("normal_z");

  Scan scan;
  scan.source = path;
  scan.input_vertex_count = n;
  if (origin.head<3>().allFinite()) scan.sensor_origin = origin.head<3>();  // VIEWPOINT tx ty tz
  std::vector<const pcl::PCLPointField*> extra;
  for (const auto& f : cloud.fields) {
    if (&f == fx || &f == fy || &f == fz || &f == frgb || &f == fnx || &f == fny || &f == fnz) continue;
    if (f.name == "_" || f.name.empty()) continue;  // padding
    extra.push_back(&f);
    scan.vertex_properties[f.name].assign(n, 0.0);
  }
  scan.points.reserve(n);
  scan.input_index.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = cloud.data.data() + i * cloud.point_step;
    for (const auto* f : extra) scan.vertex_properties[f->name][i] = ReadField(*f, p + f->offset);
    const Vec3f pt(static_cast<float>(ReadField(*fx, p + fx->offset)),
                   static_cast<float>(ReadField(*fy, p + fy->offset)),
                   static_cast<float>(ReadField(*fz, p + fz->offset)));
    if (!pt.allFinite()) {
      ++scan.dropped_nonfinite;
      continue;
    }
    scan.points.push_back(pt);
    scan.input_index.push_back(static_cast<std::uint32_t>(i));
    if (frgb && FieldSize(frgb->datatype) == 4) {
      std::uint32_t packed;
      std::memcpy(&packed, p + frgb->offset, 4);
      scan.colors.push_back({static_cast<std::uint8_t>((packed >> 16) & 0xff),
                             static_cast<std::uint8_t>((packed >> 8) & 0xff),
                             static_cast<std::uint8_t>(packed & 0xff)});
    }
    if (fnx && fny && fnz)
      scan.normals.emplace_back(static_cast<float>(ReadField(*fnx, p + fnx->offset)),
                                static_cast<float>(ReadField(*fny, p + fny->offset)),
                                static_cast<float>(ReadField(*fnz, p + fnz->offset)));
  }
  if (scan.points.empty())
    throw FileError(path, "no finite point: all " + std::to_string(n) + " points are NaN/inf");
  return scan;
}

}  // namespace ironkit
