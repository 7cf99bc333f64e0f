// Simulated KinectFusion scan: RGB-D frames over a pan/tilt sweep, projective TSDF fusion in a
// sparse block volume around the board, marching-cubes vertex extraction.
//
// Own code instead of a library, for measured reasons:
// - depth frames come from a small z-buffer rasteriser over the garment's grid mesh (the
//   scene is a few hundred thousand 2 mm triangles; no off-screen GL context is allowed
//   outside render/, and PCL's simulation module needs one);
// - the TSDF is sparse (8^3 blocks allocated along the observed rays, ~5 % of the box), since
//   a dense box around a tilted board at 2.2 mm is ~60 M voxels;
// - vertices are the marching-cubes vertices (one per voxel edge with a sign change between
//   two observed voxels, linearly interpolated), extracted directly: VTK's vtkFlyingEdges3D /
//   vtkMarchingCubes need a dense image and cannot skip unobserved voxels, which would add
//   surfaces at the back of the truncation band. No faces are written (points-only PLY).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"
#include "core/threads.h"
#include "synth/internal.h"
#include "synth/scene.h"

namespace ironkit::synth {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr int kB = 8;  // block edge in voxels
constexpr int kB3 = kB * kB * kB;

struct Triangle {
  Eigen::Vector3f a, b, c;
};

// The non-analytic surfaces in the board frame: garment grid, board side walls, legs.
std::vector<Triangle> BuildMesh(const Scene& scene) {
  std::vector<Triangle> tris;
  const GarmentGrid& g = scene.garment;
  std::vector<Eigen::Vector3f> pos(static_cast<std::size_t>(g.nx) * g.ny);
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const std::size_t i = g.Index(ix, iy);
      if (g.mask[i]) pos[i] = DrapePoint(scene, g.CellCentre(ix, iy), 0.0).cast<float>();
    }
  for (int iy = 0; iy + 1 < g.ny; ++iy)
    for (int ix = 0; ix + 1 < g.nx; ++ix) {
      const std::size_t i00 = g.Index(ix, iy), i10 = i00 + 1, i01 = g.Index(ix, iy + 1),
                        i11 = i01 + 1;
      if (g.mask[i00] && g.mask[i10] && g.mask[i11]) tris.push_back({pos[i00], pos[i10], pos[i11]});
      if (g.mask[i00] && g.mask[i11] && g.mask[i01]) tris.push_back({pos[i00], pos[i11], pos[i01]});
    }
  const Board& b = scene.board;
  const std::vector<Vec2d> outline = b.Outline(256);
  for (std::size_t k = 0; k < outline.size(); ++k) {
    const Vec2d& p = outline[k];
    const Vec2d& q = outline[(k + 1) % outline.size()];
    Eigen::Vector3f p0(p.x(), p.y(), 0), q0(q.x(), q.y(), 0),
        p1(p.x(), p.y(), -b.thickness), q1(q.x(), q.y(), -b.thickness);
    tris.push_back({p0, q0, q1});
    tris.push_back({p0, q1, p1});
  }
  for (const Board::Leg& leg : b.legs) {  // octagonal prisms
    const Vec3d axis = (leg.bottom - leg.top).normalized();
    const Vec3d u = axis.cross(Vec3d::UnitX()).normalized(), v = axis.cross(u);
    for (int k = 0; k < 8; ++k) {
      const double a0 = 2 * kPi * k / 8, a1 = 2 * kPi * (k + 1) / 8;
      const Vec3d r0 = leg.radius * (std::cos(a0) * u + std::sin(a0) * v);
      const Vec3d r1 = leg.radius * (std::cos(a1) * u + std::sin(a1) * v);
      const Eigen::Vector3f t0 = (leg.top + r0).cast<float>(), t1 = (leg.top + r1).cast<float>(),
                            b0 = (leg.bottom + r0).cast<float>(), b1 = (leg.bottom + r1).cast<float>();
      tris.push_back({t0, t1, b1});
      tris.push_back({t0, b1, b0});
    }
  }
  // Household furniture and objects: boxes (6 faces) and 24-sided cylinders with a top cap.
  for (const SceneObject& o : scene.objects)
    for (const SceneObject::Part& part : o.parts) {
      const double c = std::cos(part.yaw), sn = std::sin(part.yaw);
      auto at = [&](double u, double v, double z) {
        return Eigen::Vector3f(static_cast<float>(part.centre.x() + c * u - sn * v),
                               static_cast<float>(part.centre.y() + sn * u + c * v),
                               static_cast<float>(part.centre.z() + z));
      };
      const double hz = part.half.z();
      if (part.cylinder) {
        const double r = part.half.x();
        const Eigen::Vector3f top = at(0, 0, hz);
        for (int k = 0; k < 24; ++k) {
          const double a0 = 2 * kPi * k / 24, a1 = 2 * kPi * (k + 1) / 24;
          const Eigen::Vector3f t0 = at(r * std::cos(a0), r * std::sin(a0), hz),
                                t1 = at(r * std::cos(a1), r * std::sin(a1), hz),
                                b0 = at(r * std::cos(a0), r * std::sin(a0), -hz),
                                b1 = at(r * std::cos(a1), r * std::sin(a1), -hz);
          tris.push_back({t0, t1, b1});
          tris.push_back({t0, b1, b0});
          tris.push_back({top, t0, t1});
        }
        continue;
      }
      const double hx = part.half.x(), hy = part.half.y();
      Eigen::Vector3f v[8];
      for (int k = 0; k < 8; ++k) v[k] = at(k & 1 ? hx : -hx, k & 2 ? hy : -hy, k & 4 ? hz : -hz);
      const int quads[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
      for (const auto& q : quads) {
        tris.push_back({v[q[0]], v[q[1]], v[q[2]]});
        tris.push_back({v[q[0]], v[q[2]], v[q[3]]});
      }
    }
  return tris;
}

// Noise-free render into true_depth / incidence.
// normals_board (optional): the surface normal per pixel in the board frame, facing the camera.
void Rasterise(const Scene& scene, const std::vector<Triangle>& tris,
               const Eigen::Isometry3d& board_from_camera, const ScannerOptions& o,
               DepthFrame* f, std::vector<Eigen::Vector3f>* normals_board = nullptr) {
  const CameraIntrinsics& K = o.intrinsics;
  const int W = K.width, H = K.height;
  f->width = W;
  f->height = H;
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> zbuf(static_cast<std::size_t>(W) * H, inf);
  f->incidence_deg.assign(zbuf.size(), 0.f);
  if (normals_board) normals_board->assign(zbuf.size(), Eigen::Vector3f::UnitZ());
  const Eigen::Matrix3d R = board_from_camera.rotation();
  auto in_room = [&](const Vec3d& p, const Wall* except) {
    for (const Wall& w : scene.walls)
      if (&w != except && w.Distance(p.head<2>()) < -1e-9) return false;
    return true;
  };
  const Vec3d origin = board_from_camera.translation();
  // Analytic planes: the board top (inside its outline) and the floor.
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const Vec3d ray_cam((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const Vec3d d = R * ray_cam;
      if (d.z() >= 0) continue;
      const double cos_inc = std::abs(d.z()) / d.norm();
      for (double plane_z : {0.0, -scene.board.height}) {
        const double t = (plane_z - origin.z()) / d.z();  // = depth along the optical axis
        if (t <= 0) continue;
        const Vec3d p = origin + t * d;
        if (plane_z == 0.0 && !scene.board.Contains(p.head<2>())) continue;
        if (plane_z != 0.0 && !in_room(p, nullptr)) continue;
        const std::size_t i = static_cast<std::size_t>(v) * W + u;
        if (t < zbuf[i]) {
          zbuf[i] = static_cast<float>(t);
          f->incidence_deg[i] = static_cast<float>(std::acos(std::min(1.0, cos_inc)) * 180 / kPi);
          if (normals_board) (*normals_board)[i] = Eigen::Vector3f::UnitZ();
        }
      }
      for (const Wall& w : scene.walls) {  // vertical planes, floor to top, facing the room
        const double dn = w.normal.dot(d.head<2>());
        if (dn >= 0) continue;
        const double t = -w.Distance(origin.head<2>()) / dn;
        if (t <= 0) continue;
        const Vec3d p = origin + t * d;
        if (p.z() < -scene.board.height || p.z() > w.top || !in_room(p, &w)) continue;
        const std::size_t i = static_cast<std::size_t>(v) * W + u;
        if (t < zbuf[i]) {
          zbuf[i] = static_cast<float>(t);
          f->incidence_deg[i] = static_cast<float>(std::acos(std::min(1.0, -dn / d.norm())) * 180 / kPi);
          if (normals_board) (*normals_board)[i] = Eigen::Vector3f(w.normal.x(), w.normal.y(), 0.f);
        }
      }
    }
  const Eigen::Isometry3f cam_from_board = board_from_camera.inverse().cast<float>();
  const float fx = K.fx, fy = K.fy, cx = K.cx, cy = K.cy;
  for (const Triangle& tri : tris) {
    const Eigen::Vector3f a = cam_from_board * tri.a, b = cam_from_board * tri.b,
                          c = cam_from_board * tri.c;
    if (a.z() < 0.1f || b.z() < 0.1f || c.z() < 0.1f) continue;
    const float ua = fx * a.x() / a.z() + cx, va = fy * a.y() / a.z() + cy;
    const float ub = fx * b.x() / b.z() + cx, vb = fy * b.y() / b.z() + cy;
    const float uc = fx * c.x() / c.z() + cx, vc = fy * c.y() / c.z() + cy;
    const int u0 = std::max(0, static_cast<int>(std::ceil(std::min({ua, ub, uc}))));
    const int u1 = std::min(W - 1, static_cast<int>(std::floor(std::max({ua, ub, uc}))));
    const int v0 = std::max(0, static_cast<int>(std::ceil(std::min({va, vb, vc}))));
    const int v1 = std::min(H - 1, static_cast<int>(std::floor(std::max({va, vb, vc}))));
    if (u0 > u1 || v0 > v1) continue;
    const float area = (ub - ua) * (vc - va) - (uc - ua) * (vb - va);
    if (std::abs(area) < 1e-12f) continue;
    Eigen::Vector3f n = (b - a).cross(c - a);
    const float nn = n.norm();
    if (nn <= 0) continue;
    n /= nn;
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        const float w0 = ((ub - u) * (vc - v) - (uc - u) * (vb - v)) / area;
        const float w1 = ((uc - u) * (va - v) - (ua - u) * (vc - v)) / area;
        const float w2 = 1.f - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const float z = 1.f / (w0 / a.z() + w1 / b.z() + w2 / c.z());  // perspective-correct
        const std::size_t i = static_cast<std::size_t>(v) * W + u;
        if (z < zbuf[i]) {
          zbuf[i] = z;
          const Eigen::Vector3f ray((u - cx) / fx, (v - cy) / fy, 1.f);
          const float cos_inc = std::abs(n.dot(ray)) / ray.norm();
          f->incidence_deg[i] = static_cast<float>(std::acos(std::min(1.f, cos_inc)) * 180 / kPi);
          if (normals_board) {
            const Eigen::Vector3f nc = n.dot(ray) > 0 ? Eigen::Vector3f(-n) : n;
            (*normals_board)[i] = (board_from_camera.rotation().cast<float>() * nc);
          }
        }
      }
  }
  f->true_depth.resize(zbuf.size());
  for (std::size_t i = 0; i < zbuf.size(); ++i) {
    const float z = zbuf[i];
    f->true_depth[i] = (z == inf || z < o.min_range || z > o.max_range) ? 0.f : z;
  }
}

// Disparity quantisation, projector shadows and lost edge pixels (ScannerOptions); off by
// default. Uses its own RNG stream, so the depth noise of the other presets is unchanged.
void StructuredLightEffects(const ScannerOptions& o, std::uint64_t frame_seed, DepthFrame* f) {
  const int W = f->width, H = f->height;
  const double fb = o.intrinsics.fx * o.baseline;
  if (o.projector_shadow) {
    // The projector sits `baseline` to the camera's +x: a pixel is lit only when no nearer
    // surface to its right covers the same projector column p = u - fx b / z.
    std::vector<std::uint8_t> shadow(f->true_depth.size(), 0);
    for (int v = 0; v < H; ++v) {
      double min_p = std::numeric_limits<double>::infinity();
      for (int u = W - 1; u >= 0; --u) {
        const std::size_t i = static_cast<std::size_t>(v) * W + u;
        const double z = f->true_depth[i];
        if (z <= 0) continue;
        const double p = u - fb / z;
        if (min_p < p - 0.5) shadow[i] = 1;
        min_p = std::min(min_p, p);
      }
    }
    for (std::size_t i = 0; i < shadow.size(); ++i)
      if (shadow[i]) f->depth[i] = 0.f;
  }
  if (o.edge_dropout > 0) {
    internal::Rng rng(internal::MixSeed(frame_seed, 0xED6Eull));
    std::vector<std::uint8_t> drop(f->true_depth.size(), 0);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * W + u;
        const double r = rng.Uniform();
        const float z = f->true_depth[i];
        if (z <= 0) continue;
        bool edge = false;
        const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
        for (int k = 0; k < 4 && !edge; ++k) {
          const int uu = u + du[k], vv = v + dv[k];
          if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
          const float zn = f->true_depth[static_cast<std::size_t>(vv) * W + uu];
          edge = zn <= 0 || std::abs(zn - z) > o.edge_jump;
        }
        if (edge && r < o.edge_dropout) drop[i] = 1;
      }
    for (std::size_t i = 0; i < drop.size(); ++i)
      if (drop[i]) f->depth[i] = 0.f;
  }
  if (o.disparity_step_px > 0) {
    for (float& z : f->depth) {
      if (z <= 0) continue;
      const double disparity = std::round(fb / z / o.disparity_step_px) * o.disparity_step_px;
      z = disparity > 0 ? static_cast<float>(fb / disparity) : 0.f;
    }
  }
}

