// Simulated ironing scenes with exact ground truth, and a simulated KinectFusion scanner.
//
// Frames (names follow ARCHITECTURE.md):
// - board frame: origin at the middle of the ironing board's top surface (halfway between tail
//   and nose tip, on the long axis), +x along the board towards the rounded nose, +y across,
//   +z up; the board top (cover) is the plane z = 0, the floor is z = -board.height.
// - robot frame: TEO's waist frame (root of the trunk/head/arm chains of
//   ../shared/teo-right-arm.md): +x forward, +y left, +z up. Scene::robot_from_board.
// - camera frame (optical, OpenCV/KinectFusion convention): +x right, +y down, +z forward.
// - scan frame: the frame a KinectFusion mesh is expressed in = the camera frame at the head's
//   reference pose (the centre of the pan/tilt sweep). Its up axis is NOT +z
//   (Scene::UpInScan(), about (0, -0.7, -0.7) for the default head); Scene::BoardFromScan().
//
// The garment is a height field over the board top (GarmentGrid), MUTABLE from outside: a mock
// arm presses wrinkles flat by lowering GarmentGrid::height towards GarmentGrid::flat (see
// PressFlat). Ground truth is always recomputed from the current state (ComputeLabelGrid).
//
// Labelling rule (imitates a person marking the visible wrinkle):
//   excess(c) = height(c) - flat(c)  for garment cells on the board top;
//   every such cell is owned by at most one wrinkle (wrinkle_id, fixed when the scene is made:
//   the wrinkle with the largest generated excess there);
//   peak(w) = max excess(c) over the cells owned by w (CURRENT state);
//   wrinkle w is visible  iff  peak(w) >= LabelOptions::min_wrinkle_height;
//   cell c is labelled w  iff  w is visible and excess(c) >= LabelOptions::label_fraction * peak(w).
// A scan vertex gets label = w (1-based wrinkle number, 0 = none) when it is a garment vertex
// whose board-frame xy falls in a labelled cell, and garment = 1 when it lies on the garment
// (top or drooping edge), see ClassifyPoint.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "core/scan.h"

namespace ironkit::synth {

using Vec2d = Eigen::Vector2d;
using Vec3d = Eigen::Vector3d;

// ---------------------------------------------------------------------------------------------
// Scene description
// ---------------------------------------------------------------------------------------------

// Ironing board: a tapered top with a rounded nose, a cover colour, legs.
struct Board {
  double length = 1.22;           // m, tail (x = -length/2) to nose tip (x = +length/2)
  double tail_half_width = 0.19;  // m, half width at the square tail (38 cm board)
  double nose_radius = 0.075;     // m, the nose is a half disc of this radius
  double thickness = 0.03;        // m, top cover + frame; sides drawn from z = 0 to -thickness
  double height = 0.86;           // m, board top above the floor
  Rgb cover_color{200, 200, 195};
  Rgb leg_color{110, 110, 115};
  Rgb floor_color{150, 120, 90};
  struct Leg {
    Vec3d top, bottom;  // board frame, m
    double radius = 0.012;
  };
  std::vector<Leg> legs;  // filled by MakeScene (an X frame under the board)

