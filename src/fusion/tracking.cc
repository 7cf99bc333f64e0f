// Frame-to-model point-to-plane ICP (tracking.h).
#include "fusion/tracking.h"

#include <omp.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/check.h"
#include "core/threads.h"

namespace ironkit::fusion {
namespace {
constexpr double kPi = 3.14159265358979323846;

struct Level {
  PinholeCamera camera;
  std::vector<Eigen::Vector3f> points, normals;  // camera frame, NaN = none
};

// KinFu's depth-aware halving. Own code, not cv::pyrDown: pyrDown's Gaussian averages missing
// readings (0) into their neighbours, which pulls the depth at every hole's and silhouette's
// rim towards the camera; here only readings within 3 sigma_depth of the centre are averaged.
cv::Mat HalveDepth(const cv::Mat& depth, double sigma_depth) {
  cv::Mat out(depth.rows / 2, depth.cols / 2, CV_32F, cv::Scalar(0));
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u) {
      const float c = depth.at<float>(2 * v, 2 * u);
      if (c <= 0) continue;
      double sum = 0;
      int n = 0;
      for (int dv = -1; dv <= 2; ++dv)
        for (int du = -1; du <= 2; ++du) {
          const int y = 2 * v + dv, x = 2 * u + du;
          if (y < 0 || x < 0 || y >= depth.rows || x >= depth.cols) continue;
          const float d = depth.at<float>(y, x);
          if (d > 0 && std::abs(d - c) < 3 * sigma_depth) {
            sum += d;
            ++n;
          }
        }
      out.at<float>(v, u) = static_cast<float>(sum / n);
    }
  return out;
}

Level MakeLevel(const cv::Mat& depth, const PinholeCamera& camera) {
  Level L;
  L.camera = camera;
  const int W = depth.cols, H = depth.rows;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  L.points.assign(static_cast<std::size_t>(W) * H, Eigen::Vector3f::Constant(nan));
  L.normals = L.points;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const float d = depth.at<float>(v, u);
      if (d > 0)
        L.points[static_cast<std::size_t>(v) * W + u] = Eigen::Vector3f(
            static_cast<float>(d * (u - camera.cx) / camera.fx), static_cast<float>(d * (v - camera.cy) / camera.fy), d);
    }
  for (int v = 0; v + 1 < H; ++v)
    for (int u = 0; u + 1 < W; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * W + u;
      const Eigen::Vector3f& p = L.points[i];
      const Eigen::Vector3f& px = L.points[i + 1];
      const Eigen::Vector3f& py = L.points[i + W];
      if (!p.allFinite() || !px.allFinite() || !py.allFinite()) continue;
      Eigen::Vector3f n = (px - p).cross(py - p);
      if (n.norm() < 1e-12f) continue;
      n.normalize();
      if (n.dot(p) > 0) n = -n;
      L.normals[i] = n;
    }
  return L;
}

PinholeCamera Halve(const PinholeCamera& c) {
  PinholeCamera h;
  h.fx = c.fx / 2;
  h.fy = c.fy / 2;
  h.cx = c.cx / 2;
  h.cy = c.cy / 2;
  h.width = c.width / 2;
  h.height = c.height / 2;
  return h;
}

struct Normal6 {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
  double sq = 0;
  int inliers = 0, valid = 0;
};

