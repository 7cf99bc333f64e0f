// Household scenes (preset "household"): colour patterns, walls, furniture, objects on the
// board, a free sensor pose and the per-scan export plan (see scene.h). The base scene (board,
// garment, wrinkles) comes from MakeScene like every preset; MakeHouseholdExtras adds the rest.
#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "synth/internal.h"
#include "synth/scene.h"

namespace ironkit::synth {
namespace {
constexpr double kPi = 3.14159265358979323846;
using internal::Rng;

double Frac(double x) { return x - std::floor(x); }
long Floor(double x) { return static_cast<long>(std::floor(x)); }
std::size_t Mod(long k, std::size_t n) {
  const long m = k % static_cast<long>(n);
  return static_cast<std::size_t>(m < 0 ? m + static_cast<long>(n) : m);
}
// A uniform value in [0, 1) from a hash of (seed, i, j, k).
double Hash01(std::uint64_t seed, long i, long j, std::uint64_t k) {
  return static_cast<double>(internal::MixSeed(seed ^ (k * 0x9E3779B97F4A7C15ull),
                                               static_cast<std::uint64_t>(i),
                                               static_cast<std::uint64_t>(j)) >> 11) * 0x1.0p-53;
}

Eigen::Matrix3d LinkFromOptical() {
  Eigen::Matrix3d m;  // the head model's: optical x = -link y, optical y = -link z, z = link x
  m << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return m;
}

int ColorDistance(const Rgb& a, const Rgb& b) {
  return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]);
}

// Accent colours of prints and stripes.
const Rgb kAccents[] = {{235, 235, 230}, {25, 30, 40},   {180, 30, 40},  {30, 60, 140},
                        {240, 200, 40},  {40, 120, 70},  {230, 120, 150}, {120, 70, 150},
                        {230, 130, 40},  {120, 170, 220}, {90, 90, 95},   {200, 180, 150}};
const Rgb kCoverAccents[] = {{120, 150, 190}, {190, 120, 130}, {150, 170, 140},
                             {235, 235, 232}, {110, 110, 115}, {200, 170, 110}};
const Rgb kWallColors[] = {{236, 234, 226}, {226, 216, 192}, {204, 204, 200},
                           {192, 206, 216}, {182, 196, 172}, {214, 200, 186}};

Rgb PickAccent(Rng* rng, const Rgb* palette, int count, const std::vector<Rgb>& avoid) {
  Rgb best = palette[0];
  for (int attempt = 0; attempt < 20; ++attempt) {
    const Rgb c = palette[rng->Int(0, count - 1)];
    bool ok = true;
    for (const Rgb& a : avoid) ok = ok && ColorDistance(c, a) > 90;
    best = c;
    if (ok) break;
  }
  return best;
}

Pattern MakePattern(Rng* rng, const Rgb& ground, const Rgb* palette, int count, bool cover) {
  Pattern p;
  const double r = rng->Uniform();
  p.kind = cover ? (r < 0.45 ? Pattern::Kind::kStripes : r < 0.7 ? Pattern::Kind::kChecks
                                                       : r < 0.85 ? Pattern::Kind::kDots
                                                                  : Pattern::Kind::kPrint)
                 : (r < 0.4 ? Pattern::Kind::kStripes : r < 0.6 ? Pattern::Kind::kChecks
                                                      : r < 0.8 ? Pattern::Kind::kDots
                                                                : Pattern::Kind::kPrint);
  p.colors.push_back(ground);
  const int accents = rng->Uniform() < 0.4 ? 2 : 1;
  for (int k = 0; k < accents; ++k) p.colors.push_back(PickAccent(rng, palette, count, p.colors));
  p.angle_rad = rng->Uniform(0.0, kPi);
  p.seed = rng->Next();
  switch (p.kind) {
    case Pattern::Kind::kStripes: p.period = rng->Uniform(0.008, 0.05); p.duty = rng->Uniform(0.25, 0.6); break;
    case Pattern::Kind::kChecks: p.period = rng->Uniform(0.02, 0.07); p.duty = rng->Uniform(0.15, 0.4); break;
    case Pattern::Kind::kDots: p.period = rng->Uniform(0.015, 0.045); p.duty = rng->Uniform(0.5, 0.9); break;
    case Pattern::Kind::kPrint: p.period = rng->Uniform(0.03, 0.08); p.duty = rng->Uniform(0.6, 1.0); break;
    case Pattern::Kind::kSolid: break;
  }
  return p;
}