// Kinect noise and missing pixels; one RNG stream per frame.
void AddSensorEffects(const ScannerOptions& o, std::uint64_t frame_seed, DepthFrame* f) {
  internal::Rng rng(frame_seed);
  f->depth.assign(f->true_depth.size(), 0.f);
  for (std::size_t i = 0; i < f->true_depth.size(); ++i) {
    const double u_drop = rng.Uniform(), u_graze = rng.Uniform(), g = rng.Normal();
    const double z = f->true_depth[i];
    if (z <= 0) continue;
    const double inc = f->incidence_deg[i];
    const double p_graze = std::clamp((inc - o.grazing_start_deg) /
                                          (o.grazing_full_deg - o.grazing_start_deg), 0.0, 1.0);
    if (u_drop < o.random_dropout || u_graze < p_graze) continue;
    const double theta = std::min(inc, 89.0) * kPi / 180.0;
    // Nguyen et al. 2012: axial sigma grows with depth squared and near grazing angles.
    const double sigma = o.noise_scale * (o.noise_a + o.noise_b * (z - 0.4) * (z - 0.4) +
                                          0.0001 / std::sqrt(z) * theta * theta /
                                              ((0.5 * kPi - theta) * (0.5 * kPi - theta)));
    f->depth[i] = static_cast<float>(z + sigma * g);
  }
  StructuredLightEffects(o, frame_seed, f);
}

