// Garment structure: the layers, seams and buttons that make a real garment's surface uneven
// without being wrinkles (collars, plackets, pockets, waistbands, hems, folded sleeves). The
// relief is part of the garment's unwrinkled surface (GarmentGrid::flat), so the labelling rule
// (height - flat) never marks it; see scene.h.
#include <algorithm>
#include <cmath>
#include <limits>

#include "synth/internal.h"
#include "synth/scene.h"

namespace ironkit::synth {
namespace {
constexpr double kPi = 3.14159265358979323846;
using internal::Rng;

// Width of the ramp where a cloth layer ends (the cloth bends over the layer's edge within a
// few of its own thicknesses): 3 mm, centred on the part's outline.
constexpr double kEdgeRamp = 0.003;  // m
// A cell belongs to a part (structure_kind) where that part's relief exceeds this.
constexpr double kKindRelief = 0.0003;  // m

double Smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}
double RaisedCosine(double d, double half) {
  return d >= half ? 0.0 : 0.5 * (1.0 + std::cos(kPi * d / half));
}

// Signed distance of p to a closed polygon (negative inside; even-odd rule).
double PolygonSignedDistance(const std::vector<Vec2d>& poly, const Vec2d& p) {
  double best = std::numeric_limits<double>::infinity();
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2d &a = poly[j], &b = poly[i];
    const Vec2d ab = b - a;
    const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * ab - p).norm());
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < ab.x() * (p.y() - a.y()) / ab.y() + a.x()) inside = !inside;
  }
  return inside ? -best : best;
}

std::vector<Vec2d> Rect(double u0, double u1, double v0, double v1) {
  return {{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}};
}
std::vector<Vec2d> Disc(const Vec2d& c, double r, int sides = 48) {
  std::vector<Vec2d> out;
  for (int k = 0; k < sides; ++k) out.push_back(c + r * Vec2d(std::cos(2 * kPi * k / sides), std::sin(2 * kPi * k / sides)));
  return out;
}

GarmentPart Layer(const std::string& name, std::vector<Vec2d> outline, double layers, double seam_inset,
                  Rng* rng) {
  GarmentPart p;
  p.kind = StructureKind::kLayer;
  p.name = name;
  p.outline = std::move(outline);
  p.layers = layers;
  p.seam_inset = seam_inset;
  // A stitched seam: the stitches pull the layers together either side of a ridge of 1-2 mm.
  p.height = rng->Uniform(0.001, 0.002);
  p.width = rng->Uniform(0.004, 0.007);
  return p;
}
GarmentPart Seam(const std::string& name, std::vector<Vec2d> line, Rng* rng) {
  GarmentPart p;
  p.kind = StructureKind::kSeam;
  p.name = name;
  p.outline = std::move(line);
  p.height = rng->Uniform(0.001, 0.002);
  p.width = rng->Uniform(0.004, 0.008);
  return p;
}
GarmentPart Button(const Vec2d& centre, Rng* rng) {
  GarmentPart p;
  p.kind = StructureKind::kButton;
  p.name = "button";
  p.outline = {centre};
  p.height = rng->Uniform(0.002, 0.003);
  p.width = rng->Uniform(0.010, 0.015);
  return p;
}

// Hems along a rectangle's four sides (towels, dishcloths, patches): double-folded bands of
// width hw, stitched 3 mm inside their inner edge; the corners overlap (four layers there, as
// on a real mitred-less hem).
void AddFourHems(double a, double b, double hw, double layers, Rng* rng, std::vector<GarmentPart>* parts) {
  const double out = 0.05;
  parts->push_back(Layer("hem", Rect(a - hw, a + out, -b - out, b + out), layers, 0.003, rng));
  parts->push_back(Layer("hem", Rect(-a - out, -a + hw, -b - out, b + out), layers, 0.003, rng));
  parts->push_back(Layer("hem", Rect(-a - out, a + out, b - hw, b + out), layers, 0.003, rng));
  parts->push_back(Layer("hem", Rect(-a - out, a + out, -b - out, -b + hw), layers, 0.003, rng));
}

