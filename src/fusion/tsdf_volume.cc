// Sparse TSDF volume (tsdf_volume.h). Own code rather than a library's: PCL's KinFu is
// CUDA-only, Open3D is no Debian build dependency of ours (and its CPU integrate is the speed
// to beat, bench/fuse_vs_open3d.py); the marching-cubes tables are PCL's (pcl::edgeTable,
// pcl::triTable, Paul Bourke's), reused through its header.
#include "fusion/tsdf_volume.h"

#include <omp.h>
#include <pcl/surface/marching_cubes.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/check.h"
#include "core/threads.h"

namespace ironkit::fusion {
namespace {

constexpr int kB = 8;  // block edge in voxels
constexpr int kB3 = kB * kB * kB;
constexpr std::int64_t kKeyOffset = 1 << 20;

struct Block {
  float tsdf[kB3];
  float weight[kB3];
  float rgb[3][kB3];
  float color_weight[kB3];  // colour only from readings within the band (not free space)
};
constexpr double kBlockMb = sizeof(Block) / (1024.0 * 1024.0);

inline std::uint64_t KeyOf(std::int64_t bx, std::int64_t by, std::int64_t bz) {
  return (static_cast<std::uint64_t>(bx + kKeyOffset) << 42) | (static_cast<std::uint64_t>(by + kKeyOffset) << 21) |
         static_cast<std::uint64_t>(bz + kKeyOffset);
}
inline Eigen::Vector3i BlockOfKey(std::uint64_t key) {
  const std::int64_t m = (1 << 21) - 1;
  return Eigen::Vector3i(static_cast<int>(static_cast<std::int64_t>(key >> 42) - kKeyOffset),
                         static_cast<int>(static_cast<std::int64_t>((key >> 21) & m) - kKeyOffset),
                         static_cast<int>(static_cast<std::int64_t>(key & m) - kKeyOffset));
}
inline int Local(int x, int y, int z) { return (z * kB + y) * kB + x; }
inline int FloorDiv8(int g) { return g >> 3; }  // arithmetic shift: floor for negatives too

double ReadProcKb(const char* file, const char* field) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field, 0) != 0) continue;
    std::istringstream s(line.substr(std::string(field).size()));
    double kb = 0;
    s >> kb;
    return kb;
  }
  return 0;
}

}  // namespace

struct TsdfVolume::Impl {
  std::unordered_map<std::uint64_t, int> index;  // block key -> blocks[i]
  std::vector<std::unique_ptr<Block>> blocks;
  std::vector<std::uint64_t> keys;  // keys[i] of blocks[i]

  const Block* Find(std::uint64_t key) const {
    const auto it = index.find(key);
    return it == index.end() ? nullptr : blocks[it->second].get();
  }
};

namespace {
// Voxel look-ups with the last block cached (neighbouring voxels share blocks).
class VoxelReader {
 public:
  explicit VoxelReader(const TsdfVolume::Impl& impl) : impl_(impl) {}
  // Returns false when the voxel is unobserved (no block or weight 0).
  bool Get(int gx, int gy, int gz, float* tsdf, const Block** block = nullptr, int* local = nullptr) {
    const std::uint64_t key = KeyOf(FloorDiv8(gx), FloorDiv8(gy), FloorDiv8(gz));
    if (key != key_) {
      key_ = key;
      block_ = impl_.Find(key);
    }
    if (!block_) return false;
    const int l = Local(gx & 7, gy & 7, gz & 7);
    if (block_->weight[l] <= 0.f) return false;
    *tsdf = block_->tsdf[l];
    if (block) *block = block_;
    if (local) *local = l;
    return true;
  }
  bool HasBlock(int gx, int gy, int gz) {
    const std::uint64_t key = KeyOf(FloorDiv8(gx), FloorDiv8(gy), FloorDiv8(gz));
    if (key != key_) {
      key_ = key;
      block_ = impl_.Find(key);
    }
    return block_ != nullptr;
  }
  // Trilinear TSDF at p (voxel units); false when a corner is unobserved.
  bool Trilinear(const Eigen::Vector3d& p, float* out) {
    const int x0 = static_cast<int>(std::floor(p.x())), y0 = static_cast<int>(std::floor(p.y())),
              z0 = static_cast<int>(std::floor(p.z()));
    const double fx = p.x() - x0, fy = p.y() - y0, fz = p.z() - z0;
    double sum = 0;
    for (int c = 0; c < 8; ++c) {
      float v;
      const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
      if (!Get(x0 + dx, y0 + dy, z0 + dz, &v)) return false;
      sum += v * (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fz : 1 - fz);
    }
    *out = static_cast<float>(sum);
    return true;
  }