std::vector<std::pair<double, double>> SweepAngles(const Scene& scene, const ScannerOptions& o) {
  std::vector<std::pair<double, double>> out;
  for (int t = 0; t < o.tilt_steps; ++t) {
    const double tilt = scene.head.tilt0_deg +
                        (o.tilt_steps > 1 ? o.tilt_span_deg * (t / (o.tilt_steps - 1.0) - 0.5) : 0.0);
    for (int k = 0; k < o.pan_steps; ++k) {
      const int kk = (t % 2 == 0) ? k : o.pan_steps - 1 - k;  // serpentine
      const double pan = scene.head.pan0_deg +
                         (o.pan_steps > 1 ? o.pan_span_deg * (kk / (o.pan_steps - 1.0) - 0.5) : 0.0);
      out.emplace_back(pan, tilt);
    }
  }
  return out;
}

// Sparse TSDF in the scan frame.
struct Volume {
  double voxel = 0, mu = 0;
  Vec3d min_corner;  // scan frame, corner of block (0,0,0)
  int nbx = 0, nby = 0, nbz = 0;
  std::vector<int> block_of;        // per block cell: index into blocks, -1 unallocated
  std::vector<int> block_cell;      // per allocated block: its block cell
  std::vector<float> tsdf, weight;  // kB3 per allocated block
  // Board-frame box that bounds what is fused.
  Eigen::Isometry3d board_from_scan;
  Eigen::AlignedBox3d box_board;