// Shirt / polo / t-shirt (the t-shirt outline: neck opening of radius 0.075 m at u = +a, body
// |u| <= a, |v| <= b, sleeves for u in [a - 0.17, a - 0.01] up to |v| = b + 0.15).
void ShirtParts(GarmentType type, double a, double b, bool sleeves, Rng* rng, std::string* style,
                std::vector<GarmentPart>* parts) {
  constexpr double kNeck = 0.075;
  const bool knit = type == GarmentType::kTShirt;
  *style = knit ? "tshirt" : rng->Uniform() < 0.5 ? "polo" : "shirt";
  const Vec2d neck(a, 0.0);
  if (knit) {  // a ribbed neckband, folded: 2 layers
    parts->push_back(Layer("neckband", Disc(neck, kNeck + rng->Uniform(0.012, 0.02)), 2, 0.004, rng));
  } else {     // collar + under collar + stand lying flat: 3 layers
    parts->push_back(Layer("collar", Disc(neck, kNeck + rng->Uniform(0.035, 0.05)), 3, 0.005, rng));
    const bool polo = *style == "polo";
    const double pw = rng->Uniform(0.025, 0.035);
    const double len = polo ? rng->Uniform(0.12, 0.17) : 2 * a - kNeck;
    const double u_top = a - kNeck + 0.01, u_bottom = std::max(-a - 0.05, a - kNeck - len);
    parts->push_back(Layer("placket", Rect(u_bottom, u_top, -0.5 * pw, 0.5 * pw), 2, 0.004, rng));
    const int buttons = polo ? rng->Int(2, 3) : rng->Int(5, 7);
    const double first = a - kNeck - 0.018;
    const double spacing = polo ? (len - 0.03) / std::max(1, buttons - 1) * 0.9 : (2 * a - kNeck - 0.06) / (buttons - 1);
    for (int k = 0; k < buttons; ++k) {
      const double u = first - k * spacing;
      if (u > -a + 0.03) parts->push_back(Button(Vec2d(u, 0.0), rng));
    }
    if (*style == "shirt" && rng->Uniform() < 0.7) {  // chest pocket with a hemmed top
      const double side = rng->Uniform() < 0.5 ? 1.0 : -1.0, v0 = side * 0.05, v1 = side * 0.16;
      const double u1 = a - 0.115, u0 = u1 - rng->Uniform(0.11, 0.14);
      parts->push_back(Layer("pocket", Rect(u0, u1, std::min(v0, v1), std::max(v0, v1)), 1, 0.003, rng));
      parts->push_back(Layer("pocket_hem", Rect(u1 - 0.022, u1, std::min(v0, v1), std::max(v0, v1)), 1, -1, rng));
    }
  }
  const double hw = rng->Uniform(0.015, 0.025);
  parts->push_back(Layer("hem", Rect(-a - 0.05, -a + hw, -b - 0.3, b + 0.3), 2, 0.004, rng));
  for (double s : {-1.0, 1.0}) {
    if (sleeves) {
      const double tip = b + 0.15, shw = rng->Uniform(0.015, 0.025);
      parts->push_back(Layer("sleeve_hem", s > 0 ? Rect(a - 0.2, a + 0.02, tip - shw, tip + 0.05)
                                                 : Rect(a - 0.2, a + 0.02, -tip - 0.05, -tip + shw),
                             2, 0.004, rng));
      parts->push_back(Seam("armhole_seam", {Vec2d(a - 0.17, s * b), Vec2d(a, s * b)}, rng));
    } else {
      // The sleeve folded back over the body: a tube (2 layers) from the shoulder inwards, its
      // hem band (2 more) at the inner end; the fold itself is the body's side edge.
      const double in = rng->Uniform(0.10, 0.14), drop = rng->Uniform(0.02, 0.06);
      const Vec2d p0(a - 0.01, s * (b + 0.01)), p1(a - 0.18, s * (b + 0.01));
      const Vec2d p2(a - 0.18 - drop, s * (b - in)), p3(a - 0.03 - drop, s * (b - in + 0.02));
      parts->push_back(Layer("sleeve_fold", {p0, p1, p2, p3}, 2, 0.004, rng));
      const Vec2d n = Vec2d(0.0, s);  // from the inner end towards the fold
      parts->push_back(Layer("sleeve_hem", {p3, p2, p2 + 0.02 * n, p3 + 0.02 * n}, 2, -1, rng));
    }
  }
}