 private:
  const TsdfVolume::Impl& impl_;
  std::uint64_t key_ = ~0ull;
  const Block* block_ = nullptr;
};
}  // namespace

void TsdfOptions::Check() const {
  IRONKIT_CHECK_OPTION(std::isfinite(voxel) && voxel >= 0.0005 && voxel <= 0.1, "TsdfOptions.voxel", voxel,
                       "in [0.0005, 0.1] m");
  IRONKIT_CHECK_OPTION(std::isfinite(truncation) && truncation >= 1.5 * voxel && truncation <= 1.0,
                       "TsdfOptions.truncation", truncation, "in [1.5 voxel, 1] m");
  IRONKIT_CHECK_OPTION(std::isfinite(max_weight) && max_weight >= 1.f && max_weight <= 1e6f,
                       "TsdfOptions.max_weight", max_weight, "in [1, 1e6]");
  IRONKIT_CHECK_OPTION(std::isfinite(min_depth) && min_depth > 0, "TsdfOptions.min_depth", min_depth, "> 0 m");
  IRONKIT_CHECK_OPTION(std::isfinite(max_depth) && max_depth > min_depth, "TsdfOptions.max_depth", max_depth,
                       "> min_depth");
  IRONKIT_CHECK_OPTION(max_crossing_jump > 0.f && max_crossing_jump <= 2.f, "TsdfOptions.max_crossing_jump",
                       max_crossing_jump, "in (0, 2]");
  IRONKIT_CHECK_OPTION(std::isfinite(max_memory_mb) && max_memory_mb >= 0, "TsdfOptions.max_memory_mb",
                       max_memory_mb, ">= 0 MiB");
  IRONKIT_CHECK_OPTION(threads >= 0, "TsdfOptions.threads", threads, ">= 0");
}

double PeakMemoryMb() { return ReadProcKb("/proc/self/status", "VmHWM:") / 1024.0; }
double AvailableMemoryMb() { return ReadProcKb("/proc/meminfo", "MemAvailable:") / 1024.0; }

TsdfVolume::TsdfVolume(const TsdfOptions& options) : options_(options), impl_(std::make_unique<Impl>()) {
  options_.Check();
  limit_mb_ = options_.max_memory_mb > 0 ? options_.max_memory_mb : 0.8 * AvailableMemoryMb();
  if (limit_mb_ <= 0) limit_mb_ = 4096;  // /proc unreadable: a conservative 4 GiB
}
TsdfVolume::~TsdfVolume() = default;

std::size_t TsdfVolume::BlockCount() const { return impl_->blocks.size(); }
double TsdfVolume::MemoryMb() const { return impl_->blocks.size() * kBlockMb; }