  bool InBox(const Vec3d& p_scan) const { return box_board.contains(board_from_scan * p_scan); }
  int Cell(int bx, int by, int bz) const { return (bz * nby + by) * nbx + bx; }
  // Value of voxel (gx, gy, gz); false when unobserved.
  bool Get(long gx, long gy, long gz, float* value) const {
    if (gx < 0 || gy < 0 || gz < 0) return false;
    const long bx = gx / kB, by = gy / kB, bz = gz / kB;
    if (bx >= nbx || by >= nby || bz >= nbz) return false;
    const int b = block_of[Cell(bx, by, bz)];
    if (b < 0) return false;
    const int li = ((gz % kB) * kB + (gy % kB)) * kB + (gx % kB);
    const std::size_t i = static_cast<std::size_t>(b) * kB3 + li;
    if (weight[i] <= 0) return false;
    *value = tsdf[i];
    return true;
  }
};

}  // namespace

void ScannerOptions::Check() const {
  IRONKIT_CHECK_OPTION(intrinsics.width > 0 && intrinsics.height > 0, "ScannerOptions.intrinsics.width/height",
                       intrinsics.width, "> 0 (both)");
  IRONKIT_CHECK_OPTION(intrinsics.fx > 0 && intrinsics.fy > 0, "ScannerOptions.intrinsics.fx/fy",
                       intrinsics.fx, "> 0");
  IRONKIT_CHECK_OPTION(pan_steps >= 1 && pan_steps <= 200, "ScannerOptions.pan_steps", pan_steps, "in [1, 200]");
  IRONKIT_CHECK_OPTION(tilt_steps >= 1 && tilt_steps <= 200, "ScannerOptions.tilt_steps", tilt_steps, "in [1, 200]");
  IRONKIT_CHECK_OPTION(noise_a >= 0, "ScannerOptions.noise_a", noise_a, ">= 0");
  IRONKIT_CHECK_OPTION(noise_b >= 0, "ScannerOptions.noise_b", noise_b, ">= 0");
  IRONKIT_CHECK_OPTION(noise_scale >= 0, "ScannerOptions.noise_scale", noise_scale, ">= 0");
  IRONKIT_CHECK_OPTION(min_range > 0 && min_range < max_range, "ScannerOptions.min_range", min_range,
                       "in (0, max_range)");
  IRONKIT_CHECK_OPTION(grazing_start_deg >= 0 && grazing_start_deg < grazing_full_deg &&
                           grazing_full_deg <= 90,
                       "ScannerOptions.grazing_start_deg", grazing_start_deg,
                       "in [0, grazing_full_deg) with grazing_full_deg <= 90");
  IRONKIT_CHECK_OPTION(random_dropout >= 0 && random_dropout < 1, "ScannerOptions.random_dropout",
                       random_dropout, "in [0, 1)");
  IRONKIT_CHECK_OPTION(voxel >= 0.0005 && voxel <= 0.05, "ScannerOptions.voxel", voxel,
                       "in [0.0005, 0.05] m");
  IRONKIT_CHECK_OPTION(truncation_voxels >= 1.5 && truncation_voxels <= 20,
                       "ScannerOptions.truncation_voxels", truncation_voxels, "in [1.5, 20]");
  IRONKIT_CHECK_OPTION(margin_xy >= 0 && margin_xy <= 1, "ScannerOptions.margin_xy", margin_xy, "in [0, 1] m");
  IRONKIT_CHECK_OPTION(box_z_min < 0 && box_z_max > 0, "ScannerOptions.box_z_min/box_z_max",
                       box_z_min, "< 0 with box_z_max > 0");
  IRONKIT_CHECK_OPTION(threads >= 0, "ScannerOptions.threads", threads, ">= 0");
  IRONKIT_CHECK_OPTION(disparity_step_px >= 0 && disparity_step_px <= 2, "ScannerOptions.disparity_step_px",
                       disparity_step_px, "in [0, 2] px");
  IRONKIT_CHECK_OPTION(baseline > 0 && baseline < 1, "ScannerOptions.baseline", baseline, "in (0, 1) m");
  IRONKIT_CHECK_OPTION(edge_dropout >= 0 && edge_dropout <= 1, "ScannerOptions.edge_dropout", edge_dropout,
                       "in [0, 1]");
  IRONKIT_CHECK_OPTION(edge_jump > 0, "ScannerOptions.edge_jump", edge_jump, "> 0 m");
  labels.Check();
}