  // Half width of the top at x (0 outside [-length/2, length/2]).
  double HalfWidthAt(double x) const;
  bool Contains(const Vec2d& p_board) const;
  // Closed outline polygon of the top, counter-clockwise, about `samples` points.
  std::vector<Vec2d> Outline(int samples = 256) const;
};

// kShirt (a polo or a shirt: the t-shirt's outline with collar, placket and buttons),
// kTrousers (the trouser leg's outline with waistband, pockets and hems) and kDishcloth (a thin
// cloth, 1-3 mm, often on a table) come with garment structure (preset "garments").
enum class GarmentType { kFlatPatch, kTShirt, kTrouserLeg, kTowel, kShirt, kTrousers, kDishcloth };
// "patch", "tshirt", "trouser_leg", "towel", "shirt", "trousers", "dishcloth"
const char* ToString(GarmentType type);

// One wrinkle: a ridge along a smooth curve. Generated excess height at a point with distance
// d to the centreline and arc-length position s along it (0..length):
//   excess = height * 0.5 * (1 + cos(pi * d / (width/2)))  * taper(s)   for d < width/2, else 0
//   taper(s) = 1 in the middle, 0.5 * (1 - cos(pi * t / e)) within e = min(length/4, width)
//              of either end, with t the distance to that end.
//
// A compression crease (preset "garments"; some household scans) carries its own crest profile
// instead: crest_height[k] / crest_width[k] at centreline[k], interpolated along the nearest
// segment, and no extra taper (the profile goes to zero at its tips). See AddCompressionCreases
// in creases.cc for the buckling model that makes the profile.
struct Wrinkle {
  std::vector<Vec2d> centreline;  // board-frame xy polyline samples along a smooth curve, m
  double height = 0.01;           // m, generated peak above the flat cloth
  double width = 0.04;            // m, full base width of the cross-section
  double length = 0.2;            // m, arc length of the centreline
  std::vector<double> crest_height;  // m per centreline sample (compression creases), else empty
  std::vector<double> crest_width;   // m per centreline sample (compression creases), else empty
  std::string kind = "painted";   // "painted" (a raised bump), "compression", "branch"
  int family = 0;                 // compression family (1-based), 0 = none
};
// The generated excess of one wrinkle at board-frame point p (formula above).
double RidgeExcess(const Wrinkle& wrinkle, const Vec2d& p_board);

// The garment as a height field over the board top. Cell (ix, iy) has its centre at
// origin + cell * (ix, iy) in board-frame xy; arrays are row-major, index iy * nx + ix.
// `mask` is the garment's flat layout (silhouette). On the board top the cloth surface is at
// z = height(c). Beyond the board outline the cloth droops around the edge: a layout point at
// distance e beyond the outline hangs at arc length e along a quarter circle of radius
// Scene::drape_radius then straight down (DrapePoint); there height(c) is unused.
struct GarmentGrid {
  Vec2d origin = Vec2d::Zero();  // board xy of the centre of cell (0, 0), m
  double cell = 0.002;           // m
  int nx = 0, ny = 0;
  std::vector<std::uint8_t> mask;        // 1 where the garment lies
  std::vector<float> flat;               // m above the board top, the unwrinkled cloth surface
  std::vector<float> height;             // m above the board top, CURRENT cloth surface (mutable)
  std::vector<std::uint8_t> wrinkle_id;  // 0 none, w = owned by wrinkles[w - 1] (fixed)
  // Garment structure (empty when the garment has none): relief of layers, seams and buttons
  // above the body's cloth (m, already part of `flat`) and which part dominates the cell
  // (StructureKind). Never a wrinkle: the labels look at height - flat only.
  std::vector<float> structure;
  std::vector<std::uint8_t> structure_kind;

