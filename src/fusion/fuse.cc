// The fusion loop (fuse.h): load, track, integrate per frame; mesh once at the end.
#include "fusion/fuse.h"

#include <cstdio>
#include <sstream>

#include "core/check.h"
#include "core/timer.h"

namespace ironkit::fusion {

void FuseOptions::Check() const {
  tsdf.Check();
  tracking.Check();
}

std::string FuseResult::Summary() const {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "%d frames, %zu vertices, %zu triangles, %zu blocks (%.0f MiB); load %.2f s, track %.2f s, "
                "integrate %.2f s, mesh %.2f s; peak memory %.0f MiB",
                frames, mesh.points.size(), mesh.faces.size(), blocks, volume_mb, load_seconds, track_seconds,
                integrate_seconds, mesh_seconds, peak_memory_mb);
  return buf;
}

FuseResult FuseSequence(const RgbdSequence& seq, const std::optional<std::vector<Eigen::Isometry3d>>& given,
                        const FuseOptions& options, const std::function<void(const FrameReport&)>& progress) {
  options.Check();
  IRONKIT_CHECK(!given || given->size() == seq.frames.size(), "FuseSequence: ", given ? given->size() : 0,
                " poses for ", seq.frames.size(), " frames");
  TsdfVolume volume(options.tsdf);
  FuseResult res;
  const int n = static_cast<int>(seq.frames.size());
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  DepthImage key_image;  // the colour term's reference (tracking.h)
  ColorReference key;
  for (int k = 0; k < n; ++k) {
    const SequenceFrame& f = seq.frames[k];
    Timer frame_timer, t;
    PinholeCamera camera;
    const DepthImage image = LoadFrame(seq, f, &camera);
    res.load_seconds += t.Seconds();
    TrackingResult tracked;
    if (given) {
      pose = (*given)[k];
    } else if (k > 0) {
      t.Reset();
      tracked = TrackFrame(volume, image, camera, pose, options.tracking, key);
      res.track_seconds += t.Seconds();
      if (!tracked.ok) throw Error("frame " + f.name + " (" + f.depth + "): tracking lost: " + tracked.problem);
      pose = tracked.world_from_camera;
    }
    t.Reset();
    try {
      volume.Integrate(image, camera, pose);
    } catch (const Error& e) {
      throw Error("frame " + f.name + " (" + f.depth + "): " + e.what());
    }
    res.integrate_seconds += t.Seconds();
    res.poses.push_back({f.timestamp, pose});
    if (!given && NeedsNewKeyFrame(key, pose, options.tracking)) {
      key_image = image;
      key.image = &key_image;
      key.world_from_camera = pose;
    }
    if (progress) {
      FrameReport r;
      r.index = k;
      r.count = n;
      r.frame = &f;
      r.tracking = given || k == 0 ? nullptr : &tracked;
      r.blocks = volume.BlockCount();
      r.seconds = frame_timer.Seconds();
      progress(r);
    }
  }
  Timer t;
  res.mesh = volume.ExtractMesh();
  res.mesh_seconds = t.Seconds();
  res.frames = n;
  res.blocks = volume.BlockCount();
  res.volume_mb = volume.MemoryMb();
  res.peak_memory_mb = PeakMemoryMb();
  if (res.mesh.faces.empty()) {
    std::ostringstream s;
    s << seq.path << ": empty volume: no surface in " << n << " frame(s) (no depth reading in [" << options.tsdf.min_depth
      << ", " << options.tsdf.max_depth << "] m, or the readings never agree)";
    throw Error(s.str());
  }
  return res;
}

double TrajectoryRmsError(const std::vector<Eigen::Isometry3d>& truth, const std::vector<Eigen::Isometry3d>& est) {
  IRONKIT_CHECK(truth.size() == est.size() && !truth.empty(), "TrajectoryRmsError: ", truth.size(), " vs ", est.size(),
                " poses");
  const Eigen::Isometry3d t0 = truth[0].inverse(), e0 = est[0].inverse();
  double sq = 0;
  for (std::size_t k = 0; k < truth.size(); ++k)
    sq += ((t0 * truth[k]).translation() - (e0 * est[k]).translation()).squaredNorm();
  return std::sqrt(sq / truth.size());
}

}  // namespace ironkit::fusion