void TsdfVolume::Integrate(const DepthImage& frame, const PinholeCamera& K, const Eigen::Isometry3d& world_from_camera) {
  IRONKIT_CHECK(frame.width == K.width && frame.height == K.height, "frame is ", frame.width, "x", frame.height,
                ", the camera ", K.width, "x", K.height);
  const int threads = ResolveThreads(options_.threads);
  const int W = frame.width, H = frame.height;
  const double mu = options_.truncation, voxel = options_.voxel, block_size = kB * voxel;
  const float dmin = static_cast<float>(options_.min_depth), dmax = static_cast<float>(options_.max_depth);
  const Eigen::Matrix3d R = world_from_camera.rotation();
  const Eigen::Vector3d origin = world_from_camera.translation();

  // 1. The blocks that the truncation band around each reading touches.
  std::vector<std::vector<std::uint64_t>> found(threads);
#pragma omp parallel num_threads(threads)
  {
    std::vector<std::uint64_t>& mine = found[omp_get_thread_num()];
#pragma omp for schedule(static)
    for (int v = 0; v < H; ++v) {
      std::uint64_t last = ~0ull;
      for (int u = 0; u < W; ++u) {
        const float d = frame.depth[static_cast<std::size_t>(v) * W + u];
        if (!(d >= dmin && d <= dmax)) continue;
        const Eigen::Vector3d ray = R * Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        const double range = d * ray.norm();
        const Eigen::Vector3d dir = ray.normalized();
        for (double s = range - mu; s <= range + mu + 1e-9; s += 0.5 * block_size) {
          const Eigen::Vector3d p = (origin + s * dir) / block_size;
          const std::uint64_t key = KeyOf(static_cast<std::int64_t>(std::floor(p.x())),
                                          static_cast<std::int64_t>(std::floor(p.y())),
                                          static_cast<std::int64_t>(std::floor(p.z())));
          if (key == last) continue;
          last = key;
          mine.push_back(key);
        }
      }
    }
  }
  std::vector<std::uint64_t> touched;
  for (auto& f : found) touched.insert(touched.end(), f.begin(), f.end());
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());

  // 2. Allocate the new ones, after checking that they fit.
  std::size_t fresh = 0;
  for (std::uint64_t key : touched) fresh += impl_->index.count(key) == 0;
  const double need_mb = (impl_->blocks.size() + fresh) * kBlockMb;
  if (need_mb > limit_mb_) {
    std::ostringstream s;
    s.precision(1);
    s << std::fixed << "the volume would need " << need_mb << " MiB (" << impl_->blocks.size() + fresh
      << " blocks of 8^3 voxels at " << voxel * 1000 << " mm), more than the " << limit_mb_
      << " MiB allowed (--max-memory-mb; a larger voxel or a smaller --max-depth needs less)";
    throw Error(s.str());
  }
  std::vector<Block*> work(touched.size());
  for (std::size_t i = 0; i < touched.size(); ++i) {
    auto [it, inserted] = impl_->index.emplace(touched[i], static_cast<int>(impl_->blocks.size()));
    if (inserted) {
      auto b = std::make_unique<Block>();
      std::fill(std::begin(b->tsdf), std::end(b->tsdf), 0.f);
      std::fill(std::begin(b->weight), std::end(b->weight), 0.f);
      for (auto& c : b->rgb) std::fill(std::begin(c), std::end(c), 0.f);
      std::fill(std::begin(b->color_weight), std::end(b->color_weight), 0.f);
      impl_->blocks.push_back(std::move(b));
      impl_->keys.push_back(touched[i]);
    }
    work[i] = impl_->blocks[it->second].get();
  }

  // 3. KinectFusion's update of every voxel of those blocks: the signed distance along the ray
  //    (depth difference times lambda = |K^-1 (u, v, 1)|), truncated to [-mu, mu] (voxels more
  //    than mu behind the reading are left alone), running average with weight 1 per frame.
  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  const Eigen::Matrix3d Rc = camera_from_world.rotation() * voxel;
  const Eigen::Vector3d tc = camera_from_world.translation();
  const float max_w = options_.max_weight;
  const bool has_color = !frame.color.empty();
