// Scene geometry, drape model, ground-truth labelling rule and pressing (see scene.h).
#include "synth/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"
#include "synth/internal.h"

namespace ironkit::synth {
namespace {
constexpr double kPi = 3.14159265358979323846;

// Nearest point on segment ab to p.
Vec2d NearestOnSegment(const Vec2d& a, const Vec2d& b, const Vec2d& p) {
  Vec2d ab = b - a;
  double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return a + t * ab;
}

}  // namespace

// --------------------------------------------------------------------------------- Board
double Board::HalfWidthAt(double x) const {
  const double xt = -0.5 * length, xn = 0.5 * length - nose_radius;
  if (x < xt || x > 0.5 * length) return 0.0;
  if (x <= xn) return tail_half_width + (nose_radius - tail_half_width) * (x - xt) / (xn - xt);
  double dx = x - xn;
  return std::sqrt(std::max(0.0, nose_radius * nose_radius - dx * dx));
}

bool Board::Contains(const Vec2d& p) const {
  return std::abs(p.x()) <= 0.5 * length && std::abs(p.y()) <= HalfWidthAt(p.x());
}

std::vector<Vec2d> Board::Outline(int samples) const {
  const double xt = -0.5 * length, xn = 0.5 * length - nose_radius;
  const int side = std::max(2, samples / 4), arc = std::max(4, samples / 2);
  std::vector<Vec2d> out;
  for (int i = 0; i < side; ++i) {  // lower side, tail -> nose
    double x = xt + (xn - xt) * i / side;
    out.emplace_back(x, -HalfWidthAt(x));
  }
  for (int i = 0; i <= arc; ++i) {  // nose, -90 .. 90 deg
    double a = -0.5 * kPi + kPi * i / arc;
    out.emplace_back(xn + nose_radius * std::cos(a), nose_radius * std::sin(a));
  }
  for (int i = side - 1; i >= 0; --i) {  // upper side, nose -> tail
    double x = xt + (xn - xt) * i / side;
    out.emplace_back(x, HalfWidthAt(x));
  }
  return out;
}

const char* ToString(GarmentType type) {
  switch (type) {
    case GarmentType::kFlatPatch: return "patch";
    case GarmentType::kTShirt: return "tshirt";
    case GarmentType::kTrouserLeg: return "trouser_leg";
    case GarmentType::kTowel: return "towel";
    case GarmentType::kShirt: return "shirt";
    case GarmentType::kTrousers: return "trousers";
    case GarmentType::kDishcloth: return "dishcloth";
  }
  return "unknown";
}

const char* ToString(StructureKind kind) {
  switch (kind) {
    case StructureKind::kBody: return "body";
    case StructureKind::kLayer: return "layer";
    case StructureKind::kSeam: return "seam";
    case StructureKind::kButton: return "button";
  }
  return "unknown";
}

namespace internal {
void PolylineNearest(const std::vector<Vec2d>& line, const Vec2d& p, double* dist, double* s,
                     std::size_t* segment, double* t) {
  double best = std::numeric_limits<double>::infinity(), best_s = 0.0, best_t = 0.0, acc = 0.0;
  std::size_t best_seg = 0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    Vec2d ab = line[i + 1] - line[i];
    double len2 = ab.squaredNorm(), len = std::sqrt(len2);
    double u = len2 > 0 ? std::clamp((p - line[i]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    double d = (line[i] + u * ab - p).norm();
    if (d < best) {
      best = d;
      best_s = acc + u * len;
      best_seg = i;
      best_t = u;
    }
    acc += len;
  }
  *dist = best;
  if (s) *s = best_s;
  if (segment) *segment = best_seg;
  if (t) *t = best_t;
}

double NearestOutlinePoint(const Board& board, const Vec2d& p, Vec2d* q, Vec2d* n) {
  const double xt = -0.5 * board.length, xn = 0.5 * board.length - board.nose_radius;
  const double r = board.nose_radius, w = board.tail_half_width;
  // Candidates: tail segment, two sides, nose arc (analytic, exact for this outline).
  Vec2d cands[4];
  cands[0] = NearestOnSegment({xt, -w}, {xt, w}, p);
  cands[1] = NearestOnSegment({xt, -w}, {xn, -r}, p);
  cands[2] = NearestOnSegment({xt, w}, {xn, r}, p);
  Vec2d c(xn, 0.0), pc = p - c;
  if (pc.x() >= 0.0 && pc.norm() > 1e-12) {
    cands[3] = c + r * pc.normalized();
  } else {
    cands[3] = Vec2d(xn, pc.y() >= 0 ? r : -r);
  }
  double best = std::numeric_limits<double>::infinity();
  for (const Vec2d& cand : cands) {
    double d = (cand - p).norm();
    if (d < best) {
      best = d;
      *q = cand;
    }
  }
  const bool inside = board.Contains(p);
  Vec2d dir = inside ? Vec2d(*q - p) : Vec2d(p - *q);
  if (dir.norm() < 1e-12) {
    // On the outline: outward normal from the primitive (radial on the nose, else by side).
    if (q->x() > xn) dir = *q - c;
    else if (q->x() <= xt + 1e-9) dir = Vec2d(-1, 0);
    else dir = Vec2d(0, q->y() >= 0 ? 1 : -1);
  }
  *n = dir.normalized();
  return inside ? -best : best;
}

Rgb Shade(const Rgb& base, const Vec3d& normal_board, double jitter) {
  static const Vec3d kLight = Vec3d(0.25, -0.35, 1.0).normalized();
  double lambert = std::max(0.0, normal_board.normalized().dot(kLight));
  double k = (0.62 + 0.38 * lambert) * (1.0 + jitter);
  Rgb out;
  for (int i = 0; i < 3; ++i)
    out[i] = static_cast<std::uint8_t>(std::clamp(std::lround(base[i] * k), 0L, 255L));
  return out;
}
}  // namespace internal

// ------------------------------------------------------------------------------ Wrinkles
double RidgeExcess(const Wrinkle& wrinkle, const Vec2d& p) {
  if (wrinkle.centreline.size() < 2 || wrinkle.width <= 0) return 0.0;
  double d, s, t_seg;
  std::size_t seg;
  internal::PolylineNearest(wrinkle.centreline, p, &d, &s, &seg, &t_seg);
  const std::size_t n = wrinkle.centreline.size();
  if (wrinkle.crest_height.size() == n && wrinkle.crest_width.size() == n) {
    // A compression crease: its own crest height and width at the nearest centreline point.
    const double h = (1 - t_seg) * wrinkle.crest_height[seg] + t_seg * wrinkle.crest_height[seg + 1];
    const double w = (1 - t_seg) * wrinkle.crest_width[seg] + t_seg * wrinkle.crest_width[seg + 1];
    if (w <= 0 || d >= 0.5 * w) return 0.0;
    return h * 0.5 * (1.0 + std::cos(kPi * d / (0.5 * w)));
  }
  const double half = 0.5 * wrinkle.width;
  if (d >= half) return 0.0;
  const double profile = 0.5 * (1.0 + std::cos(kPi * d / half));
  const double e = std::min(0.25 * wrinkle.length, wrinkle.width);
  const double t = std::min(s, wrinkle.length - s);
  const double taper = (e <= 0 || t >= e) ? 1.0 : 0.5 * (1.0 - std::cos(kPi * std::max(t, 0.0) / e));
  return wrinkle.height * profile * taper;
}

// --------------------------------------------------------------------------- GarmentGrid
bool GarmentGrid::CellOf(const Vec2d& p, int* ix, int* iy) const {
  if (nx <= 0 || ny <= 0) return false;
  long x = std::lround((p.x() - origin.x()) / cell), y = std::lround((p.y() - origin.y()) / cell);
  if (x < 0 || y < 0 || x >= nx || y >= ny) return false;
  *ix = static_cast<int>(x);
  *iy = static_cast<int>(y);
  return true;
}

double GarmentGrid::HeightAt(const Vec2d& p) const {
  double fx = (p.x() - origin.x()) / cell, fy = (p.y() - origin.y()) / cell;
  if (nx < 2 || ny < 2 || fx < 0 || fy < 0 || fx > nx - 1 || fy > ny - 1)
    return std::numeric_limits<double>::quiet_NaN();
  int x0 = std::min(static_cast<int>(fx), nx - 2), y0 = std::min(static_cast<int>(fy), ny - 2);
  double ax = fx - x0, ay = fy - y0;
  return (1 - ay) * ((1 - ax) * height[Index(x0, y0)] + ax * height[Index(x0 + 1, y0)]) +
         ay * ((1 - ax) * height[Index(x0, y0 + 1)] + ax * height[Index(x0 + 1, y0 + 1)]);
}

// ----------------------------------------------------------------------------- Head/Scene
Eigen::Isometry3d HeadModel::RobotFromCamera(double pan_deg, double tilt_deg) const {
  const double d2r = kPi / 180.0;
  Eigen::Matrix3d link_from_optical;
  // optical x = -link y, optical y = -link z, optical z = link x
  link_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d t = robot_from_neck;
  t.rotate(Eigen::AngleAxisd(pan_deg * d2r, Vec3d::UnitZ()));
  t.translate(Vec3d(0, 0, tilt_offset));
  t.rotate(Eigen::AngleAxisd(tilt_deg * d2r, Vec3d::UnitY()));
  t.translate(camera_offset);
  t.rotate(link_from_optical);
  return t;
}

Eigen::Isometry3d Scene::BoardFromCamera(double pan_deg, double tilt_deg) const {
  return robot_from_board.inverse() * head.RobotFromCamera(pan_deg, tilt_deg);
}
Eigen::Isometry3d Scene::BoardFromScan() const {
  return BoardFromCamera(head.pan0_deg, head.tilt0_deg);
}
Vec3d Scene::UpInScan() const { return BoardFromScan().rotation().transpose() * Vec3d::UnitZ(); }

Vec3d DrapePoint(const Scene& scene, const Vec2d& p, double offset) {
  Vec2d q, n;
  const double e = internal::NearestOutlinePoint(scene.board, p, &q, &n);
  const GarmentGrid& g = scene.garment;
  if (e <= 0.0) {
    double h = g.HeightAt(p);
    if (!std::isfinite(h)) h = 0.0;
    return Vec3d(p.x(), p.y(), h + offset);
  }
  int ix, iy;
  const double t = g.CellOf(p, &ix, &iy) ? g.flat[g.Index(ix, iy)] : 0.0;
  const double r = scene.drape_radius, arc = 0.5 * kPi * r;
  if (e <= arc) {
    const double phi = e / r;
    const double along = r * std::sin(phi) + offset * std::sin(phi);
    const double z = (t - r) + r * std::cos(phi) + offset * std::cos(phi);
    return Vec3d(q.x() + n.x() * along, q.y() + n.y() * along, z);
  }
  const double along = r + offset;
  return Vec3d(q.x() + n.x() * along, q.y() + n.y() * along, t - r - (e - arc));
}

// ---------------------------------------------------------------------------------- Labels
void LabelOptions::Check() const {
  IRONKIT_CHECK_OPTION(label_fraction > 0 && label_fraction < 1, "LabelOptions.label_fraction",
                       label_fraction, "in (0, 1)");
  IRONKIT_CHECK_OPTION(min_wrinkle_height >= 0 && min_wrinkle_height < 0.1,
                       "LabelOptions.min_wrinkle_height", min_wrinkle_height, "in [0, 0.1) m");
}

LabelGrid ComputeLabelGrid(const Scene& scene, const LabelOptions& options) {
  options.Check();
  const GarmentGrid& g = scene.garment;
  const std::size_t cells = static_cast<std::size_t>(g.nx) * g.ny;
  IRONKIT_CHECK(g.mask.size() == cells && g.flat.size() == cells && g.height.size() == cells &&
                    g.wrinkle_id.size() == cells,
                "GarmentGrid arrays must have nx*ny = ", cells, " entries");
  LabelGrid out;
  out.label.assign(cells, 0);
  const int nw = static_cast<int>(scene.wrinkles.size());
  out.wrinkles.resize(nw);
  for (int w = 0; w < nw; ++w) out.wrinkles[w].id = w + 1;
  std::vector<std::uint8_t> top(cells, 0);
  for (int iy = 0; iy < g.ny; ++iy) {
    for (int ix = 0; ix < g.nx; ++ix) {
      const std::size_t i = g.Index(ix, iy);
      if (!g.mask[i] || !scene.board.Contains(g.CellCentre(ix, iy))) continue;
      top[i] = 1;
      ++out.garment_cells;
      const int w = g.wrinkle_id[i];
      if (w >= 1 && w <= nw) {
        double excess = g.height[i] - g.flat[i];
        out.wrinkles[w - 1].peak_height = std::max(out.wrinkles[w - 1].peak_height, excess);
      }
    }
  }
  for (auto& ws : out.wrinkles) {
    ws.visible = ws.peak_height >= options.min_wrinkle_height && ws.peak_height > 0;
    if (ws.visible) ++out.visible_wrinkles;
  }
  for (std::size_t i = 0; i < cells; ++i) {
    const int w = g.wrinkle_id[i];
    if (!top[i] || w < 1 || w > nw || !out.wrinkles[w - 1].visible) continue;
    if (g.height[i] - g.flat[i] >= options.label_fraction * out.wrinkles[w - 1].peak_height) {
      out.label[i] = static_cast<std::uint8_t>(w);
      ++out.wrinkles[w - 1].labelled_cells;
      ++out.labelled_cells;
    }
  }
  return out;
}

namespace {
// The board, its legs, the floor and the garment (every preset).
PointTruth ClassifyBoardAndGarment(const Scene& scene, const LabelGrid& labels, const Vec3d& p) {
  // Tolerances cover TSDF smoothing and residual depth noise (a few mm).
  constexpr double kTol = 0.008;
  const Board& b = scene.board;
  const GarmentGrid& g = scene.garment;
  PointTruth out;
  const Vec2d xy = p.head<2>();
  Vec2d q, n;
  const double e = internal::NearestOutlinePoint(b, xy, &q, &n);
  int ix, iy;
  int qx, qy;
  const double t = g.CellOf(q, &qx, &qy) ? g.flat[g.Index(qx, qy)] : 0.0;
  // On the top: the cloth (if the layout covers this cell) else the cover.
  if (e <= 0.0 && p.z() >= t - 0.5 * kTol - 0.003) {
    if (g.CellOf(xy, &ix, &iy) && g.mask[g.Index(ix, iy)] &&
        p.z() > g.height[g.Index(ix, iy)] - kTol) {
      out.surface = Surface::kGarment;
      out.label = labels.label.empty() ? 0 : labels.label[g.Index(ix, iy)];
      if (!g.structure_kind.empty()) out.structure = g.structure_kind[g.Index(ix, iy)];
      out.color = scene.garment_pattern.At(scene.LayoutUv(xy), scene.garment_color);
      return out;
    }
    if (p.z() > -kTol) {
      out.surface = Surface::kBoard;
      out.color = scene.cover_pattern.At(xy, b.cover_color);
      return out;
    }
  }
  // Near or beyond the edge, below the top: invert the drape to the layout point.
  if (e > -kTol) {
    const double r = scene.drape_radius;
    const double a = std::max(e, 0.0), bz = p.z() - (t - r);
    const double len = bz >= 0 ? r * std::clamp(std::atan2(a, bz), 0.0, 0.5 * kPi)
                               : 0.5 * kPi * r + (-bz);
    const Vec2d layout = q + n * len;
    // Household scenes have walls and furniture beside the board: the point must also lie at
    // the hanging cloth's distance from the edge (r sin(phi) on the bend, r below it).
    const bool near_cloth =
        !scene.household() ||
        std::abs(a - (bz >= 0 ? r * std::sin(std::clamp(std::atan2(a, bz), 0.0, 0.5 * kPi)) : r)) < 1.5 * kTol;
    if (near_cloth && len <= scene.drape_max + kTol && g.CellOf(layout, &ix, &iy) &&
        g.mask[g.Index(ix, iy)]) {
      out.surface = Surface::kGarment;
      out.color = scene.garment_pattern.At(scene.LayoutUv(layout), scene.garment_color);
      return out;
    }
    if (e < kTol && p.z() > -b.thickness - kTol) {
      out.surface = Surface::kBoard;
      out.color = b.cover_color;
      return out;
    }
  }
  for (const Board::Leg& leg : b.legs) {
    Vec3d ab = leg.bottom - leg.top;
    double s = std::clamp((p - leg.top).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    if ((leg.top + s * ab - p).norm() < leg.radius + kTol) {
      out.surface = Surface::kLeg;
      out.color = b.leg_color;
      return out;
    }
  }
  if (std::abs(p.z() + b.height) < 2 * kTol) {
    out.surface = Surface::kFloor;
    out.color = b.floor_color;
    return out;
  }
  if (p.z() > -b.thickness - kTol && e < kTol) {
    out.surface = Surface::kBoard;  // underside / frame
    out.color = b.cover_color;
  }
  return out;
}

}  // namespace

PointTruth ClassifyPoint(const Scene& scene, const LabelGrid& labels, const Vec3d& p) {
  const PointTruth base = ClassifyBoardAndGarment(scene, labels, p);
  if (!scene.household() || base.surface == Surface::kGarment) return base;
  // Objects on the board stand above its cover (whose points keep "board"); furniture.
  constexpr double kTol = 0.008;
  for (const SceneObject& o : scene.objects) {
    if (o.on_board && p.z() < 0.004) continue;
    for (const SceneObject::Part& part : o.parts)
      if (std::abs(part.SignedDistance(p)) < kTol) {
        PointTruth out;
        out.surface = o.on_board ? Surface::kObject : Surface::kFurniture;
        out.color = o.color;
        return out;
      }
  }
  if (base.surface == Surface::kBoard || base.surface == Surface::kLeg) return base;
  for (const Wall& w : scene.walls)
    if (std::abs(w.Distance(p.head<2>())) < kTol && p.z() < w.top + kTol) {
      PointTruth out;
      out.surface = Surface::kWall;
      out.color = w.color;
      return out;
    }
  return base;
}

void LabelScan(const Scene& scene, const Eigen::Isometry3d& board_from_scan,
               const LabelOptions& options, Scan* scan) {
  IRONKIT_CHECK(scan != nullptr, "LabelScan: scan must not be null");
  const LabelGrid labels = ComputeLabelGrid(scene, options);
  const std::size_t nv = std::max(scan->input_vertex_count, scan->points.size());
  std::vector<double> label(nv, 0.0), garment(nv, 0.0), structure(nv, 0.0);
  for (std::size_t i = 0; i < scan->points.size(); ++i) {
    const std::size_t v = scan->input_index.size() == scan->points.size() ? scan->input_index[i] : i;
    const Vec3d p = board_from_scan * scan->points[i].cast<double>();
    const PointTruth truth = ClassifyPoint(scene, labels, p);
    garment[v] = truth.surface == Surface::kGarment ? 1.0 : 0.0;
    label[v] = truth.label;
    structure[v] = truth.structure;
  }
  scan->vertex_properties["label"] = std::move(label);
  scan->vertex_properties["garment"] = std::move(garment);
  // Which garment vertices lie on a layer, seam or button (only for garments with structure).
  if (!scene.structure.empty()) scan->vertex_properties["structure"] = std::move(structure);
}

void PressFlat(GarmentGrid* g, const Vec2d& centre, double yaw, const Vec2d& half,
               double keep_fraction) {
  IRONKIT_CHECK(g != nullptr, "PressFlat: garment must not be null");
  IRONKIT_CHECK_OPTION(keep_fraction >= 0 && keep_fraction <= 1, "PressFlat keep_fraction",
                       keep_fraction, "in [0, 1]");
  IRONKIT_CHECK_OPTION(half.x() >= 0 && half.y() >= 0, "PressFlat half_extents",
                       half.transpose(), ">= 0");
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double reach = half.norm();
  int x0, y0, x1, y1;
  // Clamp the bounding box of the rectangle to the grid.
  auto clampi = [](double v, int hi) { return std::clamp(static_cast<int>(std::floor(v)), 0, hi); };
  x0 = clampi((centre.x() - reach - g->origin.x()) / g->cell, g->nx - 1);
  x1 = clampi((centre.x() + reach - g->origin.x()) / g->cell + 1, g->nx - 1);
  y0 = clampi((centre.y() - reach - g->origin.y()) / g->cell, g->ny - 1);
  y1 = clampi((centre.y() + reach - g->origin.y()) / g->cell + 1, g->ny - 1);
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      const Vec2d d = g->CellCentre(ix, iy) - centre;
      const double u = c * d.x() + s * d.y(), v = -s * d.x() + c * d.y();
      if (std::abs(u) > half.x() || std::abs(v) > half.y()) continue;
      const std::size_t i = g->Index(ix, iy);
      const float excess = g->height[i] - g->flat[i];
      if (excess > 0) g->height[i] = g->flat[i] + static_cast<float>(keep_fraction) * excess;
    }
  }
}

}  // namespace ironkit::synth