DepthFrame RenderDepth(const Scene& scene, const Eigen::Isometry3d& board_from_camera,
                       const ScannerOptions& options, std::uint64_t frame_seed) {
  options.Check();
  const std::vector<Triangle> tris = BuildMesh(scene);
  DepthFrame f;
  Rasterise(scene, tris, board_from_camera, options, &f);
  AddSensorEffects(options, frame_seed, &f);
  return f;
}

KinfuResult SimulateKinfu(const Scene& scene, const ScannerOptions& o) {
  o.Check();
  const int threads = ResolveThreads(o.threads);
  KinfuResult res;
  res.board_from_scan = scene.BoardFromScan();
  res.robot_from_scan = scene.RobotFromScan();
  res.up_in_scan = scene.UpInScan();
  const Eigen::Isometry3d scan_from_board = res.board_from_scan.inverse();

  // 1. Frames (independent, rendered in parallel; each has its own RNG stream).
  const auto angles = SweepAngles(scene, o);
  const int nf = static_cast<int>(angles.size());
  res.frames = nf;
  const std::vector<Triangle> tris = BuildMesh(scene);
  std::vector<DepthFrame> frames(nf);
  std::vector<Eigen::Isometry3d> scan_from_cam(nf);
  const std::uint64_t base_seed = internal::MixSeed(scene.seed, static_cast<std::uint64_t>(scene.index), o.seed + 0x5CA11ull);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (int k = 0; k < nf; ++k) {
    const Eigen::Isometry3d board_from_cam = scene.BoardFromCamera(angles[k].first, angles[k].second);
    scan_from_cam[k] = scan_from_board * board_from_cam;
    Rasterise(scene, tris, board_from_cam, o, &frames[k]);
    AddSensorEffects(o, internal::MixSeed(base_seed, static_cast<std::uint64_t>(k)), &frames[k]);
  }
  std::size_t hit = 0, missing = 0;
  for (const DepthFrame& f : frames)
    for (std::size_t i = 0; i < f.depth.size(); ++i)
      if (f.true_depth[i] > 0) {
        ++hit;
        if (f.depth[i] <= 0) ++missing;
      }
  res.missing_pixel_fraction = hit ? static_cast<double>(missing) / hit : 0.0;

  // 2. Volume: box around the board (board frame), its bounding box in the scan frame.
  Volume vol;
  vol.voxel = o.voxel;
  vol.mu = o.truncation_voxels * o.voxel;
  vol.board_from_scan = res.board_from_scan;
  const Board& b = scene.board;
  vol.box_board = Eigen::AlignedBox3d(
      Vec3d(-0.5 * b.length - o.margin_xy, -b.tail_half_width - o.margin_xy, o.box_z_min),
      Vec3d(0.5 * b.length + o.margin_xy, b.tail_half_width + o.margin_xy, o.box_z_max));
  Eigen::AlignedBox3d box_scan;
  for (int c = 0; c < 8; ++c) box_scan.extend(scan_from_board * vol.box_board.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
  const double block_size = kB * o.voxel;
  vol.min_corner = box_scan.min();
  const Vec3d ext = box_scan.max() - box_scan.min();
  vol.nbx = static_cast<int>(std::ceil(ext.x() / block_size)) + 1;
  vol.nby = static_cast<int>(std::ceil(ext.y() / block_size)) + 1;
  vol.nbz = static_cast<int>(std::ceil(ext.z() / block_size)) + 1;
  vol.block_of.assign(static_cast<std::size_t>(vol.nbx) * vol.nby * vol.nbz, -1);
  std::vector<int> stamp(vol.block_of.size(), -1);

  const CameraIntrinsics& K = o.intrinsics;
  const int W = K.width, H = K.height;
  for (int k = 0; k < nf; ++k) {
    const DepthFrame& f = frames[k];
    const Eigen::Isometry3d& T = scan_from_cam[k];
    const Eigen::Isometry3d cam_from_scan = T.inverse();
    const Vec3d centre = T.translation();
    std::vector<int> touched;
    // Allocate the blocks along each observed ray within the truncation band.
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const float d = f.depth[static_cast<std::size_t>(v) * W + u];
        if (d <= 0) continue;
        const Vec3d ray = T.rotation() * Vec3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        const double len = d * ray.norm();
        const Vec3d dir = ray.normalized();
        for (double s = -vol.mu; s <= vol.mu + 1e-12; s += 0.5 * o.voxel) {
          const Vec3d p = centre + (len + s) * dir;
          if (!vol.InBox(p)) continue;
          const Vec3d rel = (p - vol.min_corner) / block_size;
          const int bx = static_cast<int>(rel.x()), by = static_cast<int>(rel.y()), bz = static_cast<int>(rel.z());
          if (rel.x() < 0 || rel.y() < 0 || rel.z() < 0 || bx >= vol.nbx || by >= vol.nby || bz >= vol.nbz) continue;
          const int cell = vol.Cell(bx, by, bz);
          if (stamp[cell] == k) continue;
          stamp[cell] = k;
          if (vol.block_of[cell] < 0) {
            vol.block_of[cell] = static_cast<int>(vol.block_cell.size());
            vol.block_cell.push_back(cell);
            vol.tsdf.resize(vol.tsdf.size() + kB3, 0.f);
            vol.weight.resize(vol.weight.size() + kB3, 0.f);
          }
          touched.push_back(cell);
        }
      }
    std::sort(touched.begin(), touched.end());
    // Projective TSDF update of every voxel of the touched blocks (KinectFusion's rule).
    const Eigen::Matrix3d Rc = cam_from_scan.rotation();
    const Vec3d tc = cam_from_scan.translation();
#pragma omp parallel for num_threads(threads) schedule(static)
    for (std::size_t ti = 0; ti < touched.size(); ++ti) {
      const int cell = touched[ti];
      const int bx = cell % vol.nbx, by = (cell / vol.nbx) % vol.nby, bz = cell / (vol.nbx * vol.nby);
      const std::size_t base = static_cast<std::size_t>(vol.block_of[cell]) * kB3;
      for (int z = 0; z < kB; ++z)
        for (int y = 0; y < kB; ++y)
          for (int x = 0; x < kB; ++x) {
            const Vec3d p = vol.min_corner + o.voxel * Vec3d(bx * kB + x + 0.5, by * kB + y + 0.5, bz * kB + z + 0.5);
            const Vec3d pc = Rc * p + tc;
            if (pc.z() <= 0.05) continue;
            const long u = std::lround(K.fx * pc.x() / pc.z() + K.cx);
            const long v = std::lround(K.fy * pc.y() / pc.z() + K.cy);
            if (u < 0 || v < 0 || u >= W || v >= H) continue;
            const float d = f.depth[static_cast<std::size_t>(v) * W + u];
            if (d <= 0) continue;
            const double lambda = std::sqrt(1.0 + (pc.x() / pc.z()) * (pc.x() / pc.z()) +
                                            (pc.y() / pc.z()) * (pc.y() / pc.z()));
            const double sdf = (d - pc.z()) * lambda;
            if (sdf < -vol.mu) continue;
            const float t = static_cast<float>(std::min(1.0, sdf / vol.mu));
            const std::size_t i = base + (z * kB + y) * kB + x;
            const float w = vol.weight[i];
            vol.tsdf[i] = (vol.tsdf[i] * w + t) / (w + 1.f);
            vol.weight[i] = std::min(w + 1.f, 128.f);
          }
    }
  }
  res.allocated_voxels = vol.block_cell.size() * kB3;
  frames.clear();
  frames.shrink_to_fit();

  // 3. Marching-cubes vertices, blocks in cell order (deterministic), with TSDF normals.
  std::vector<int> order(vol.block_cell);
  std::sort(order.begin(), order.end());
  std::vector<std::vector<Eigen::Vector3f>> pts(order.size());
  std::vector<std::vector<Eigen::Vector3f>> nrm(order.size());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 16)
  for (std::size_t oi = 0; oi < order.size(); ++oi) {
    const int cell = order[oi];
    const long bx = cell % vol.nbx, by = (cell / vol.nbx) % vol.nby, bz = cell / (vol.nbx * vol.nby);
    for (int z = 0; z < kB; ++z)
      for (int y = 0; y < kB; ++y)
        for (int x = 0; x < kB; ++x) {
          const long gx = bx * kB + x, gy = by * kB + y, gz = bz * kB + z;
          float a;
          if (!vol.Get(gx, gy, gz, &a)) continue;
          for (int axis = 0; axis < 3; ++axis) {
            const long nx = gx + (axis == 0), ny = gy + (axis == 1), nz = gz + (axis == 2);
            float bval;
            if (!vol.Get(nx, ny, nz, &bval)) continue;
            if ((a < 0) == (bval < 0) || std::abs(a - bval) > 0.5f) continue;
            const double t = a / (a - bval);
            Vec3d p = vol.min_corner + o.voxel * Vec3d(gx + 0.5, gy + 0.5, gz + 0.5);
            p[axis] += t * o.voxel;
            if (!vol.InBox(p)) continue;
            // Normal: central differences at the nearer voxel (one-sided where unobserved).
            const long cx = t < 0.5 ? gx : nx, cy = t < 0.5 ? gy : ny, cz = t < 0.5 ? gz : nz;
            Vec3d grad;
            float c0 = 0.f;
            vol.Get(cx, cy, cz, &c0);
            for (int ax = 0; ax < 3; ++ax) {
              float lo, hi;
              const long dx = ax == 0, dy = ax == 1, dz = ax == 2;
              const bool has_hi = vol.Get(cx + dx, cy + dy, cz + dz, &hi);
              const bool has_lo = vol.Get(cx - dx, cy - dy, cz - dz, &lo);
              grad[ax] = has_hi && has_lo ? 0.5 * (hi - lo) : has_hi ? hi - c0 : has_lo ? c0 - lo : 0.0;
            }
            pts[oi].push_back(p.cast<float>());
            nrm[oi].push_back(grad.cast<float>());
          }
        }
  }
  std::vector<Vec3f> points;
  std::vector<Eigen::Vector3f> normals;
  for (std::size_t oi = 0; oi < order.size(); ++oi) {
    points.insert(points.end(), pts[oi].begin(), pts[oi].end());
    normals.insert(normals.end(), nrm[oi].begin(), nrm[oi].end());
  }

  // 4. Colours and ground truth from the scene.
  const LabelGrid labels = ComputeLabelGrid(scene, o.labels);
  const std::size_t n = points.size();
  std::vector<Rgb> colors(n);
  std::vector<double> label(n), garment(n);
  const bool household = scene.household();
  std::vector<double> surface(household ? n : 0), structure(scene.structure.empty() ? 0 : n);
  const std::uint64_t color_seed = internal::MixSeed(base_seed, 0xC0104ull);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d p_board = res.board_from_scan * points[i].cast<double>();
    const PointTruth truth = ClassifyPoint(scene, labels, p_board);
    Vec3d nb = res.board_from_scan.rotation() * normals[i].cast<double>();
    if (nb.norm() < 1e-9) nb = Vec3d::UnitZ();
    internal::Rng jr(internal::MixSeed(color_seed, i));
    const Rgb none = household ? scene.wall_fallback_color : scene.board.cover_color;
    const Rgb base = truth.surface == Surface::kNone ? none : truth.color;
    colors[i] = internal::Shade(base, nb, 0.03 * (2.0 * jr.Uniform() - 1.0));
    label[i] = truth.label;
    garment[i] = truth.surface == Surface::kGarment ? 1.0 : 0.0;
    if (household) surface[i] = static_cast<double>(truth.surface);
    if (!structure.empty()) structure[i] = truth.structure;
  }
  if (household && scene.export_normals) {
    // The TSDF gradient points from behind the surface to the free space the camera saw.
    res.scan.normals.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      Eigen::Vector3f g = normals[i];
      if (g.norm() < 1e-12f) g = -points[i];
      res.scan.normals[i] = g.normalized();
    }
  }
  std::vector<Vec3f> kept_normals = std::move(res.scan.normals);
  res.scan = MakeScan(std::move(points), std::move(colors));
  res.scan.normals = std::move(kept_normals);
  res.scan.vertex_properties["label"] = std::move(label);
  res.scan.vertex_properties["garment"] = std::move(garment);
  if (household) res.scan.vertex_properties["surface"] = std::move(surface);
  if (!structure.empty()) res.scan.vertex_properties["structure"] = std::move(structure);
  return res;
}