// One Gauss-Newton step's normal equations at pose T (world_from_camera of the frame).
Normal6 Accumulate(const Level& L, const Eigen::Isometry3d& T, const Eigen::Isometry3d& model_camera_from_world,
                   const PinholeCamera& K0, const std::vector<Eigen::Vector3f>& model_points,
                   const std::vector<Eigen::Vector3f>& model_normals, const TrackingOptions& o, int threads) {
  const double cos_max = std::cos(o.max_normal_angle_deg * kPi / 180.0), dmax = o.max_distance;
  const Eigen::Matrix3f R = T.rotation().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  const Eigen::Matrix3f Rm = model_camera_from_world.rotation().cast<float>();
  const Eigen::Vector3f tm = model_camera_from_world.translation().cast<float>();
  std::vector<Normal6> parts(threads);
#pragma omp parallel num_threads(threads)
  {
    Normal6& acc = parts[omp_get_thread_num()];
#pragma omp for schedule(static)
    for (int i = 0; i < static_cast<int>(L.points.size()); ++i) {
      const Eigen::Vector3f& pc = L.points[i];
      const Eigen::Vector3f& nc = L.normals[i];
      if (!pc.allFinite() || !nc.allFinite()) continue;
      ++acc.valid;
      const Eigen::Vector3f p = R * pc + t;
      const Eigen::Vector3f pm = Rm * p + tm;
      if (pm.z() <= 0) continue;
      const long u = std::lround(K0.fx * pm.x() / pm.z() + K0.cx), v = std::lround(K0.fy * pm.y() / pm.z() + K0.cy);
      if (u < 0 || v < 0 || u >= K0.width || v >= K0.height) continue;
      const std::size_t j = static_cast<std::size_t>(v) * K0.width + u;
      const Eigen::Vector3f& q = model_points[j];
      const Eigen::Vector3f& n = model_normals[j];
      if (!q.allFinite()) continue;
      if ((p - q).norm() > dmax || n.dot(R * nc) < cos_max) continue;
      const double r = n.dot(p - q);
      Eigen::Matrix<double, 6, 1> J;
      J.head<3>() = p.cross(n).cast<double>();
      J.tail<3>() = n.cast<double>();
      acc.A.selfadjointView<Eigen::Upper>().rankUpdate(J);
      acc.b += J * r;
      acc.sq += r * r;
      ++acc.inliers;
    }
  }
  Normal6 sum;
  for (const Normal6& p : parts) {
    sum.A += p.A;
    sum.b += p.b;
    sum.sq += p.sq;
    sum.inliers += p.inliers;
    sum.valid += p.valid;
  }
  const Eigen::Matrix<double, 6, 6> full = sum.A.selfadjointView<Eigen::Upper>();
  sum.A = full;
  return sum;
}
}  // namespace

void TrackingOptions::Check() const {
  IRONKIT_CHECK_OPTION(!iterations.empty() && iterations.size() <= 5, "TrackingOptions.iterations",
                       iterations.size(), "1 to 5 levels");
  for (int it : iterations) IRONKIT_CHECK_OPTION(it >= 0 && it <= 100, "TrackingOptions.iterations", it, "in [0, 100]");
  IRONKIT_CHECK_OPTION(max_distance > 0 && max_distance <= 1, "TrackingOptions.max_distance", max_distance, "in (0, 1] m");
  IRONKIT_CHECK_OPTION(max_normal_angle_deg > 0 && max_normal_angle_deg <= 90, "TrackingOptions.max_normal_angle_deg",
                       max_normal_angle_deg, "in (0, 90]");
  IRONKIT_CHECK_OPTION(bilateral_kernel >= 0 && bilateral_kernel <= 15, "TrackingOptions.bilateral_kernel",
                       bilateral_kernel, "in [0, 15] px (0 = no filter)");
  IRONKIT_CHECK_OPTION(bilateral_sigma_space > 0, "TrackingOptions.bilateral_sigma_space", bilateral_sigma_space, "> 0 px");
  IRONKIT_CHECK_OPTION(bilateral_sigma_depth > 0, "TrackingOptions.bilateral_sigma_depth", bilateral_sigma_depth, "> 0 m");
  IRONKIT_CHECK_OPTION(min_inlier_fraction >= 0 && min_inlier_fraction < 1, "TrackingOptions.min_inlier_fraction",
                       min_inlier_fraction, "in [0, 1)");
  IRONKIT_CHECK_OPTION(min_inliers >= 6, "TrackingOptions.min_inliers", min_inliers, ">= 6");
  IRONKIT_CHECK_OPTION(max_translation > 0, "TrackingOptions.max_translation", max_translation, "> 0 m");
  IRONKIT_CHECK_OPTION(max_rotation_deg > 0 && max_rotation_deg <= 180, "TrackingOptions.max_rotation_deg",
                       max_rotation_deg, "in (0, 180]");
}