// Trousers (the trouser leg outline: waist at u = -a, hem at u = +a, half width b (1 - 0.3 t)).
void TrouserParts(double a, double b, Rng* rng, std::string* style, std::vector<GarmentPart>* parts) {
  const double wb = rng->Uniform(0.035, 0.045);
  parts->push_back(Layer("waistband", Rect(-a - 0.05, -a + wb, -b - 0.3, b + 0.3), 2, 0.004, rng));
  parts->push_back(Seam("waistband_topstitch", {Vec2d(-a + 0.004, -b - 0.3), Vec2d(-a + 0.004, b + 0.3)}, rng));
  const int loops = rng->Int(2, 3);
  for (int k = 0; k < loops; ++k) {
    const double v = -0.7 * b + 1.4 * b * (k + 0.5) / loops + rng->Uniform(-0.01, 0.01);
    parts->push_back(Layer("belt_loop", Rect(-a - 0.05, -a + wb + 0.008, v - 0.006, v + 0.006), 2, -1, rng));
  }
  const double side = rng->Uniform() < 0.5 ? 1.0 : -1.0;
  const double u0 = -a + wb;
  if (rng->Uniform() < 0.5) {  // front up: slanted pocket (facing + bag) and the fly
    *style = "trousers_front";
    parts->push_back(Layer("pocket", {Vec2d(u0, side * 0.45 * b), Vec2d(u0 + 0.16, side * (b + 0.05)), Vec2d(u0, side * (b + 0.05))},
                           2, 0.006, rng));
    const double fv0 = -side * (b + 0.05), fv1 = -side * (b - 0.035);
    parts->push_back(Layer("fly", Rect(u0, u0 + rng->Uniform(0.14, 0.18), std::min(fv0, fv1), std::max(fv0, fv1)), 2, 0.005, rng));
  } else {  // back up: a patch pocket stitched twice, the yoke seam
    *style = "trousers_back";
    const double c = rng->Uniform(-0.02, 0.02), pu0 = u0 + rng->Uniform(0.03, 0.05);
    GarmentPart pocket = Layer("pocket", Rect(pu0, pu0 + rng->Uniform(0.13, 0.15), c - 0.065, c + 0.065), 1, 0.003, rng);
    parts->push_back(pocket);
    pocket.name = "pocket_stitch";
    pocket.layers = 0;
    pocket.seam_inset = 0.009;
    parts->push_back(pocket);
    parts->push_back(Seam("yoke_seam", {Vec2d(u0 + 0.015, -b), Vec2d(u0 + 0.05, b)}, rng));
  }
  // A leg seam lying on top, along the leg (the leg narrows by 30 % towards the hem).
  const double f = rng->Uniform(0.45, 0.8) * (rng->Uniform() < 0.5 ? 1.0 : -1.0);
  parts->push_back(Seam("leg_seam", {Vec2d(u0, f * b), Vec2d(a, f * b * 0.7)}, rng));
  const double hw = rng->Uniform(0.03, 0.045);
  const double hem_layers = rng->Uniform() < 0.3 ? 3 : 2;  // a turn-up cuff: 3 layers
  parts->push_back(Layer("hem", Rect(a - hw, a + 0.05, -b - 0.3, b + 0.3), hem_layers, rng->Uniform() < 0.5 ? 0.004 : -1, rng));
}

// Towels: four hems, often woven (dobby) borders across both ends, sometimes one end folded
// back over the body (that end's hem then lies on top at the fold's inner edge).
void TowelParts(double a, double b, Rng* rng, std::string* style, std::vector<GarmentPart>* parts) {
  const double hw = rng->Uniform(0.01, 0.02);
  *style = "towel";
  if (rng->Uniform() < 0.35) {
    *style = "towel_folded_end";
    const double fold = rng->Uniform(0.06, 0.12), out = 0.05;
    parts->push_back(Layer("hem", Rect(-a - out, -a + hw, -b - out, b + out), 2, 0.003, rng));
    parts->push_back(Layer("hem", Rect(-a - out, a + out, b - hw, b + out), 2, 0.003, rng));
    parts->push_back(Layer("hem", Rect(-a - out, a + out, -b - out, -b + hw), 2, 0.003, rng));
    parts->push_back(Layer("folded_end", Rect(a - fold, a + out, -b - out, b + out), 1, -1, rng));
    parts->push_back(Layer("hem", Rect(a - fold, a - fold + hw, -b - out, b + out), 2, 0.003, rng));
  } else {
    AddFourHems(a, b, hw, 2, rng, parts);
  }
  if (rng->Uniform() < 0.6) {
    const double d = rng->Uniform(0.05, 0.09), w = rng->Uniform(0.03, 0.05);
    for (double s : {-1.0, 1.0})
      parts->push_back(Layer("dobby_border", s > 0 ? Rect(a - d - w, a - d, -b - 0.05, b + 0.05)
                                                   : Rect(-a + d, -a + d + w, -b - 0.05, b + 0.05),
                             0.5, -1, rng));
  }
}
}  // namespace

