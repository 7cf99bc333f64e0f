// The typed scan every stage consumes: finite points only, with the mapping back to the
// vertices of the file they came from.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace ironkit {

using Vec3f = Eigen::Vector3f;
using Rgb = std::array<std::uint8_t, 3>;

struct Scan {
  std::string source;                // file it was read from ("" when built in memory)
  std::vector<Vec3f> points;         // finite points, metres, scan (camera) frame
  std::vector<Rgb> colors;           // empty, or one per point
  std::vector<Vec3f> normals;        // empty, or one per point (as stored in the file)
  std::vector<std::uint32_t> input_index;  // per point: its vertex index in the file
  std::size_t input_vertex_count = 0;      // vertices in the file, finite or not
  std::size_t dropped_nonfinite = 0;       // vertices dropped because x, y or z was NaN/inf
  // Extra per-vertex properties by name (e.g. "label", "scalar_wrinkle", "garment"),
  // indexed by INPUT vertex (length input_vertex_count), so labels keep their meaning even
  // for vertices that were dropped.
  std::map<std::string, std::vector<double>> vertex_properties;
  // Triangles as input-vertex indices (may be empty; kinfu meshes are triangle soups).
  std::vector<std::array<std::uint32_t, 3>> faces;
  // Where the sensor was, in the scan frame, when the file says so (PCD VIEWPOINT: its
  // translation). Unset when the file is silent (PLY): the scan origin is then only a guess.
  // The up-axis estimate (perception/up_axis.h) uses it to tell the board's top side.
  std::optional<Eigen::Vector3f> sensor_origin;

  std::size_t size() const { return points.size(); }
  bool has_colors() const { return !colors.empty(); }
  // Property of kept point i (not input vertex i).
  const std::vector<double>* property(const std::string& name) const {
    auto it = vertex_properties.find(name);
    return it == vertex_properties.end() ? nullptr : &it->second;
  }
};

// Builds a Scan from in-memory points (identity index mapping). For tests and generators.
Scan MakeScan(std::vector<Vec3f> points, std::vector<Rgb> colors = {});

}  // namespace ironkit