// A camera at eye looking at target, image x level (to the right), rolled by roll_rad.
Eigen::Isometry3d LookAt(const Vec3d& eye, const Vec3d& target, double roll_rad) {
  const Vec3d z = (target - eye).normalized();
  Vec3d x = z.cross(Vec3d::UnitZ());
  if (x.norm() < 1e-6) x = Vec3d::UnitX();
  x.normalize();
  Vec3d y = z.cross(x);
  const double c = std::cos(roll_rad), s = std::sin(roll_rad);
  const Vec3d xr = c * x + s * y, yr = -s * x + c * y;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = xr;
  t.linear().col(1) = yr;
  t.linear().col(2) = z;
  t.translation() = eye;
  return t;
}

// Footprint sample points of a box part (board xy), its outline and interior.
std::vector<Vec2d> Footprint(const Vec2d& centre, double yaw, double hx, double hy, int n = 7) {
  std::vector<Vec2d> out;
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double u = hx * (2.0 * i / (n - 1) - 1.0), v = hy * (2.0 * j / (n - 1) - 1.0);
      out.emplace_back(centre.x() + c * u - s * v, centre.y() + s * u + c * v);
    }
  return out;
}

bool InsideRotatedRect(const Vec2d& p, const Vec2d& centre, double yaw, double hx, double hy) {
  const Vec2d d = p - centre;
  const double u = std::cos(yaw) * d.x() + std::sin(yaw) * d.y();
  const double v = -std::sin(yaw) * d.x() + std::cos(yaw) * d.y();
  return std::abs(u) <= hx && std::abs(v) <= hy;
}

struct Footprint2d {
  Vec2d centre;
  double yaw, hx, hy;
};

// Where floor furniture may stand: clear of the board (and its drape), inside the room, away
// from the camera and from the furniture already placed.
bool FloorSpotFree(const Scene& scene, const std::vector<Footprint2d>& placed, const Vec2d& eye,
                   const Footprint2d& f, bool against_wall) {
  const Board& b = scene.board;
  for (const Vec2d& p : Footprint(f.centre, f.yaw, f.hx, f.hy, 9)) {
    if (std::abs(p.x()) < 0.5 * b.length + 0.05 && std::abs(p.y()) < b.tail_half_width + 0.05) return false;
    for (const Wall& w : scene.walls)
      if (w.Distance(p) < (against_wall ? -0.002 : 0.01)) return false;
    for (const Footprint2d& o : placed)
      if (InsideRotatedRect(p, o.centre, o.yaw, o.hx + 0.01, o.hy + 0.01)) return false;
    if ((p - eye).norm() < 0.3) return false;
  }
  return true;
}

SceneObject::Part BoxPart(const Vec2d& xy, double yaw, double hx, double hy, double z0, double z1) {
  SceneObject::Part p;
  p.centre = Vec3d(xy.x(), xy.y(), 0.5 * (z0 + z1));
  p.yaw = yaw;
  p.half = Vec3d(hx, hy, 0.5 * (z1 - z0));
  return p;
}
SceneObject::Part CylinderPart(const Vec2d& xy, double radius, double z0, double z1) {
  SceneObject::Part p;
  p.cylinder = true;
  p.centre = Vec3d(xy.x(), xy.y(), 0.5 * (z0 + z1));
  p.half = Vec3d(radius, radius, 0.5 * (z1 - z0));
  return p;
}

