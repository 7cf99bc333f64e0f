#include "perception/up_axis.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_set>
#include <utility>

namespace ironkit {
namespace {

// Planes within this angle are one family (floor, board, table and box tops).
constexpr double kParallelCos = 0.985;  // ~10 degrees
// Parallel planes this far apart (m) are distinct levels (floor and board), not one surface
// found twice.
constexpr double kDistinctLevel = 0.1;
// A sensor this far off a plane (m) is clearly on one side of it.
constexpr double kSensorMargin = 0.15;
// Occlusion counts: points between these heights (m) on either side of the plane, inside its
// footprint shrunk by one cell, with at least kOcclusionMin on the winning side and
// kOcclusionRatio times the other side.
constexpr double kOcclusionNear = 0.025, kOcclusionFar = 0.3, kFootprintCell = 0.02;
constexpr double kOcclusionMin = 30, kOcclusionRatio = 4;

Eigen::Vector3d Signed(const Eigen::Vector3d& axis, double vote) { return vote >= 0 ? axis : Eigen::Vector3d(-axis); }

Eigen::Vector3d Centroid(const std::vector<Vec3f>& points) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Vec3f& p : points) c += p.cast<double>();
  return points.empty() ? c : Eigen::Vector3d(c / static_cast<double>(points.size()));
}

// Per kept point, the stored normal or the area-weighted mean of its faces' normals (right-hand
// winding); empty when the scan has neither.
std::vector<Vec3f> SurfaceNormals(const Scan& scan) {
  if (scan.normals.size() == scan.points.size()) return scan.normals;
  if (scan.faces.empty()) return {};
  std::vector<std::int64_t> kept_of_input(scan.input_vertex_count, -1);
  for (std::size_t k = 0; k < scan.input_index.size(); ++k)
    if (scan.input_index[k] < kept_of_input.size()) kept_of_input[scan.input_index[k]] = static_cast<std::int64_t>(k);
  std::vector<Vec3f> normals(scan.points.size(), Vec3f::Zero());
  for (const auto& f : scan.faces) {
    std::int64_t k[3];
    bool ok = true;
    for (int c = 0; c < 3; ++c) {
      k[c] = f[c] < kept_of_input.size() ? kept_of_input[f[c]] : -1;
      ok = ok && k[c] >= 0;
    }
    if (!ok) continue;
    const Vec3f n = (scan.points[k[1]] - scan.points[k[0]]).cross(scan.points[k[2]] - scan.points[k[0]]);
    for (int c = 0; c < 3; ++c) normals[k[c]] += n;
  }
  return normals;
}

struct Vote {
  double value = 0;     // > 0: the axis as given is up; < 0: its opposite
  double strength = 0;  // >= 1 decisive
};

// Stored or face normals of the points on the plane: the fraction agreeing minus disagreeing.
Vote NormalsVote(const Scan& scan, const Eigen::Vector3d& axis, double offset, double threshold) {
  const std::vector<Vec3f> normals = SurfaceNormals(scan);
  if (normals.empty()) return {};
  double agree = 0, disagree = 0;
  const Vec3f a = axis.cast<float>();
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    if (std::abs(a.dot(scan.points[i]) + offset) > threshold) continue;
    const float n = normals[i].norm();
    if (!(n > 0)) continue;
    const float c = a.dot(normals[i]) / n;
    if (c > 0.5f) ++agree;
    else if (c < -0.5f) ++disagree;
  }
  if (agree + disagree < 100) return {};
  const double net = (agree - disagree) / (agree + disagree);
  return {net, std::abs(net) / 0.5};
}

// Points just above vs just below the plane inside its (shrunk) footprint.
Vote OcclusionVote(const std::vector<Vec3f>& sample, const ExtractedPlane& plane, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  const double offset = axis.dot(plane.normal) > 0 ? plane.offset : -plane.offset;
  const auto key = [&](const Vec3f& p, int dx, int dy) {
    const auto x = static_cast<std::int64_t>(std::floor(u.dot(p.cast<double>()) / kFootprintCell)) + dx;
    const auto y = static_cast<std::int64_t>(std::floor(v.dot(p.cast<double>()) / kFootprintCell)) + dy;
    return (x << 32) ^ (y & 0xffffffffLL);
  };
  std::unordered_set<std::int64_t> cells;
  for (const Vec3f& p : plane.inliers) cells.insert(key(p, 0, 0));
  const auto interior = [&](const Vec3f& p) {
    return cells.count(key(p, 0, 0)) && cells.count(key(p, 1, 0)) && cells.count(key(p, -1, 0)) &&
           cells.count(key(p, 0, 1)) && cells.count(key(p, 0, -1));
  };
  double above = 0, below = 0;
  for (const Vec3f& p : sample) {
    const double h = axis.dot(p.cast<double>()) + offset;
    if (std::abs(h) < kOcclusionNear || std::abs(h) > kOcclusionFar || !interior(p)) continue;
    (h > 0 ? above : below) += 1;
  }
  const double win = std::max(above, below), lose = std::min(above, below);
  return {above - below, std::min(win / kOcclusionMin, win / (kOcclusionRatio * (lose + 1)))};
}