TrackingResult TrackFrame(const TsdfVolume& volume, const DepthImage& frame, const PinholeCamera& camera,
                          const Eigen::Isometry3d& previous, const TrackingOptions& o) {
  o.Check();
  const int threads = ResolveThreads(volume.options().threads);
  const float dmin = static_cast<float>(volume.options().min_depth), dmax = static_cast<float>(volume.options().max_depth);
  cv::Mat raw(frame.height, frame.width, CV_32F);
  for (int v = 0; v < frame.height; ++v)
    for (int u = 0; u < frame.width; ++u) {
      const float d = frame.depth[static_cast<std::size_t>(v) * frame.width + u];
      raw.at<float>(v, u) = d >= dmin && d <= dmax ? d : 0.f;
    }
  cv::Mat depth = raw;
  if (o.bilateral_kernel > 0) {
    cv::Mat filtered;
    cv::bilateralFilter(raw, filtered, o.bilateral_kernel, o.bilateral_sigma_depth, o.bilateral_sigma_space);
    filtered.setTo(0.f, raw <= 0.f);  // no reading stays no reading
    depth = filtered;
  }
  std::vector<Level> levels;
  PinholeCamera K = camera;
  for (std::size_t l = 0; l < o.iterations.size(); ++l) {
    if (l > 0) {
      depth = HalveDepth(depth, o.bilateral_sigma_depth);
      K = Halve(K);
    }
    levels.push_back(MakeLevel(depth, K));
  }
  std::vector<Eigen::Vector3f> model_points, model_normals;
  volume.Raycast(camera, previous, &model_points, &model_normals);
  const Eigen::Isometry3d model_from_world = previous.inverse();

  TrackingResult res;
  Eigen::Isometry3d T = previous;  // constant-position prior, as KinectFusion
  Normal6 last;
  for (int l = static_cast<int>(levels.size()) - 1; l >= 0; --l) {
    for (int it = 0; it < o.iterations[l]; ++it) {
      const Normal6 ne = Accumulate(levels[l], T, model_from_world, camera, model_points, model_normals, o, threads);
      last = ne;
      if (ne.inliers < 6) break;
      const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(ne.A);
      if (ldlt.info() != Eigen::Success || !(std::abs(ldlt.vectorD().minCoeff()) > 1e-12)) break;
      const Eigen::Matrix<double, 6, 1> xi = -ldlt.solve(ne.b);
      if (!xi.allFinite()) break;
      Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
      const double angle = xi.head<3>().norm();
      if (angle > 0) step.linear() = Eigen::AngleAxisd(angle, xi.head<3>() / angle).toRotationMatrix();
      step.translation() = xi.tail<3>();
      T = step * T;
      if (xi.norm() < 1e-7) break;
    }
  }
  // The finest level's final association decides whether the frame is tracked.
  last = Accumulate(levels[0], T, model_from_world, camera, model_points, model_normals, o, threads);
  res.world_from_camera = T;
  res.inliers = last.inliers;
  res.valid = last.valid;
  res.rms_residual = last.inliers > 0 ? std::sqrt(last.sq / last.inliers) : 0.0;
  const Eigen::Isometry3d delta = previous.inverse() * T;
  const double move = delta.translation().norm();
  const double turn = Eigen::AngleAxisd(delta.rotation()).angle() * 180.0 / kPi;
  std::ostringstream why;
  why.precision(3);
  if (last.valid == 0) {
    why << "no depth reading in [" << dmin << ", " << dmax << "] m";
  } else if (last.inliers < o.min_inliers || last.inliers < o.min_inlier_fraction * last.valid) {
    why << "too few correspondences with the model (" << last.inliers << " of " << last.valid
        << " pixels; need " << std::max<double>(o.min_inliers, o.min_inlier_fraction * last.valid) << ")";
  } else if (move > o.max_translation || turn > o.max_rotation_deg) {
    why << "too large a jump from the previous frame (" << move * 1000 << " mm, " << turn << " deg; at most "
        << o.max_translation * 1000 << " mm, " << o.max_rotation_deg << " deg)";
  }
  res.problem = why.str();
  res.ok = res.problem.empty();
  return res;
}

}  // namespace ironkit::fusion