// A spot on the board top for an object of footprint (hx, hy): inside the outline and clear of
// the garment layout by `clearance`.
bool BoardSpotFree(const Scene& scene, const Vec2d& c, double yaw, double hx, double hy,
                   double clearance) {
  for (const Vec2d& p : Footprint(c, yaw, hx, hy, 7)) {
    Vec2d q, n;
    if (internal::NearestOutlinePoint(scene.board, p, &q, &n) > -0.01) return false;
  }
  const GarmentGrid& g = scene.garment;
  const double reach = std::hypot(hx, hy) + clearance;
  int x0, y0, x1, y1;
  if (!g.CellOf(c - Vec2d(reach, reach), &x0, &y0) || !g.CellOf(c + Vec2d(reach, reach), &x1, &y1)) return false;
  for (int iy = y0; iy <= y1; iy += 2)
    for (int ix = x0; ix <= x1; ix += 2) {
      if (!g.mask[g.Index(ix, iy)]) continue;
      if (InsideRotatedRect(g.CellCentre(ix, iy), c, yaw, hx + clearance, hy + clearance)) return false;
    }
  return true;
}

}  // namespace

// ------------------------------------------------------------------------------- Pattern
const char* ToString(Pattern::Kind kind) {
  switch (kind) {
    case Pattern::Kind::kSolid: return "solid";
    case Pattern::Kind::kStripes: return "stripes";
    case Pattern::Kind::kChecks: return "checks";
    case Pattern::Kind::kDots: return "dots";
    case Pattern::Kind::kPrint: return "print";
  }
  return "unknown";
}

Rgb Pattern::At(const Vec2d& p, const Rgb& fallback) const {
  if (kind == Kind::kSolid || colors.empty() || period <= 0) return fallback;
  const std::size_t n = colors.size();
  if (n == 1) return colors[0];
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  const double a = (c * p.x() + s * p.y()) / period, b = (-s * p.x() + c * p.y()) / period;
  switch (kind) {
    case Kind::kStripes:
      return Frac(a) < duty ? colors[1 + Mod(Floor(a), n - 1)] : colors[0];
    case Kind::kChecks: {
      const bool in_a = Frac(a) < duty, in_b = Frac(b) < duty;
      if (in_a && in_b) return colors[n - 1];
      if (in_a || in_b) return colors[1];
      return colors[0];
    }
    case Kind::kDots: {
      const long i = Floor(a), j = Floor(b);
      const double ox = 0.25 + 0.5 * Hash01(seed, i, j, 1), oy = 0.25 + 0.5 * Hash01(seed, i, j, 2);
      const double r = 0.25 * duty * (0.6 + 0.4 * Hash01(seed, i, j, 3));
      if (std::hypot(Frac(a) - ox, Frac(b) - oy) < r)
        return colors[1 + static_cast<std::size_t>(Hash01(seed, i, j, 4) * (n - 1)) % (n - 1)];
      return colors[0];
    }
    case Kind::kPrint: {  // overlapping elliptic blobs of every accent colour (a floral-ish print)
      const long i0 = Floor(a), j0 = Floor(b);
      for (long i = i0 - 1; i <= i0 + 1; ++i)
        for (long j = j0 - 1; j <= j0 + 1; ++j)
          for (std::uint64_t k = 0; k < 2; ++k) {
            const double ox = i + Hash01(seed, i, j, 10 + k), oy = j + Hash01(seed, i, j, 20 + k);
            const double r = 0.35 * duty * (0.4 + 0.6 * Hash01(seed, i, j, 30 + k));
            const double e = 0.5 + Hash01(seed, i, j, 40 + k), th = kPi * Hash01(seed, i, j, 50 + k);
            const double dx = a - ox, dy = b - oy;
            const double u = std::cos(th) * dx + std::sin(th) * dy, v = -std::sin(th) * dx + std::cos(th) * dy;
            if (u * u / (e * e) + v * v * e * e < r * r)
              return colors[1 + static_cast<std::size_t>(Hash01(seed, i, j, 60 + k) * (n - 1)) % (n - 1)];
          }
      return colors[0];
    }
    case Kind::kSolid: break;
  }
  return fallback;
}