  std::size_t Index(int ix, int iy) const { return static_cast<std::size_t>(iy) * nx + ix; }
  Vec2d CellCentre(int ix, int iy) const { return origin + cell * Vec2d(ix, iy); }
  // Nearest cell of p; false when p is outside the grid.
  bool CellOf(const Vec2d& p_board, int* ix, int* iy) const;
  // Bilinear height (current) at p; NaN outside the grid.
  double HeightAt(const Vec2d& p_board) const;
};

// Robot head (scanner) model: the pan/tilt neck of TEO carrying the RGB-D camera.
// Neck frame N: at the pan joint, axes of the robot frame. Pan rotates about N's z, then
// tilt_offset up to the tilt joint, tilt rotates about y with POSITIVE tilt looking DOWN (the
// sign convention of this model; TEO's encoder sign may differ), then camera_offset to the
// optical centre, optical axis along the tilted x.
struct HeadModel {
  Eigen::Isometry3d robot_from_neck = Eigen::Isometry3d::Identity();
  double tilt_offset = 0.0325;                    // m, pan joint -> tilt joint (teo-right-arm.md)
  Vec3d camera_offset = Vec3d(0.06, 0.0, 0.09);   // m, tilt joint -> optical centre (assumed)
  // Reference pose (sweep centre = scan frame). With MakeScene's trunk turned 45 deg
  // (robot_from_neck), pan -45 deg looks straight ahead of the waist.
  double pan0_deg = -45.0;
  double tilt0_deg = 45.0;   // looking down at the board (up in scan ~ (0,-1,-1)/sqrt 2)
  // Camera (optical) frame in the robot frame at the given head angles.
  Eigen::Isometry3d RobotFromCamera(double pan_deg, double tilt_deg) const;
};

// Codes of GarmentGrid::structure_kind and of the scans' "structure" vertex property.
enum class StructureKind : std::uint8_t { kBody = 0, kLayer = 1, kSeam = 2, kButton = 3 };
const char* ToString(StructureKind kind);  // "body", "layer", "seam", "button"

// One part of a garment's structure in the garment's layout frame (u along its long axis, v
// across, m; see Scene::LayoutUv). Layers: a polygon of `layers` extra cloth layers over the
// body (a collar, placket, hem, pocket, waistband, a sleeve folded over the body), its edge a
// ramp of StructureModel::edge_ramp; a stitched seam ridge may run along its outline at
// `seam_inset` inside it. Seams: a ridge along the polyline. Buttons: a disc at outline[0].
struct GarmentPart {
  StructureKind kind = StructureKind::kLayer;
  std::string name;              // "collar", "placket", "hem", "pocket", "waistband", ...
  std::vector<Vec2d> outline;    // layout uv, m: polygon (layer), polyline (seam), centre (button)
  double layers = 0.0;           // extra layers (layer parts); may be fractional (a dobby border)
  double height = 0.0;           // m: seam ridge height (also a layer's stitched seam) / button height
  double width = 0.0;            // m: seam ridge base width / button diameter
  double seam_inset = -1.0;      // m, stitched ridge along the outline this far inside (< 0: none)
};

// A colour pattern over a surface, evaluated at a point of that surface's own 2D frame (m):
// the garment's layout frame (u along its long axis, v across) or the board's xy.
struct Pattern {
  enum class Kind { kSolid, kStripes, kChecks, kDots, kPrint };
  Kind kind = Kind::kSolid;
  std::vector<Rgb> colors;  // [0] = ground colour; stripes/checks cycle through all, dots use 1..
  double period = 0.03;     // m, stripe period / dot grid spacing
  double angle_rad = 0.0;   // stripe direction in the pattern frame
  double duty = 0.5;        // stripes: fraction of a period in the next colour; dots: max radius / period
  std::uint64_t seed = 0;   // dot / print layout
  // The colour at p; `fallback` when the pattern is solid or has no colours.
  Rgb At(const Vec2d& p, const Rgb& fallback) const;
};
const char* ToString(Pattern::Kind kind);  // "solid", "stripes", "checks", "dots", "print"

// A vertical wall of the room (household scenes): the plane through `point` with the
// horizontal unit `normal` pointing into the room (towards the board), from the floor up to
// `top` (board-frame z). Points on the other side are outside the room.
struct Wall {
  Vec2d point = Vec2d::Zero();
  Vec2d normal = Vec2d::UnitY();
  double top = 1.5;        // m, board-frame z of its top edge
  double distance = 0.0;   // m, gap between the board outline and the wall (0 = touching)
  std::string side;        // "back" (+y), "tail" (-x) or "nose" (+x)
  Rgb color{228, 226, 218};
  // Signed distance of board-frame xy p to the wall face, positive inside the room.
  double Distance(const Vec2d& p) const { return normal.dot(p - point); }
};

// Furniture or an object standing on the board (household scenes), made of vertical boxes
// and cylinders in the board frame.
struct SceneObject {
  enum class Kind { kTable, kShelf, kClutterBox, kIron, kBottle };
  struct Part {
    bool cylinder = false;
    Vec3d centre = Vec3d::Zero();    // board frame, m
    double yaw = 0.0;                // rad about board z
    Vec3d half = Vec3d::Constant(0.05);  // box half extents; cylinder: x = radius, z = half height
    // Signed distance of board-frame p to the part's surface (negative inside).
    double SignedDistance(const Vec3d& p) const;
  };
  Kind kind = Kind::kTable;
  std::vector<Part> parts;
  Rgb color{160, 120, 80};
  double top_z = 0.0;  // m, board-frame z of its highest horizontal face
  bool on_board = false;  // stands on the board top (an iron, a bottle), else on the floor
};
const char* ToString(SceneObject::Kind kind);  // "table", "shelf", "clutter_box", "iron", "bottle"

struct Scene {
  std::string preset;
  std::uint64_t seed = 0;
  int index = 0;
  Board board;
  GarmentType garment_type = GarmentType::kFlatPatch;
  Rgb garment_color{40, 60, 140};
  std::string color_name;        // e.g. "navy", "charcoal", "white"
  double garment_yaw_deg = 0.0;  // layout rotation on the board
  GarmentGrid garment;
  std::vector<Wrinkle> wrinkles;
  // Garment structure (preset "garments", some household scans; empty elsewhere): the parts and
  // the thickness of one cloth layer lying loose on the board (m).
  std::vector<GarmentPart> structure;
  double layer_thickness = 0.0;
  std::string garment_style;     // e.g. "polo", "shirt", "trousers_front", ""
  std::string support = "board";  // "board" (ironing board) or "table" (a wide top, dishcloths)
  double drape_radius = 0.025;  // m, bend radius of the cloth over the board edge
  double drape_max = 0.25;      // m, longest hanging length kept
  HeadModel head;
  Eigen::Isometry3d robot_from_board = Eigen::Isometry3d::Identity();
  // Household scenes (preset "household"; empty/solid elsewhere, so the other presets are
  // unchanged): the garment's layout frame, colour patterns, the room and its objects.
  Vec2d garment_centre = Vec2d::Zero();  // board xy of the layout frame's origin
  Pattern garment_pattern;               // in the layout frame (u along the garment, v across)
  Pattern cover_pattern;                 // in the board's xy
  std::vector<Wall> walls;
  std::vector<SceneObject> objects;
  Rgb wall_fallback_color{150, 150, 150};  // colour of a vertex on no known surface
  // How a scan of this scene is exported (household plans mix them; the CLI can force them).
  bool export_up = true;        // record the up axis / frames in dataset.json
  bool export_color = true;     // write colour
  bool export_normals = false;  // write the TSDF normals (pointing to the free space seen)
  bool household() const { return !walls.empty() || !objects.empty() || preset == "household"; }
  // The garment layout frame's coordinates (u, v) of board xy p.
  Vec2d LayoutUv(const Vec2d& p_board) const;