// A sensor position on the same side of every plane of the family, clearly off each.
Vote SensorVote(const Eigen::Vector3d& sensor, const std::vector<const ExtractedPlane*>& family,
                const Eigen::Vector3d& axis) {
  double lowest = 1e30;
  int side = 0;
  for (const ExtractedPlane* p : family) {
    const double h = axis.dot(sensor - Centroid(p->inliers));
    const int s = h >= 0 ? 1 : -1;
    if (side != 0 && s != side) return {};
    side = s;
    lowest = std::min(lowest, std::abs(h));
  }
  return {static_cast<double>(side), lowest / kSensorMargin};
}

std::string Format(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(3);
  s << v.x() << "," << v.y() << "," << v.z();
  return s.str();
}

}  // namespace

UpAxisResult EstimateUpFromEvidence(const Scan& scan, const PlaneOptions& options) {
  options.Check();
  UpAxisResult result;
  result.up = options.up.normalized();
  std::vector<Vec3f> sample;
  const std::vector<ExtractedPlane> planes = ExtractPlanes(scan.points, options, &sample);
  if (planes.empty()) return result;

  // Direction: the plane family with the most distinct levels (floor, board, table and box
  // tops are parallel planes at different heights, a wall stands alone), then the most support.
  std::size_t best = 0;
  std::pair<int, double> best_score{-1, -1.0};
  for (std::size_t i = 0; i < planes.size(); ++i) {
    std::vector<double> levels;
    double support = 0;
    for (const ExtractedPlane& p : planes) {
      if (std::abs(p.normal.dot(planes[i].normal)) < kParallelCos) continue;
      support += static_cast<double>(p.inliers.size());
      const double level = planes[i].normal.dot(Centroid(p.inliers));
      if (std::none_of(levels.begin(), levels.end(), [&](double l) { return std::abs(l - level) < kDistinctLevel; }))
        levels.push_back(level);
    }
    const std::pair<int, double> score{static_cast<int>(levels.size()), support};
    if (score > best_score) best_score = score, best = i;  // ties: the larger plane (first)
  }
  const ExtractedPlane& reference = planes[best];
  const Eigen::Vector3d axis = reference.normal;
  std::vector<const ExtractedPlane*> family;
  for (const ExtractedPlane& p : planes)
    if (std::abs(p.normal.dot(axis)) >= kParallelCos) family.push_back(&p);
  result.found = true;

  const auto add = [&](const std::string& source, const Vote& vote) {
    if (vote.value == 0) return;
    result.evidence.push_back({source, Signed(axis, vote.value), vote.strength, vote.strength >= 1});
  };
  add("normals", NormalsVote(scan, axis, reference.offset, options.distance_threshold));
  const bool sensor_recorded = scan.sensor_origin && scan.sensor_origin->norm() > 1e-6f;
  if (sensor_recorded) add("viewpoint", SensorVote(scan.sensor_origin->cast<double>(), family, axis));
  if (!sensor_recorded) add("sensor_at_origin", SensorVote(Eigen::Vector3d::Zero(), family, axis));
  Vote occlusion;
  for (const ExtractedPlane* p : family) {
    const Vote v = OcclusionVote(sample, *p, axis);
    // The family votes with its strongest member (the floor or the board carrying the garment).
    if (v.strength > occlusion.strength) occlusion = v;
  }
  add("occlusion", occlusion);
  if (std::abs(axis.z()) >= 0.9) add("z_up_prior", {axis.z(), 1.0});

  const auto chosen = std::find_if(result.evidence.begin(), result.evidence.end(),
                                   [](const UpEvidence& e) { return e.decisive; });
  if (chosen != result.evidence.end()) {
    result.up = chosen->up;
    result.source = chosen->source;
  } else {
    result.up = Signed(axis, axis.dot(options.up));
    result.source = "fallback";
  }
  for (const UpEvidence& e : result.evidence)
    if (e.decisive && e.source != "z_up_prior" && e.up.dot(result.up) < 0)
      result.warnings.push_back("up axis: " + e.source + " evidence points the other way (" + Format(e.up) +
                                ") than the chosen " + result.source + " (" + Format(result.up) + ")");
  return result;
}

}  // namespace ironkit