#pragma omp parallel for num_threads(threads) schedule(dynamic, 8)
  for (std::size_t i = 0; i < touched.size(); ++i) {
    Block& b = *work[i];
    const Eigen::Vector3i bk = BlockOfKey(touched[i]) * kB;
    for (int z = 0; z < kB; ++z)
      for (int y = 0; y < kB; ++y)
        for (int x = 0; x < kB; ++x) {
          const Eigen::Vector3d pc = Rc * Eigen::Vector3d(bk.x() + x, bk.y() + y, bk.z() + z) + tc;
          if (pc.z() <= 1e-3) continue;
          const double xz = pc.x() / pc.z(), yz = pc.y() / pc.z();
          const long u = std::lround(K.fx * xz + K.cx), v = std::lround(K.fy * yz + K.cy);
          if (u < 0 || v < 0 || u >= W || v >= H) continue;
          const std::size_t pix = static_cast<std::size_t>(v) * W + u;
          const float d = frame.depth[pix];
          if (!(d >= dmin && d <= dmax)) continue;
          const double sdf = (d - pc.z()) * std::sqrt(1.0 + xz * xz + yz * yz);
          if (sdf < -mu) continue;
          const int l = Local(x, y, z);
          const float t = static_cast<float>(std::min(1.0, sdf / mu));
          const float w = b.weight[l];
          b.tsdf[l] = (b.tsdf[l] * w + t) / (w + 1.f);
          if (has_color && sdf < mu) {
            const Rgb& c = frame.color[pix];
            const float cw = b.color_weight[l];
            for (int k = 0; k < 3; ++k) b.rgb[k][l] = (b.rgb[k][l] * cw + c[k]) / (cw + 1.f);
            b.color_weight[l] = std::min(cw + 1.f, max_w);
          }
          b.weight[l] = std::min(w + 1.f, max_w);
        }
  }
}

namespace {
// PCL's cube corner order (pcl/surface/marching_cubes.h): corner c sits at these voxel offsets.
constexpr int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}, {0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}};
// Edge e of the cube as (offset of its lower corner, axis 0 = x, 1 = y, 2 = z).
constexpr int kEdge[12][4] = {{0, 0, 0, 0}, {1, 0, 0, 2}, {0, 0, 1, 0}, {0, 0, 0, 2}, {0, 1, 0, 0}, {1, 1, 0, 2},
                              {0, 1, 1, 0}, {0, 1, 0, 2}, {0, 0, 0, 1}, {1, 0, 0, 1}, {1, 0, 1, 1}, {0, 0, 1, 1}};
}  // namespace