const char* ToString(SceneObject::Kind kind) {
  switch (kind) {
    case SceneObject::Kind::kTable: return "table";
    case SceneObject::Kind::kShelf: return "shelf";
    case SceneObject::Kind::kClutterBox: return "clutter_box";
    case SceneObject::Kind::kIron: return "iron";
    case SceneObject::Kind::kBottle: return "bottle";
  }
  return "unknown";
}

const char* ToString(Surface surface) {
  switch (surface) {
    case Surface::kNone: return "none";
    case Surface::kFloor: return "floor";
    case Surface::kBoard: return "board";
    case Surface::kLeg: return "leg";
    case Surface::kGarment: return "garment";
    case Surface::kWall: return "wall";
    case Surface::kFurniture: return "furniture";
    case Surface::kObject: return "object";
  }
  return "unknown";
}

double SceneObject::Part::SignedDistance(const Vec3d& p) const {
  const Vec3d d = p - centre;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double u = c * d.x() + s * d.y(), v = -s * d.x() + c * d.y();
  if (cylinder) {
    const double qr = std::hypot(u, v) - half.x(), qz = std::abs(d.z()) - half.z();
    const double out = std::hypot(std::max(qr, 0.0), std::max(qz, 0.0));
    return out + std::min(std::max(qr, qz), 0.0);
  }
  const Vec3d q(std::abs(u) - half.x(), std::abs(v) - half.y(), std::abs(d.z()) - half.z());
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

Vec2d Scene::LayoutUv(const Vec2d& p) const {
  const double yaw = garment_yaw_deg * kPi / 180.0, c = std::cos(yaw), s = std::sin(yaw);
  const Vec2d d = p - garment_centre;
  return Vec2d(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
}

void PlaceFreeCamera(const Eigen::Isometry3d& board_from_camera, Scene* scene) {
  IRONKIT_CHECK(scene != nullptr, "PlaceFreeCamera: scene must not be null");
  IRONKIT_CHECK(std::abs(board_from_camera.rotation().determinant() - 1.0) < 1e-6,
                "PlaceFreeCamera: board_from_camera must be a proper rotation");
  scene->head.tilt_offset = 0.0;
  scene->head.camera_offset = Vec3d::Zero();
  scene->head.pan0_deg = 0.0;
  scene->head.tilt0_deg = 0.0;
  Eigen::Isometry3d neck = scene->robot_from_board * board_from_camera;
  neck.linear() = neck.linear() * LinkFromOptical().transpose();
  scene->head.robot_from_neck = neck;
}

namespace internal {

void MakeHouseholdExtras(Scene* scene, Rng* rng) {
  Scene& s = *scene;
  Board& b = s.board;
  const double H = b.height;
  // 1. Patterns: half of the garments printed / striped, a third of the covers.
  if (rng->Uniform() < 0.5)
    s.garment_pattern = MakePattern(rng, s.garment_color, kAccents, static_cast<int>(std::size(kAccents)), false);
  if (rng->Uniform() < 0.35)
    s.cover_pattern = MakePattern(rng, b.cover_color, kCoverAccents, static_cast<int>(std::size(kCoverAccents)), true);

  // 2. Sensor: a random pose looking at the garment, mostly from the board's front (-y) side,
  // sometimes from its tail end.
  const Vec2d target = s.garment_centre + Vec2d(rng->Uniform(-0.06, 0.06), rng->Uniform(-0.04, 0.04));
  const bool from_tail = rng->Uniform() < 0.2;
  const double az = (from_tail ? 180.0 + rng->Uniform(-25.0, 25.0) : -90.0 + rng->Uniform(-40.0, 40.0)) * kPi / 180.0;
  const double el = rng->Uniform(35.0, 72.0) * kPi / 180.0;
  const double dist = rng->Uniform(0.85, 1.4);
  const double roll = rng->Uniform(-8.0, 8.0) * kPi / 180.0;
  const Vec3d eye(target.x() + dist * std::cos(el) * std::cos(az),
                  target.y() + dist * std::cos(el) * std::sin(az), dist * std::sin(el));
  PlaceFreeCamera(LookAt(eye, Vec3d(target.x(), target.y(), 0.0), roll), &s);
  const Vec2d eye_xy = eye.head<2>();

  // 3. Walls: behind the board (often touching its back edge) and at one end.
  const std::vector<Vec2d> outline = b.Outline(256);
  auto add_wall = [&](const std::string& side, Vec2d normal, double distance) {
    normal.normalize();
    double min_n = 1e9;
    for (const Vec2d& q : outline) min_n = std::min(min_n, normal.dot(q));
    Wall w;
    w.side = side;
    w.normal = normal;
    // The camera must stay in the room: push the wall back when it would stand behind it.
    const double eye_gap = normal.dot(eye_xy) - (min_n - distance);
    if (eye_gap < 0.25) distance += 0.25 - eye_gap;
    w.distance = distance;
    w.point = (min_n - distance) * normal;
    w.top = 1.5;
    w.color = kWallColors[rng->Int(0, static_cast<int>(std::size(kWallColors)) - 1)];
    s.walls.push_back(w);
  };
  if (rng->Uniform() < 0.75) {
    const double d = rng->Uniform() < 0.3 ? 0.0 : rng->Uniform(0.02, 0.6);
    const double yaw = rng->Uniform(-8.0, 8.0) * kPi / 180.0;
    add_wall("back", Vec2d(std::sin(yaw), -std::cos(yaw)), d);
  }
  if (rng->Uniform() < 0.4) {
    const bool tail = !from_tail && rng->Uniform() < 0.5;
    const double d = rng->Uniform() < 0.25 ? 0.0 : rng->Uniform(0.02, 0.5);
    const double yaw = rng->Uniform(-8.0, 8.0) * kPi / 180.0;
    add_wall(tail ? "tail" : "nose", tail ? Vec2d(std::cos(yaw), std::sin(yaw)) : Vec2d(-std::cos(yaw), std::sin(yaw)), d);
  }
  // The cloth cannot hang through a wall that touches the board: cut its layout there.
  if (!s.walls.empty()) {
    GarmentGrid& g = s.garment;
    for (int iy = 0; iy < g.ny; ++iy)
      for (int ix = 0; ix < g.nx; ++ix) {
        const std::size_t i = g.Index(ix, iy);
        if (!g.mask[i]) continue;
        const Vec2d p = g.CellCentre(ix, iy);
        if (b.Contains(p)) continue;
        const Vec3d d = DrapePoint(s, p, 0.0);
        for (const Wall& w : s.walls)
          if (w.Distance(d.head<2>()) < 0.012) g.mask[i] = 0;
      }
  }

  // 4. Furniture with horizontal tops near the board's height.
  std::vector<Footprint2d> placed;
  const Wall* back = nullptr;
  for (const Wall& w : s.walls)
    if (w.side == "back") back = &w;
  auto floor_spot = [&](double hx, double hy, Footprint2d* f) {
    for (int attempt = 0; attempt < 200; ++attempt) {
      const double r = rng->Uniform(), gap = rng->Uniform(0.06, 0.35);
      const double yaw = rng->Uniform(-12.0, 12.0) * kPi / 180.0;
      Vec2d c;
      if (r < 0.35) c = Vec2d(0.5 * b.length + gap + hx, rng->Uniform(-0.3, 0.3));
      else if (r < 0.7) c = Vec2d(-0.5 * b.length - gap - hx, rng->Uniform(-0.3, 0.3));
      else c = Vec2d(rng->Uniform(-0.5, 0.5), b.tail_half_width + gap + hy);
      *f = Footprint2d{c, yaw, hx, hy};
      if (FloorSpotFree(s, placed, eye_xy, *f, false)) return true;
    }
    return false;
  };
  const bool want_table = rng->Uniform() < 0.55, want_shelf = rng->Uniform() < 0.4;
  bool want_box = rng->Uniform() < 0.5;
  if (!want_table && !want_shelf) want_box = true;
  const SceneObject* table = nullptr;
  if (want_table) {
    const double hx = rng->Uniform(0.25, 0.45), hy = rng->Uniform(0.22, 0.35);
    Footprint2d f;
    if (floor_spot(hx, hy, &f)) {
      SceneObject o;
      o.kind = SceneObject::Kind::kTable;
      o.top_z = rng->Uniform(-0.10, 0.05);
      const Rgb woods[] = {{150, 110, 70}, {120, 85, 55}, {226, 224, 218}, {45, 45, 48}};
      o.color = woods[rng->Int(0, 3)];
      o.parts.push_back(BoxPart(f.centre, f.yaw, hx, hy, o.top_z - 0.03, o.top_z));
      for (double su : {-1.0, 1.0})
        for (double sv : {-1.0, 1.0}) {
          const double u = su * (hx - 0.04), v = sv * (hy - 0.04);
          const Vec2d leg = f.centre + Vec2d(std::cos(f.yaw) * u - std::sin(f.yaw) * v,
                                             std::sin(f.yaw) * u + std::cos(f.yaw) * v);
          o.parts.push_back(BoxPart(leg, f.yaw, 0.02, 0.02, -H, o.top_z - 0.03));
        }
      s.objects.push_back(o);
      placed.push_back(f);
      table = &s.objects.back();
    }
  }
  if (want_shelf) {
    const double hx = rng->Uniform(0.25, 0.5), hy = rng->Uniform(0.14, 0.2);
    Footprint2d f{};
    bool ok = false;
    if (back != nullptr) {  // a cabinet against the back wall
      const Vec2d along(-back->normal.y(), back->normal.x());
      for (int attempt = 0; attempt < 40 && !ok; ++attempt) {
        const Vec2d c = back->point + back->normal * (hy + 0.001) + along * rng->Uniform(-1.2, 1.2);
        f = Footprint2d{c, std::atan2(along.y(), along.x()), hx, hy};
        ok = FloorSpotFree(s, placed, eye_xy, f, true);
      }
    }
    if (!ok) ok = floor_spot(hx, hy, &f);
    if (ok) {
      SceneObject o;
      o.kind = SceneObject::Kind::kShelf;
      o.top_z = rng->Uniform(-0.15, 0.10);
      const Rgb shelves[] = {{232, 230, 224}, {160, 120, 80}, {130, 130, 135}};
      o.color = shelves[rng->Int(0, 2)];
      o.parts.push_back(BoxPart(f.centre, f.yaw, hx, hy, -H, o.top_z));
      s.objects.push_back(o);
      placed.push_back(f);
      table = nullptr;  // the pointer may have moved with the vector
    }
  }
  for (const SceneObject& o : s.objects)
    if (o.kind == SceneObject::Kind::kTable) table = &o;
  if (want_box) {
    const double hx = rng->Uniform(0.14, 0.24), hy = rng->Uniform(0.12, 0.2);
    const Rgb boxes[] = {{175, 135, 90}, {160, 122, 80}, {70, 110, 170}, {200, 60, 50}, {235, 235, 235}};
    SceneObject o;
    o.kind = SceneObject::Kind::kClutterBox;
    o.color = boxes[rng->Int(0, 4)];
    bool ok = false;
    if (table != nullptr && table->top_z < -0.02 && rng->Uniform() < 0.5) {  // on the table
      const SceneObject::Part& top = table->parts.front();
      const double h = rng->Uniform(0.06, std::max(0.07, 0.08 - table->top_z));
      const double u = rng->Uniform(-1.0, 1.0) * std::max(0.0, top.half.x() - hx);
      const double v = rng->Uniform(-1.0, 1.0) * std::max(0.0, top.half.y() - hy);
      const Vec2d c = top.centre.head<2>() + Vec2d(std::cos(top.yaw) * u - std::sin(top.yaw) * v,
                                                   std::sin(top.yaw) * u + std::cos(top.yaw) * v);
      const double yaw = top.yaw + rng->Uniform(-0.3, 0.3);
      o.top_z = table->top_z + h;
      o.parts.push_back(BoxPart(c, yaw, std::min(hx, top.half.x()), std::min(hy, top.half.y()), table->top_z, o.top_z));
      ok = true;
    } else {
      Footprint2d f;
      if (floor_spot(hx, hy, &f)) {
        o.top_z = rng->Uniform(-0.15, 0.05);
        o.parts.push_back(BoxPart(f.centre, f.yaw, hx, hy, -H, o.top_z));
        placed.push_back(f);
        ok = true;
      }
    }
    if (ok) s.objects.push_back(o);
  }

  // 5. Objects standing on the board, clear of the garment: an iron and/or a bottle.
  auto board_spot = [&](double hx, double hy, double yaw_spread, Vec2d* c, double* yaw) {
    for (int attempt = 0; attempt < 300; ++attempt) {
      *c = Vec2d(rng->Uniform(-0.5 * b.length, 0.5 * b.length), rng->Uniform(-b.tail_half_width, b.tail_half_width));
      *yaw = rng->Uniform(-yaw_spread, yaw_spread);
      if (BoardSpotFree(s, *c, *yaw, hx, hy, 0.025)) return true;
    }
    return false;
  };
  if (rng->Uniform() < 0.6) {
    const bool upright = rng->Uniform() < 0.5;
    const Rgb irons[] = {{235, 235, 240}, {60, 90, 170}, {120, 70, 140}, {70, 70, 75}};
    SceneObject o;
    o.kind = SceneObject::Kind::kIron;
    o.on_board = true;
    o.color = irons[rng->Int(0, 3)];
    Vec2d c;
    double yaw;
    if (upright) {  // standing on its heel: tall and compact
      if (board_spot(0.045, 0.065, 0.4, &c, &yaw)) {
        o.top_z = 0.25;
        o.parts.push_back(BoxPart(c, yaw, 0.04, 0.06, 0.0, 0.25));
        o.parts.push_back(BoxPart(c + Vec2d(std::cos(yaw), std::sin(yaw)) * 0.055, yaw, 0.018, 0.015, 0.05, 0.2));
        s.objects.push_back(o);
      }
    } else if (board_spot(0.125, 0.06, 0.35, &c, &yaw)) {  // lying on its soleplate
      o.top_z = 0.13;
      o.parts.push_back(BoxPart(c, yaw, 0.125, 0.06, 0.0, 0.07));
      o.parts.push_back(BoxPart(c, yaw, 0.07, 0.016, 0.06, 0.13));
      s.objects.push_back(o);
    }
  }
  if (rng->Uniform() < 0.45) {
    const double r = rng->Uniform(0.028, 0.045), h = rng->Uniform(0.17, 0.28);
    const Rgb bottles[] = {{60, 120, 200}, {60, 150, 90}, {235, 235, 235}, {200, 50, 60}};
    Vec2d c;
    double yaw;
    if (board_spot(r, r, 0.0, &c, &yaw)) {
      SceneObject o;
      o.kind = SceneObject::Kind::kBottle;
      o.on_board = true;
      o.color = bottles[rng->Int(0, 3)];
      o.top_z = h + 0.05;
      o.parts.push_back(CylinderPart(c, r, 0.0, h));
      o.parts.push_back(CylinderPart(c, 0.013, h, h + 0.05));
      s.objects.push_back(o);
    }
  }

  // 6. How this scan is exported.
  s.export_up = rng->Uniform() < 0.6;
  s.export_color = rng->Uniform() < 0.75;
  s.export_normals = rng->Uniform() < 0.5;
}

}  // namespace internal
}  // namespace ironkit::synth