  Eigen::Isometry3d BoardFromCamera(double pan_deg, double tilt_deg) const;
  // The scan frame: camera at (head.pan0_deg, head.tilt0_deg).
  Eigen::Isometry3d BoardFromScan() const;
  Eigen::Isometry3d RobotFromScan() const { return robot_from_board * BoardFromScan(); }
  Vec3d UpInScan() const;  // board +z expressed in the scan frame
};

// 3D board-frame position of the cloth at layout point p (on the top: (p, height(p)); beyond
// the outline: the drooping edge). `offset` is added along the cloth's outward normal (m).
Vec3d DrapePoint(const Scene& scene, const Vec2d& p_layout, double offset);

// ---------------------------------------------------------------------------------------------
// Ground truth
// ---------------------------------------------------------------------------------------------

struct LabelOptions {
  // Fraction of the wrinkle's current peak above which a cell is "visibly wrinkled": 0.25 of a
  // raised-cosine ridge is its central two thirds, about where a person draws the outline.
  double label_fraction = 0.25;
  // A wrinkle whose current peak is below this no longer counts (ironed flat): 2 mm, about
  // the height a KinectFusion mesh still resolves at 1 m.
  double min_wrinkle_height = 0.002;  // m
  void Check() const;
};

struct WrinkleState {
  int id = 0;                     // 1-based
  double peak_height = 0.0;       // m, current
  bool visible = false;           // peak_height >= min_wrinkle_height
  std::size_t labelled_cells = 0;
};

struct LabelGrid {
  std::vector<std::uint8_t> label;  // per GarmentGrid cell: 0 or the 1-based wrinkle id
  std::vector<WrinkleState> wrinkles;
  int visible_wrinkles = 0;
  std::size_t garment_cells = 0;   // mask cells on the board top
  std::size_t labelled_cells = 0;
};
LabelGrid ComputeLabelGrid(const Scene& scene, const LabelOptions& options = {});

// Vertex property "surface" of household scans uses these codes.
enum class Surface : std::uint8_t {
  kNone = 0, kFloor, kBoard, kLeg, kGarment, kWall, kFurniture, kObject
};
const char* ToString(Surface surface);  // "none", "floor", "board", ...
struct PointTruth {
  Surface surface = Surface::kNone;
  std::uint8_t label = 0;  // 1-based wrinkle id or 0
  Rgb color{0, 0, 0};      // unshaded surface colour
  std::uint8_t structure = 0;  // StructureKind of the garment cell (0 body / not garment)
};
// What the board-frame point p (a reconstructed vertex near a surface) lies on.
PointTruth ClassifyPoint(const Scene& scene, const LabelGrid& labels, const Vec3d& p_board);

// (Re)computes vertex_properties "label" and "garment" of a scan in the frame
// board_from_scan from the scene's current state.
void LabelScan(const Scene& scene, const Eigen::Isometry3d& board_from_scan,
               const LabelOptions& options, Scan* scan);

// Presses the garment flat under a rectangle (e.g. the iron's sole plate) on the board top:
// height = flat + keep_fraction * (height - flat) for cells inside it. keep_fraction in [0, 1].
void PressFlat(GarmentGrid* garment, const Vec2d& centre_board, double yaw_rad,
               const Vec2d& half_extents, double keep_fraction);

// ---------------------------------------------------------------------------------------------
// Scene generation
// ---------------------------------------------------------------------------------------------

// Presets: "paper10" (10 scans: 1 wrinkle x5, 2 wrinkles x5), "tune" (flat, 1, 2, 3 wrinkles),
// "mixed" (all garments and colours, 0-3 wrinkles), "hard" (white on light grey, dark on dark,
// wide shallow wrinkles, more sensor noise), "dense" (a 2-wrinkle scene for --points), "room"
// (the dense scene scanned with a wide sweep that takes in the floor: ~500k vertices),
// "garments" (12 by default: shirts / polos, trousers, towels and dishcloths with structure:
// collars, plackets, buttons, pockets, waistbands, hems, seams, folded sleeves; 4 of 12 flat,
// the others with compression crease families (tapered, branching, crossing) and painted bumps;
// dishcloths lie on a table; see creases.cc and structure.cc),
// "household" (12 by default: floor, walls at random distances incl. touching the board's back
// edge, a table / shelf / clutter box with tops near the board's height, an iron or a bottle
// on the board, striped / checked / dotted / printed garments and covers, low-contrast pairs,
// 0-3 wrinkles, a random sensor pose; per scan a mix of exports without up axis, without
// colour, with normals; see MakeHouseholdExtras in household.cc; half of the garments get the
// structure of "garments" and half of those with wrinkles a compression family, drawn from a
// stream of their own so that the rest of the scene is what it was before structure existed).
std::vector<std::string> PresetNames();
int PresetDefaultCount(const std::string& preset);  // @throws Error for an unknown preset

struct SceneOptions {
  std::string preset = "paper10";
  std::uint64_t seed = 1;  // with index, fully determines the scene
  int index = 0;           // scan number within the preset (its garment/wrinkle plan)
  void Check() const;      // @throws Error: unknown preset, index < 0
};
Scene MakeScene(const SceneOptions& options);  // robot placed with RobotPlacement{}

// Where the robot (and so its head camera) stands. The default reproduces the authors' view
// (camera 45 deg down, up in scan = (0,-1,-1)/sqrt 2, ~1.1 m from the board): the waist ends
// up at board (-0.12, -0.89, +0.10), which leaves the board's far half out of TEO's arm reach.
// For the closed loop, a steeper head tilt brings the robot closer (about 62 deg: waist at
// y ~ -0.45). The camera moves with the robot: scan frame, up axis and robot_from_scan follow.
struct RobotPlacement {
  double waist_above_board = 0.10;            // m, waist frame above the board top (assumed)
  double head_tilt_deg = 45.0;                // reference tilt (sweep centre), down positive
  Vec2d target_board = Vec2d(-0.12, 0.0);     // m, where the optical axis meets the board top
};
// Sets scene->head (tilt0) and scene->robot_from_board. @throws Error for a tilt out of (5, 89).
void PlaceRobot(const RobotPlacement& placement, Scene* scene);
// A free sensor (hand-held or on a tripod) instead of the robot's head: the scan frame becomes
// board_from_camera, the sweep pans/tilts about the camera's own centre; robot_from_board is
// kept. board_from_camera's rotation must be a proper rotation.
void PlaceFreeCamera(const Eigen::Isometry3d& board_from_camera, Scene* scene);

// ---------------------------------------------------------------------------------------------
// Scanner
// ---------------------------------------------------------------------------------------------

struct CameraIntrinsics {
  int width = 640, height = 480;        // px (Kinect / Xtion depth stream)
  double fx = 525.0, fy = 525.0;        // px, the usual Kinect calibration
  double cx = 319.5, cy = 239.5;        // px
};

struct ScannerOptions {
  CameraIntrinsics intrinsics;
  // Sweep: a serpentine over pan x tilt around the head's reference pose, like moving the neck
  // while KinectFusion integrates.
  int pan_steps = 7;
  int tilt_steps = 3;
  double pan_span_deg = 24.0;   // total pan range of the sweep
  double tilt_span_deg = 10.0;  // total tilt range
  // Depth noise (Nguyen et al. 2012, Kinect v1): sigma_z = a + b (z - 0.4)^2 [m], scaled.
  double noise_a = 0.0012;      // m
  double noise_b = 0.0019;      // 1/m
  double noise_scale = 1.0;     // multiplies sigma_z ("hard" uses 2)
  double min_range = 0.45;      // m, no depth closer
  double max_range = 3.5;       // m
  // Missing pixels at grazing angles: the dropout probability rises linearly from 0 at
  // grazing_start_deg to 1 at grazing_full_deg (angle between the ray and the surface normal).
  double grazing_start_deg = 65.0;
  double grazing_full_deg = 82.0;
  double random_dropout = 0.01;  // probability of a missing pixel anywhere
  // Structured-light effects (0 / false = off, the default of every preset but "household"):
  // depth from disparity quantised to steps of disparity_step_px (Kinect v1: 1/8 px, so the
  // depth step is z^2 * step / (fx * baseline), 3.2 mm at 1 m), the projector's shadow beside
  // foreground edges (no reading where the projector, `baseline` to the camera's +x, does not
  // see the surface) and pixels lost next to a depth jump of more than edge_jump.
  double disparity_step_px = 0.0;  // px
  double baseline = 0.075;         // m, projector to camera along the camera's +x
  bool projector_shadow = false;
  double edge_dropout = 0.0;       // probability of losing a pixel beside a depth jump
  double edge_jump = 0.02;         // m
  // TSDF fusion, restricted to a box around the board (board frame, m).
  double voxel = 0.0025;        // m; ~100k vertices for a board-top scene
  double truncation_voxels = 4; // truncation distance in voxels
  double margin_xy = 0.08;      // m, box beyond the board outline
  double box_z_min = -0.30;     // m, below the top (drooping edges)
  double box_z_max = 0.10;      // m, above the top
  LabelOptions labels;
  std::uint64_t seed = 0;       // noise seed (combined with the scene seed)
  int threads = 0;              // 0 = ironkit::DefaultThreads(); results do not depend on it
  void Check() const;
};
// The scanner settings a preset uses (e.g. "hard": noise_scale 2, more dropout).
ScannerOptions PresetScannerOptions(const std::string& preset);

// One simulated depth frame (metres along the optical axis, 0 = missing) and, for tests, the
// noise-free depth and the incidence angle per pixel.
struct DepthFrame {
  int width = 0, height = 0;
  std::vector<float> depth;        // noisy, 0 = missing
  std::vector<float> true_depth;   // noise-free, 0 = nothing hit / out of range
  std::vector<float> incidence_deg;  // angle between ray and surface normal
};
DepthFrame RenderDepth(const Scene& scene, const Eigen::Isometry3d& board_from_camera,
                       const ScannerOptions& options, std::uint64_t frame_seed);

// One organised RGB-D frame as a Kinect / Xtion delivers it, with per-pixel ground truth taken
// from the noise-free surface seen through each pixel (camera frame: x right, y down, z forward).
struct RgbdFrame {
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d board_from_camera = Eigen::Isometry3d::Identity();
  std::vector<float> depth;        // m along the optical axis, noisy, quantised; 0 = no reading
  std::vector<float> true_depth;   // noise-free; 0 = nothing in range
  std::vector<Rgb> color;          // registered colour (shifted by color_shift_px: bleeding)
  std::vector<std::uint8_t> surface;  // Surface code of the noise-free point
  std::vector<std::uint8_t> label;    // 1-based wrinkle id or 0
  std::size_t Index(int u, int v) const { return static_cast<std::size_t>(v) * intrinsics.width + u; }
};
struct RgbdFrameOptions {
  // Colour-to-depth misregistration (px, along +x): colour of a foreground edge bleeds onto
  // the background beside it, as with a factory-registered Kinect. 0 = exact registration.
  int color_shift_px = 1;
  std::uint64_t seed = 0;  // noise seed (combined with the scene seed)
  void Check() const;
};
// Renders the scene from the scan frame's camera (the head's reference pose: the same camera
// frame as the fused scan of the scene) with `scanner`'s noise and structured-light effects.
RgbdFrame SimulateRgbdFrame(const Scene& scene, const ScannerOptions& scanner,
                            const RgbdFrameOptions& options = {});
// The same from any camera pose with its own noise seed (frames of a sequence: synth
// --sequence); normals_board (optional): the true surface normal per pixel, board frame.
RgbdFrame SimulateRgbdFrameAt(const Scene& scene, const ScannerOptions& scanner, const RgbdFrameOptions& options,
                              const Eigen::Isometry3d& board_from_camera, std::uint64_t seed,
                              std::vector<Eigen::Vector3f>* normals_board = nullptr);
// The scanner's (pan, tilt) sweep in degrees, serpentine: SimulateKinfu's frames, in order.
std::vector<std::pair<double, double>> ScannerSweep(const Scene& scene, const ScannerOptions& options);

struct KinfuResult {
  Scan scan;                          // scan (camera) frame, "label" and "garment" properties
  Eigen::Isometry3d board_from_scan = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d robot_from_scan = Eigen::Isometry3d::Identity();
  Vec3d up_in_scan = Vec3d::UnitZ();
  int frames = 0;
  double missing_pixel_fraction = 0.0;  // over the frames' pixels that hit the scene
  std::size_t allocated_voxels = 0;
};
// Renders the sweep, fuses it into a TSDF and extracts the marching-cubes vertices (each
// zero crossing on a voxel edge once; no faces). Deterministic for (scene, options) whatever
// the thread count. @throws Error on invalid options.
KinfuResult SimulateKinfu(const Scene& scene, const ScannerOptions& options);
inline Scan SimulateKinfuScan(const Scene& scene, const ScannerOptions& options) {
  return SimulateKinfu(scene, options).scan;
}

// Dense benchmark scene: about `points` points sampled directly on the visible surfaces of
// the board top and the garment (jittered grid, small Gaussian noise), in the scan frame,
// with "label" and "garment".
struct DenseOptions {
  std::size_t points = 250000;
  double noise_sigma = 0.0003;  // m, along z
  std::uint64_t seed = 0;
  LabelOptions labels;
  void Check() const;
};
Scan SampleDenseScene(const Scene& scene, const DenseOptions& options);

}  // namespace ironkit::synth