PlyMesh TsdfVolume::ExtractMesh() const {
  const int threads = ResolveThreads(options_.threads);
  const Impl& im = *impl_;
  const std::size_t nb = im.blocks.size();
  std::vector<int> order(nb);  // blocks in key order: the mesh does not depend on threads
  for (std::size_t i = 0; i < nb; ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return im.keys[a] < im.keys[b]; });
  const float jump = options_.max_crossing_jump;
  const double voxel = options_.voxel;

  // 1. One vertex per voxel edge (voxel -> voxel + axis) with a zero crossing between two
  //    observed voxels. edge_vertex[block][local * 3 + axis] = vertex index within the block.
  std::vector<std::vector<int>> edge_vertex(nb);
  std::vector<std::vector<Vec3f>> points(nb);
  std::vector<std::vector<Rgb>> colors(nb);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 16)
  for (std::size_t bi = 0; bi < nb; ++bi) {
    VoxelReader reader(im);
    const Block& b = *im.blocks[bi];
    const Eigen::Vector3i bk = BlockOfKey(im.keys[bi]) * kB;
    std::vector<int>& ev = edge_vertex[bi];
    ev.assign(kB3 * 3, -1);
    for (int z = 0; z < kB; ++z)
      for (int y = 0; y < kB; ++y)
        for (int x = 0; x < kB; ++x) {
          const int l = Local(x, y, z);
          if (b.weight[l] <= 0.f) continue;
          const float a = b.tsdf[l];
          for (int axis = 0; axis < 3; ++axis) {
            const int gx = bk.x() + x + (axis == 0), gy = bk.y() + y + (axis == 1), gz = bk.z() + z + (axis == 2);
            float c;
            const Block* nbk = nullptr;
            int nl = 0;
            if (!reader.Get(gx, gy, gz, &c, &nbk, &nl)) continue;
            if ((a < 0) == (c < 0) || std::abs(a - c) > jump) continue;
            const float t = a / (a - c);
            Eigen::Vector3d p(bk.x() + x, bk.y() + y, bk.z() + z);
            p[axis] += t;
            ev[l * 3 + axis] = static_cast<int>(points[bi].size());
            points[bi].push_back((p * voxel).cast<float>());
            Rgb rgb;
            for (int k = 0; k < 3; ++k)
              rgb[k] = static_cast<std::uint8_t>(std::clamp(std::lround((1 - t) * b.rgb[k][l] + t * nbk->rgb[k][nl]), 0L, 255L));
            colors[bi].push_back(rgb);
          }
        }
  }
  std::vector<std::size_t> offset(nb, 0);
  std::size_t total = 0;
  for (int bi : order) {
    offset[bi] = total;
    total += points[bi].size();
  }

  // 2. Triangles of every cube whose 8 corners are observed (PCL's tables); a cube with a
  //    sign change on an edge that has no vertex (a rejected jump) is skipped whole.
  std::vector<std::vector<std::array<std::uint32_t, 3>>> faces(nb);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 16)
  for (std::size_t bi = 0; bi < nb; ++bi) {
    VoxelReader reader(im);
    const Eigen::Vector3i bk = BlockOfKey(im.keys[bi]) * kB;
    for (int z = 0; z < kB; ++z)
      for (int y = 0; y < kB; ++y)
        for (int x = 0; x < kB; ++x) {
          const int g[3] = {bk.x() + x, bk.y() + y, bk.z() + z};
          float val[8];
          bool observed = true;
          for (int c = 0; c < 8 && observed; ++c)
            observed = reader.Get(g[0] + kCorner[c][0], g[1] + kCorner[c][1], g[2] + kCorner[c][2], &val[c]);
          if (!observed) continue;
          int cube = 0;
          for (int c = 0; c < 8; ++c)
            if (val[c] < 0) cube |= 1 << c;
          const unsigned edges = pcl::edgeTable[cube];
          if (edges == 0) continue;
          std::uint32_t vid[12];
          bool complete = true;
          for (int e = 0; e < 12 && complete; ++e) {
            if (!(edges & (1u << e))) continue;
            const int ex = g[0] + kEdge[e][0], ey = g[1] + kEdge[e][1], ez = g[2] + kEdge[e][2];
            const auto it = im.index.find(KeyOf(FloorDiv8(ex), FloorDiv8(ey), FloorDiv8(ez)));
            const int owner = it->second;  // observed corner => its block exists
            const int local = edge_vertex[owner][Local(ex & 7, ey & 7, ez & 7) * 3 + kEdge[e][3]];
            complete = local >= 0;
            if (complete) vid[e] = static_cast<std::uint32_t>(offset[owner] + local);
          }
          if (!complete) continue;
          for (int k = 0; pcl::triTable[cube][k] != -1; k += 3) {
            const std::array<std::uint32_t, 3> f = {vid[pcl::triTable[cube][k]], vid[pcl::triTable[cube][k + 1]],
                                                    vid[pcl::triTable[cube][k + 2]]};
            if (f[0] != f[1] && f[1] != f[2] && f[0] != f[2]) faces[bi].push_back(f);
          }
        }
  }
  // 3. Only vertices of triangles are kept (as KinFu's mesh): a crossing whose four cubes all
  //    touch an unobserved voxel (the rim of what was seen) has no triangle.
  std::vector<Vec3f> all_points;
  std::vector<Rgb> all_colors;
  all_points.reserve(total);
  all_colors.reserve(total);
  for (int bi : order) {
    all_points.insert(all_points.end(), points[bi].begin(), points[bi].end());
    all_colors.insert(all_colors.end(), colors[bi].begin(), colors[bi].end());
  }
  PlyMesh mesh;
  for (int bi : order) mesh.faces.insert(mesh.faces.end(), faces[bi].begin(), faces[bi].end());
  std::vector<std::uint32_t> remap(total, ~0u);
  for (const auto& f : mesh.faces)
    for (std::uint32_t i : f) remap[i] = 0;
  std::uint32_t kept = 0;
  for (std::size_t i = 0; i < total; ++i)
    if (remap[i] == 0) {
      remap[i] = kept++;
      mesh.points.push_back(all_points[i]);
      mesh.colors.push_back(all_colors[i]);
    }
  for (auto& f : mesh.faces)
    for (std::uint32_t& i : f) i = remap[i];
  return mesh;
}

