// Presets and scene generation (MakeScene): garment layouts, colours, wrinkle placement.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "synth/internal.h"
#include "synth/scene.h"

namespace ironkit::synth {
namespace {
constexpr double kPi = 3.14159265358979323846;
using internal::Rng;

struct NamedColor {
  const char* name;
  Rgb rgb;
};
// Uniform garment colours, incl. dark and low-saturation ones.
const NamedColor kNavy{"navy", {28, 42, 105}}, kRed{"red", {165, 30, 38}},
    kCharcoal{"charcoal", {58, 58, 62}}, kKhaki{"khaki", {150, 140, 115}},
    kDarkGreen{"dark_green", {28, 80, 48}}, kBlack{"black", {28, 28, 30}},
    kDenim{"denim", {68, 92, 128}}, kBeige{"beige", {185, 165, 135}},
    kBurgundy{"burgundy", {100, 25, 40}}, kGreyBlue{"grey_blue", {120, 130, 140}},
    kSky{"sky_blue", {110, 160, 210}}, kOlive{"olive", {105, 105, 55}},
    kPurple{"purple", {90, 50, 120}}, kMustard{"mustard", {190, 150, 40}},
    kWhite{"white", {242, 242, 238}}, kPink{"pink", {215, 140, 160}},
    kOrange{"orange", {210, 110, 40}}, kPaleGrey{"pale_grey", {206, 206, 201}},
    kCream{"cream", {214, 204, 178}};
const NamedColor kMixedPalette[] = {kNavy, kRed, kCharcoal, kKhaki, kDarkGreen, kBlack,
                                    kDenim, kBeige, kBurgundy, kGreyBlue, kSky, kOlive,
                                    kPurple, kMustard, kWhite, kPink, kOrange};
const Rgb kCoverLightGrey{200, 200, 195}, kCoverBlueGrey{150, 165, 182},
    kCoverCream{212, 202, 180}, kCoverPaleGrey{215, 215, 212}, kCoverDark{60, 62, 68},
    kCoverWhite{238, 238, 234}, kCoverBeige{200, 186, 160};

struct WrinkleRange {
  double h0, h1, w0, w1, l0, l1;  // height, width, length ranges (m)
};
const WrinkleRange kPaperWrinkles{0.008, 0.018, 0.030, 0.055, 0.12, 0.26};
const WrinkleRange kMixedWrinkles{0.005, 0.020, 0.025, 0.070, 0.10, 0.28};
const WrinkleRange kHardWrinkles{0.004, 0.007, 0.070, 0.110, 0.15, 0.28};

struct Plan {
  GarmentType type;
  NamedColor color;
  int wrinkles;  // painted ridges
  Rgb cover = kCoverLightGrey;
  WrinkleRange range = kPaperWrinkles;
  // Garment structure and compression creases (preset "garments"; household: see MakeScene).
  bool structured = false;
  internal::CreasePlan creases{};
  bool sleeves = true;   // shirts: sleeves stick out (else folded over the body)
  bool table = false;    // the support is a table, not an ironing board
};

const std::vector<std::string>& Names() {
  static const std::vector<std::string> names{"paper10", "tune", "mixed", "hard", "dense", "room", "household", "garments"};
  return names;
}

// Preset "garments": a cycle of 12 plans (4 flat: structure only), colours and covers drawn.
Plan GarmentsPlan(int index, Rng* rng) {
  using G = GarmentType;
  struct Row {
    G type;
    int painted, families;
    bool crossing, branching, sleeves, table;
  };
  static const Row rows[12] = {
      {G::kShirt, 0, 0, false, false, true, false},     {G::kShirt, 0, 1, false, false, true, false},
      {G::kTrousers, 0, 0, false, false, true, false},  {G::kTrousers, 0, 2, true, false, true, false},
      {G::kTowel, 0, 0, false, false, true, false},     {G::kTowel, 2, 0, false, false, true, false},
      {G::kDishcloth, 0, 0, false, false, true, true},  {G::kDishcloth, 0, 1, false, true, true, true},
      {G::kShirt, 0, 2, true, false, false, false},     {G::kTrousers, 1, 1, false, true, true, false},
      {G::kTowel, 0, 2, true, true, true, false},       {G::kShirt, 1, 1, false, true, false, false}};
  const Row& r = rows[index % 12];
  const Rgb covers[] = {kCoverLightGrey, kCoverBlueGrey, kCoverCream, kCoverPaleGrey, kCoverDark};
  const Rgb tables[] = {{150, 110, 70}, {120, 85, 55}, {226, 224, 218}, {70, 70, 74}};
  Plan p{r.type, kMixedPalette[rng->Int(0, static_cast<int>(std::size(kMixedPalette)) - 1)], r.painted,
         r.table ? tables[rng->Int(0, 3)] : covers[rng->Int(0, 4)], kMixedWrinkles};
  p.structured = true;
  p.creases = {r.families, r.crossing, r.branching};
  p.sleeves = r.sleeves;
  p.table = r.table;
  return p;
}

Plan PlanFor(const std::string& preset, int index, Rng* rng) {
  using G = GarmentType;
  if (preset == "paper10") {
    static const Plan plans[10] = {
        {G::kFlatPatch, kNavy, 1},   {G::kTShirt, kRed, 1},      {G::kTrouserLeg, kCharcoal, 1},
        {G::kTowel, kKhaki, 1},      {G::kFlatPatch, kDarkGreen, 1}, {G::kTShirt, kBlack, 2},
        {G::kTowel, kDenim, 2},      {G::kTrouserLeg, kBeige, 2}, {G::kFlatPatch, kBurgundy, 2},
        {G::kTowel, kGreyBlue, 2}};
    return plans[index % 10];
  }
  if (preset == "tune") {
    static const Plan plans[4] = {{G::kFlatPatch, kSky, 0},
                                  {G::kTrouserLeg, kOlive, 1},
                                  {G::kTShirt, kPurple, 2},
                                  {G::kTowel, kMustard, 3}};
    return plans[index % 4];
  }
  if (preset == "dense" || preset == "room") return {G::kTShirt, kNavy, 2};
  if (preset == "hard") {
    // Alternating white on a pale grey cover and dark on a dark cover; wide shallow wrinkles.
    const bool light = index % 2 == 0;
    Plan p{static_cast<G>(rng->Int(0, 3)), light ? kWhite : kBlack, 1 + index % 3,
           light ? kCoverPaleGrey : kCoverDark, kHardWrinkles};
    return p;
  }
  if (preset == "household") {
    // Like mixed, with more flat garments and one scan in four a low-contrast pair.
    const Rgb covers[] = {kCoverLightGrey, kCoverBlueGrey, kCoverCream, kCoverPaleGrey, kCoverDark};
    const double r = rng->Uniform();
    Plan p{static_cast<G>(rng->Int(0, 3)),
           kMixedPalette[rng->Int(0, static_cast<int>(std::size(kMixedPalette)) - 1)],
           r < 0.2 ? 0 : r < 0.5 ? 1 : r < 0.8 ? 2 : 3, covers[rng->Int(0, 4)], kMixedWrinkles};
    if (rng->Uniform() < 0.25) {
      const int k = rng->Int(0, 2);
      if (k == 0) { p.color = kWhite; p.cover = kCoverPaleGrey; }
      if (k == 1) { p.color = kPaleGrey; p.cover = kCoverWhite; }
      if (k == 2) { p.color = kCream; p.cover = kCoverBeige; }
    }
    return p;
  }
  if (preset == "garments") return GarmentsPlan(index, rng);
  // mixed
  const Rgb covers[] = {kCoverLightGrey, kCoverBlueGrey, kCoverCream};
  Plan p{static_cast<G>(rng->Int(0, 3)),
         kMixedPalette[rng->Int(0, static_cast<int>(std::size(kMixedPalette)) - 1)],
         rng->Int(0, 3), covers[rng->Int(0, 2)], kMixedWrinkles};
  return p;
}

// Garment silhouette in its local frame (u along the board, v across).
struct Silhouette {
  GarmentType type;
  double a = 0.18, b = 0.14;  // half sizes (torso / body)
  double corner = 0.02;
  bool sleeves = true;        // shirts: false = the sleeves are folded over the body
  bool Contains(double u, double v) const {
    switch (type) {
      case GarmentType::kFlatPatch:
      case GarmentType::kDishcloth:
      case GarmentType::kTowel: {
        double du = std::abs(u) - (a - corner), dv = std::abs(v) - (b - corner);
        if (std::abs(u) > a || std::abs(v) > b) return false;
        if (du > 0 && dv > 0) return du * du + dv * dv <= corner * corner;
        return true;
      }
      case GarmentType::kShirt:
      case GarmentType::kTShirt: {
        const double neck = 0.075;
        if (std::hypot(u - a, v) < neck) return false;
        if (std::abs(u) <= a && std::abs(v) <= b) return true;
        // short sleeves sticking out sideways near the shoulders
        return sleeves && u >= a - 0.17 && u <= a - 0.01 && std::abs(v) <= b + 0.15;
      }
      case GarmentType::kTrousers:
      case GarmentType::kTrouserLeg: {
        if (std::abs(u) > a) return false;
        const double t = (u + a) / (2 * a);  // 0 at the waist end (tail), 1 at the hem
        return std::abs(v) <= b * (1.0 - 0.3 * t);
      }
    }
    return false;
  }
};

// A table instead of the ironing board (dishcloths on a kitchen or dining table): a wide top
// with one rounded end (the board model's outline with nose radius = half width), 75 cm high,
// four vertical legs.
void MakeTable(Rng* rng, Board* b) {
  b->length = rng->Uniform(1.2, 1.6);
  b->tail_half_width = b->nose_radius = rng->Uniform(0.35, 0.45);
  b->height = 0.75;
  b->thickness = 0.03;
  b->leg_color = b->cover_color;
  b->legs.clear();
  const double xt = -0.5 * b->length + 0.08, xn = 0.5 * b->length - b->nose_radius, y = b->tail_half_width - 0.08;
  for (double x : {xt, xn})
    for (double side : {-1.0, 1.0})
      b->legs.push_back({Vec3d(x, side * y, -b->thickness), Vec3d(x, side * y, -b->height), 0.025});
}

Vec2d Bezier(const Vec2d* c, double t) {
  const double s = 1 - t;
  return s * s * s * c[0] + 3 * s * s * t * c[1] + 3 * s * t * t * c[2] + t * t * t * c[3];
}

}  // namespace

std::vector<std::string> PresetNames() { return Names(); }

int PresetDefaultCount(const std::string& preset) {
  if (preset == "paper10") return 10;
  if (preset == "tune") return 4;
  if (preset == "mixed") return 12;
  if (preset == "hard") return 8;
  if (preset == "dense" || preset == "room") return 1;
  if (preset == "household") return 12;
  if (preset == "garments") return 12;
  throw Error("unknown preset '" + preset + "' (paper10, tune, mixed, hard, dense, room, household, garments)");
}

void SceneOptions::Check() const {
  const auto& n = Names();
  IRONKIT_CHECK(std::find(n.begin(), n.end(), preset) != n.end(), "SceneOptions.preset = '",
                preset, "' is invalid: must be one of paper10, tune, mixed, hard, dense, room, household, garments");
  IRONKIT_CHECK_OPTION(index >= 0, "SceneOptions.index", index, ">= 0");
}

ScannerOptions PresetScannerOptions(const std::string& preset) {
  PresetDefaultCount(preset);  // validates the name
  ScannerOptions o;
  if (preset == "hard") {
    o.noise_scale = 2.0;
    o.random_dropout = 0.03;
  }
  if (preset == "room") {
    // The benchmark scan of issue 6 (~500k vertices at the default voxel, ~620 neighbours in
    // a 3 cm ball): the same camera and voxel, but a wider neck sweep fused into a box that
    // takes in the floor and the legs around the board, as a whole-scene KinectFusion run.
    o.pan_steps = 11;
    o.tilt_steps = 5;
    o.pan_span_deg = 60.0;
    o.tilt_span_deg = 30.0;
    o.margin_xy = 0.25;
    o.box_z_min = -0.95;
  }
  if (preset == "household") {
    // A whole-scene KinectFusion volume: the floor, the walls and furniture within 0.25 m of
    // the board, objects up to 0.33 m above it; uniform 3.5 mm voxels (floor and walls are
    // most of the surface: a scan is about 150-400k vertices). Structured-light effects on
    // (disparity steps, projector shadow, edge loss).
    o.voxel = 0.0035;
    o.margin_xy = 0.25;
    o.box_z_min = -0.95;
    o.box_z_max = 0.33;
    o.disparity_step_px = 0.125;
    o.projector_shadow = true;
    o.edge_dropout = 0.5;
  }
  return o;
}

void PlaceRobot(const RobotPlacement& placement, Scene* scene) {
  IRONKIT_CHECK(scene != nullptr, "PlaceRobot: scene must not be null");
  IRONKIT_CHECK_OPTION(placement.head_tilt_deg > 5 && placement.head_tilt_deg < 89,
                       "RobotPlacement.head_tilt_deg", placement.head_tilt_deg, "in (5, 89) deg");
  // TEO's trunk turned 45 deg (AxialTrunk), head pan -45 deg (the authors' setting), so the
  // camera looks straight ahead of the waist, down at the board. The robot stands on the
  // board's -y side facing +y (robot +x = board +y), placed so that the optical axis at the
  // reference pose meets the board top at placement.target_board.
  scene->head.tilt0_deg = placement.head_tilt_deg;
  scene->head.robot_from_neck = Eigen::Isometry3d::Identity();
  scene->head.robot_from_neck.translate(Vec3d(0, 0, 0.1932 + 0.435));
  scene->head.robot_from_neck.rotate(Eigen::AngleAxisd(45.0 * kPi / 180.0, Vec3d::UnitZ()));
  Eigen::Isometry3d robot_from_board = Eigen::Isometry3d::Identity();
  robot_from_board.translate(Vec3d(0, 0, -placement.waist_above_board));
  robot_from_board.rotate(Eigen::AngleAxisd(-0.5 * kPi, Vec3d::UnitZ()));
  scene->robot_from_board = robot_from_board;
  const Eigen::Isometry3d board_from_cam = scene->BoardFromScan();
  const Vec3d o = board_from_cam.translation(), d = board_from_cam.rotation().col(2);
  IRONKIT_CHECK(d.z() < -0.1, "PlaceRobot: head reference pose does not look down");
  const Vec3d hit = o - (o.z() / d.z()) * d;
  const Vec3d shift(placement.target_board.x() - hit.x(), placement.target_board.y() - hit.y(), 0.0);
  robot_from_board.pretranslate(-(robot_from_board.rotation() * shift));  // move the robot
  scene->robot_from_board = robot_from_board;
}

Scene MakeScene(const SceneOptions& options) {
  options.Check();
  std::uint64_t preset_hash = 1469598103934665603ull;  // FNV-1a of the preset name
  for (char ch : options.preset) preset_hash = (preset_hash ^ static_cast<unsigned char>(ch)) * 1099511628211ull;
  Rng rng(internal::MixSeed(options.seed, static_cast<std::uint64_t>(options.index), preset_hash));

  Scene scene;
  scene.preset = options.preset;
  scene.seed = options.seed;
  scene.index = options.index;
  const Plan plan = PlanFor(options.preset, options.index, &rng);
  Board& board = scene.board;
  board.cover_color = plan.cover;
  const double lt = board.thickness;
  // An X frame under the board, two tubes per side.
  for (double side : {-1.0, 1.0}) {
    board.legs.push_back({Vec3d(-0.25, side * 0.12, -lt), Vec3d(0.32, side * 0.16, -board.height), 0.012});
    board.legs.push_back({Vec3d(0.25, side * 0.12, -lt), Vec3d(-0.36, side * 0.16, -board.height), 0.012});
  }
  scene.garment_type = plan.type;
  scene.garment_color = plan.color.rgb;
  scene.color_name = plan.color.name;

  // Garment layout.
  if (plan.table) MakeTable(&rng, &board);
  scene.support = plan.table ? "table" : "board";
  Silhouette sil{plan.type};
  sil.sleeves = plan.sleeves;
  double cx = 0, cy = rng.Uniform(-0.015, 0.015), yaw_deg = rng.Uniform(-6.0, 6.0);
  switch (plan.type) {
    case GarmentType::kDishcloth:
      sil.a = rng.Uniform(0.2, 0.28); sil.b = rng.Uniform(0.15, 0.22); sil.corner = 0.008;
      cx = rng.Uniform(-0.22, -0.02);
      yaw_deg = rng.Uniform(-25.0, 25.0);
      break;
    case GarmentType::kFlatPatch:
      sil.a = rng.Uniform(0.15, 0.20); sil.b = rng.Uniform(0.12, 0.15); sil.corner = 0.02;
      cx = rng.Uniform(-0.30, -0.05);
      break;
    case GarmentType::kTowel:
      sil.a = rng.Uniform(0.24, 0.30); sil.b = rng.Uniform(0.20, 0.23); sil.corner = 0.01;
      cx = rng.Uniform(-0.25, -0.12);
      break;
    case GarmentType::kShirt:
    case GarmentType::kTShirt:
      sil.a = rng.Uniform(0.26, 0.30); sil.b = rng.Uniform(0.21, 0.24);
      cx = rng.Uniform(-0.22, -0.12);
      break;
    case GarmentType::kTrousers:
    case GarmentType::kTrouserLeg:
      sil.a = rng.Uniform(0.33, 0.38); sil.b = rng.Uniform(0.12, 0.135);
      cx = rng.Uniform(-0.12, -0.02);
      yaw_deg *= 0.5;
      break;
  }
  scene.garment_yaw_deg = yaw_deg;
  scene.garment_centre = Vec2d(cx, cy);
  GarmentGrid& g = scene.garment;
  g.cell = 0.002;
  const double half_x = 0.5 * board.length + 0.04, half_y = board.tail_half_width + 0.27;
  g.nx = static_cast<int>(std::ceil(2 * half_x / g.cell)) + 1;
  g.ny = static_cast<int>(std::ceil(2 * half_y / g.cell)) + 1;
  g.origin = Vec2d(-half_x, -half_y);
  const std::size_t cells = static_cast<std::size_t>(g.nx) * g.ny;
  g.mask.assign(cells, 0);
  g.flat.assign(cells, 0.f);
  g.height.assign(cells, 0.f);
  g.wrinkle_id.assign(cells, 0);
  double thickness = rng.Uniform(0.0015, 0.003);
  // Garment structure: every "garments" scan; half of the household scans, drawn from their own
  // stream so that the rest of a household scene (room, colours, wrinkles) stays as before.
  Rng structure_rng(internal::MixSeed(options.seed, static_cast<std::uint64_t>(options.index),
                                      preset_hash ^ 0x5354525543ull));
  const bool household_structure = options.preset == "household" && structure_rng.Uniform() < 0.5;
  Rng* srng = plan.structured ? &rng : &structure_rng;
  if (plan.structured || household_structure) {
    // A shirt or a trouser leg lies on the board as two layers (front and back), a towel or a
    // dishcloth as one. One loose layer (fabric plus the air it traps): 0.8-1.5 mm, terry
    // towelling 1.5-3 mm. Household scans keep their drawn body thickness.
    const bool two = plan.type == GarmentType::kShirt || plan.type == GarmentType::kTShirt ||
                     plan.type == GarmentType::kTrousers || plan.type == GarmentType::kTrouserLeg;
    if (plan.structured) {
      scene.layer_thickness = plan.type == GarmentType::kTowel ? srng->Uniform(0.0015, 0.003) : srng->Uniform(0.0008, 0.0015);
      thickness = (two ? 2 : 1) * scene.layer_thickness;
    } else {
      scene.layer_thickness = thickness / (two ? 2 : 1);
    }
  }
  // Two long waves of +-0.5 mm: the cloth is never perfectly flat (not a wrinkle).
  double wave_k[2], wave_dir[2], wave_phase[2];
  for (int i = 0; i < 2; ++i) {
    wave_k[i] = 2 * kPi / rng.Uniform(0.15, 0.35);
    wave_dir[i] = rng.Uniform(0, kPi);
    wave_phase[i] = rng.Uniform(0, 2 * kPi);
  }
  const double yaw = yaw_deg * kPi / 180.0, cyaw = std::cos(yaw), syaw = std::sin(yaw);
  for (int iy = 0; iy < g.ny; ++iy) {
    for (int ix = 0; ix < g.nx; ++ix) {
      const Vec2d p = g.CellCentre(ix, iy);
      const double du = p.x() - cx, dv = p.y() - cy;
      const double u = cyaw * du + syaw * dv, v = -syaw * du + cyaw * dv;
      if (!sil.Contains(u, v)) continue;
      Vec2d q, n;
      const double e = internal::NearestOutlinePoint(board, p, &q, &n);
      if (e > scene.drape_max) continue;
      const std::size_t i = g.Index(ix, iy);
      g.mask[i] = 1;
      double wave = 0;
      for (int k = 0; k < 2; ++k)
        wave += 0.0005 * std::sin(wave_k[k] * (std::cos(wave_dir[k]) * p.x() +
                                               std::sin(wave_dir[k]) * p.y()) + wave_phase[k]);
      g.flat[i] = static_cast<float>(thickness + (e <= 0 ? wave : 0.0));
    }
  }

  if (scene.layer_thickness > 0) {
    scene.structure = internal::MakeGarmentStructure(plan.type, sil.a, sil.b, sil.sleeves, srng, &scene.garment_style);
    internal::ApplyStructure(&scene);
  }

  // Wrinkle placement: inside the garment on the board top, clear of the edges and of each
  // other. Distances come from a distance transform of (mask and on top).
  cv::Mat top(g.ny, g.nx, CV_8U, cv::Scalar(0));
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix)
      if (g.mask[g.Index(ix, iy)] && board.Contains(g.CellCentre(ix, iy))) top.at<uchar>(iy, ix) = 255;
  cv::Mat dist;
  cv::distanceTransform(top, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  auto clearance = [&](const Vec2d& p) {
    int ix, iy;
    return g.CellOf(p, &ix, &iy) ? dist.at<float>(iy, ix) * g.cell : 0.0;
  };
  std::vector<std::size_t> candidates;
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix)
      if (dist.at<float>(iy, ix) * g.cell > 0.04) candidates.push_back(g.Index(ix, iy));
  for (int w = 0; w < plan.wrinkles; ++w) {
    bool placed = false;
    for (int attempt = 0; attempt < 600 && !placed && !candidates.empty(); ++attempt) {
      Wrinkle wr;
      wr.height = rng.Uniform(plan.range.h0, plan.range.h1);
      wr.width = rng.Uniform(plan.range.w0, plan.range.w1);
      // Later attempts try shorter and narrower ridges (a narrow garment, several wrinkles).
      const double shrink = attempt > 400 ? 0.5 : attempt > 200 ? 0.7 : 1.0;
      wr.width *= std::max(shrink, 0.7);
      double len = rng.Uniform(plan.range.l0, plan.range.l1) * shrink;
      const std::size_t ci = candidates[static_cast<std::size_t>(rng.Uniform() * candidates.size())];
      const Vec2d c = g.CellCentre(static_cast<int>(ci % g.nx), static_cast<int>(ci / g.nx));
      const double th = rng.Uniform(0, kPi);
      const Vec2d dir(std::cos(th), std::sin(th)), perp(-dir.y(), dir.x());
      const double bend1 = rng.Uniform(-0.25, 0.25) * len, bend2 = rng.Uniform(-0.25, 0.25) * len;
      const Vec2d ctrl[4] = {c - 0.5 * len * dir, c - len / 6 * dir + bend1 * perp,
                             c + len / 6 * dir + bend2 * perp, c + 0.5 * len * dir};
      const double need = 0.5 * wr.width + 0.012;
      bool ok = true;
      wr.centreline.clear();
      for (int k = 0; k <= 48 && ok; ++k) {
        const Vec2d p = Bezier(ctrl, k / 48.0);
        if (clearance(p) < need) ok = false;
        for (int o = 0; o < w && ok; ++o)
          for (const Vec2d& q : scene.wrinkles[o].centreline)
            if ((p - q).norm() < 0.5 * (wr.width + scene.wrinkles[o].width) + 0.015) { ok = false; break; }
        wr.centreline.push_back(p);
      }
      if (!ok) continue;
      wr.length = 0;
      for (std::size_t k = 0; k + 1 < wr.centreline.size(); ++k)
        wr.length += (wr.centreline[k + 1] - wr.centreline[k]).norm();
      scene.wrinkles.push_back(std::move(wr));
      placed = true;
    }
    // mixed/hard: a garment too small for its plan keeps the wrinkles that fit (recorded in
    // the scene); the bundled presets must get exactly their plan.
    if (!placed && (options.preset == "mixed" || options.preset == "hard" || options.preset == "household" ||
                    options.preset == "garments") && w > 0) break;
    IRONKIT_CHECK(placed, "MakeScene: could not place wrinkle ", w + 1, " of ", plan.wrinkles,
                  " on the ", ToString(plan.type), " (preset ", options.preset, ", seed ",
                  options.seed, ", index ", options.index, ")");
  }
  // Compression crease families ("garments"; household scans with structure and a wrinkle plan:
  // one family on half of them).
  internal::CreasePlan crease_plan = plan.creases;
  if (household_structure && plan.wrinkles > 0 && structure_rng.Uniform() < 0.5)
    crease_plan = {1, false, structure_rng.Uniform() < 0.3};
  if (crease_plan.families > 0) {
    std::vector<Vec2d> centres;
    for (std::size_t ci : candidates) centres.push_back(g.CellCentre(static_cast<int>(ci % g.nx), static_cast<int>(ci / g.nx)));
    internal::AddCompressionCreases(crease_plan, centres, clearance, plan.structured ? &rng : &structure_rng, &scene);
  }
  IRONKIT_CHECK(scene.wrinkles.size() <= 255, "MakeScene: more than 255 wrinkles");
  // Heights: flat + the largest wrinkle excess; the cell belongs to that wrinkle. Layered cloth
  // (a collar, a waistband) is stiffer and buckles less: the excess there is divided by
  // 1 + 0.5 x its extra layers.
  for (std::size_t w = 0; w < scene.wrinkles.size(); ++w) {
    const Wrinkle& wr = scene.wrinkles[w];
    Eigen::AlignedBox2d box;
    for (const Vec2d& p : wr.centreline) box.extend(p);
    const double r = 0.5 * wr.width + g.cell;
    int x0, y0, x1, y1;
    g.CellOf(box.min() - Vec2d(r, r), &x0, &y0);
    g.CellOf(box.max() + Vec2d(r, r), &x1, &y1);
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        const std::size_t i = g.Index(ix, iy);
        if (!top.at<uchar>(iy, ix)) continue;
        double ex = RidgeExcess(wr, g.CellCentre(ix, iy));
        if (ex <= 0) continue;
        if (!g.structure.empty()) ex /= 1.0 + 0.5 * g.structure[i] / scene.layer_thickness;
        const int cur = g.wrinkle_id[i];
        const double cur_ex = cur ? g.height[i] - g.flat[i] : 0.0;
        if (ex > cur_ex) {
          g.wrinkle_id[i] = static_cast<std::uint8_t>(w + 1);
          g.height[i] = g.flat[i] + static_cast<float>(ex);
        }
      }
    }
  }
  for (std::size_t i = 0; i < cells; ++i)
    if (!g.wrinkle_id[i]) g.height[i] = g.flat[i];

  PlaceRobot(RobotPlacement{}, &scene);
  if (options.preset == "household") internal::MakeHouseholdExtras(&scene, &rng);
  return scene;
}

}  // namespace ironkit::synth