namespace internal {

std::vector<GarmentPart> MakeGarmentStructure(GarmentType type, double a, double b, bool sleeves,
                                              Rng* rng, std::string* style) {
  std::vector<GarmentPart> parts;
  switch (type) {
    case GarmentType::kShirt:
    case GarmentType::kTShirt:
      ShirtParts(type, a, b, sleeves, rng, style, &parts);
      break;
    case GarmentType::kTrousers:
    case GarmentType::kTrouserLeg:
      TrouserParts(a, b, rng, style, &parts);
      break;
    case GarmentType::kTowel:
      TowelParts(a, b, rng, style, &parts);
      break;
    case GarmentType::kDishcloth:
    case GarmentType::kFlatPatch:
      *style = type == GarmentType::kDishcloth ? "dishcloth" : "patch";
      AddFourHems(a, b, rng->Uniform(0.008, 0.012), 2, rng, &parts);
      break;
  }
  return parts;
}

void ApplyStructure(Scene* scene) {
  GarmentGrid& g = scene->garment;
  const std::size_t cells = static_cast<std::size_t>(g.nx) * g.ny;
  g.structure.assign(cells, 0.f);
  g.structure_kind.assign(cells, static_cast<std::uint8_t>(StructureKind::kBody));
  const double t = scene->layer_thickness;
  // Each part's layout-frame bounding box, grown by what reaches beyond its outline.
  std::vector<Eigen::AlignedBox2d> boxes;
  for (const GarmentPart& p : scene->structure) {
    Eigen::AlignedBox2d box;
    for (const Vec2d& q : p.outline) box.extend(q);
    const double reach = p.kind == StructureKind::kButton ? 0.5 * p.width : kEdgeRamp + 0.5 * p.width;
    box.extend(box.min() - Vec2d(reach, reach));
    box.extend(box.max() + Vec2d(reach, reach));
    boxes.push_back(box);
  }
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const std::size_t i = g.Index(ix, iy);
      if (!g.mask[i]) continue;
      const Vec2d uv = scene->LayoutUv(g.CellCentre(ix, iy));
      double layers = 0.0, seam = 0.0, button = 0.0;
      for (std::size_t k = 0; k < scene->structure.size(); ++k) {
        if (!boxes[k].contains(uv)) continue;
        const GarmentPart& p = scene->structure[k];
        if (p.kind == StructureKind::kButton) {
          const double r = 0.5 * p.width, d = (uv - p.outline[0]).norm();
          // a domed disc with a rounded rim 1.5 mm wide
          if (d < r) button = std::max(button, p.height * (0.8 + 0.2 * std::sqrt(1 - d * d / (r * r))) * Smoothstep((r - d) / 0.0015));
          continue;
        }
        if (p.kind == StructureKind::kSeam) {
          double d;
          PolylineNearest(p.outline, uv, &d, nullptr, nullptr, nullptr);
          seam = std::max(seam, p.height * RaisedCosine(d, 0.5 * p.width));
          continue;
        }
        const double sd = PolygonSignedDistance(p.outline, uv);
        layers += p.layers * Smoothstep(0.5 - sd / kEdgeRamp);
        if (p.seam_inset >= 0) seam = std::max(seam, p.height * RaisedCosine(std::abs(sd + p.seam_inset), 0.5 * p.width));
      }
      const double relief = layers * t + seam + button;
      g.structure[i] = static_cast<float>(relief);
      g.flat[i] += static_cast<float>(relief);
      StructureKind kind = StructureKind::kBody;
      if (button > kKindRelief) kind = StructureKind::kButton;
      else if (seam > kKindRelief) kind = StructureKind::kSeam;
      else if (layers * t > kKindRelief) kind = StructureKind::kLayer;
      g.structure_kind[i] = static_cast<std::uint8_t>(kind);
    }
}

}  // namespace internal
}  // namespace ironkit::synth