void TsdfVolume::Raycast(const PinholeCamera& K, const Eigen::Isometry3d& world_from_camera,
                         std::vector<Eigen::Vector3f>* points, std::vector<Eigen::Vector3f>* normals) const {
  const int threads = ResolveThreads(options_.threads);
  const int W = K.width, H = K.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  points->assign(static_cast<std::size_t>(W) * H, Eigen::Vector3f::Constant(nan));
  normals->assign(points->size(), Eigen::Vector3f::Constant(nan));
  const double voxel = options_.voxel, mu = options_.truncation, block_size = kB * voxel;
  const Eigen::Matrix3d R = world_from_camera.rotation();
  const Eigen::Vector3d o = world_from_camera.translation() / voxel;  // voxel units
#pragma omp parallel for num_threads(threads) schedule(dynamic, 4)
  for (int v = 0; v < H; ++v) {
    VoxelReader reader(*impl_);
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3d ray_cam((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const double lambda = ray_cam.norm();
      const Eigen::Vector3d dir = R * ray_cam / lambda;
      double t = options_.min_depth * lambda / voxel;  // voxel units along the ray
      const double t_end = options_.max_depth * lambda / voxel;
      double prev_t = -1;
      float prev_f = 0;
      while (t < t_end) {
        const Eigen::Vector3d p = o + t * dir;
        const int gx = static_cast<int>(std::lround(p.x())), gy = static_cast<int>(std::lround(p.y())),
                  gz = static_cast<int>(std::lround(p.z()));
        float f;
        if (!reader.HasBlock(gx, gy, gz)) {  // free space: skip half a block
          prev_t = -1;
          t += 0.5 * kB;
          continue;
        }
        if (!reader.Get(gx, gy, gz, &f)) {
          prev_t = -1;
          t += 1.0;
          continue;
        }
        if (f < 0 && prev_t < 0) break;  // started behind a surface (or a back face)
        if (f < 0) {
          // The crossing between prev_t and t (nearest voxels); located on the trilinear field
          // in half-voxel steps from a voxel before, then linearly between the bracketing pair.
          double ts = prev_t + (t - prev_t) * prev_f / (prev_f - f);
          float fa = 0, fb;
          bool has_a = false;
          for (double s = prev_t - 1.0; s <= t + 1.0; s += 0.5) {
            if (!reader.Trilinear(o + s * dir, &fb)) {
              has_a = false;
              continue;
            }
            if (has_a && fa > 0 && fb <= 0) {
              ts = s - 0.5 + 0.5 * fa / (fa - fb);
              break;
            }
            fa = fb;
            has_a = true;
          }
          const Eigen::Vector3d q = o + ts * dir;
          Eigen::Vector3d grad;
          bool ok = true;
          for (int ax = 0; ax < 3 && ok; ++ax) {
            Eigen::Vector3d e = Eigen::Vector3d::Zero();
            e[ax] = 1.0;
            float hi, lo;
            ok = reader.Trilinear(q + e, &hi) && reader.Trilinear(q - e, &lo);
            if (ok) grad[ax] = hi - lo;
          }
          const std::size_t i = static_cast<std::size_t>(v) * W + u;
          if (ok && grad.norm() > 1e-9) {
            (*points)[i] = (q * voxel).cast<float>();
            (*normals)[i] = grad.normalized().cast<float>();
          }
          break;
        }
        prev_t = t;
        prev_f = f;
        t += std::max(1.0, 0.8 * f * mu / voxel);
      }
    }
  }
  (void)block_size;
}

}  // namespace ironkit::fusion