void RgbdFrameOptions::Check() const {
  IRONKIT_CHECK_OPTION(color_shift_px >= 0 && color_shift_px <= 8, "RgbdFrameOptions.color_shift_px",
                       color_shift_px, "in [0, 8] px");
}

std::vector<std::pair<double, double>> ScannerSweep(const Scene& scene, const ScannerOptions& options) {
  return SweepAngles(scene, options);
}

RgbdFrame SimulateRgbdFrame(const Scene& scene, const ScannerOptions& scanner,
                            const RgbdFrameOptions& options) {
  const std::uint64_t seed =
      internal::MixSeed(scene.seed, static_cast<std::uint64_t>(scene.index), options.seed + 0xF4A3Eull);
  return SimulateRgbdFrameAt(scene, scanner, options, scene.BoardFromScan(), seed);
}

RgbdFrame SimulateRgbdFrameAt(const Scene& scene, const ScannerOptions& scanner, const RgbdFrameOptions& options,
                              const Eigen::Isometry3d& board_from_camera, std::uint64_t seed,
                              std::vector<Eigen::Vector3f>* normals_board) {
  scanner.Check();
  options.Check();
  RgbdFrame out;
  out.intrinsics = scanner.intrinsics;
  out.board_from_camera = board_from_camera;
  const std::vector<Triangle> tris = BuildMesh(scene);
  DepthFrame f;
  std::vector<Eigen::Vector3f> normals;
  Rasterise(scene, tris, out.board_from_camera, scanner, &f, &normals);
  AddSensorEffects(scanner, seed, &f);
  out.depth = std::move(f.depth);
  out.true_depth = std::move(f.true_depth);
  const CameraIntrinsics& K = scanner.intrinsics;
  const int W = K.width, H = K.height;
  const std::size_t n = static_cast<std::size_t>(W) * H;
  const LabelGrid labels = ComputeLabelGrid(scene, scanner.labels);
  std::vector<Rgb> rendered(n, scene.wall_fallback_color);
  out.surface.assign(n, 0);
  out.label.assign(n, 0);
  internal::Rng jitter(internal::MixSeed(seed, 0xC0104ull));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * W + u;
      const double j = 0.03 * (2.0 * jitter.Uniform() - 1.0);
      const double z = out.true_depth[i];
      if (z <= 0) continue;
      const Vec3d p_cam(z * (u - K.cx) / K.fx, z * (v - K.cy) / K.fy, z);
      const PointTruth truth = ClassifyPoint(scene, labels, out.board_from_camera * p_cam);
      out.surface[i] = static_cast<std::uint8_t>(truth.surface);
      out.label[i] = truth.label;
      const Rgb none = scene.household() ? scene.wall_fallback_color : scene.board.cover_color;
      rendered[i] = internal::Shade(truth.surface == Surface::kNone ? none : truth.color,
                                    normals[i].cast<double>(), j);
    }
  out.color.resize(n);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      out.color[static_cast<std::size_t>(v) * W + u] =
          rendered[static_cast<std::size_t>(v) * W + std::min(W - 1, u + options.color_shift_px)];
  if (normals_board) *normals_board = std::move(normals);
  return out;
}

}  // namespace ironkit::synth
