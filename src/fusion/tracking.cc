// Frame-to-model point-to-plane ICP (tracking.h).
#include "fusion/tracking.h"

#include <omp.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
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

// A half-resolution pixel u covers full-resolution pixels 2u and 2u + 1 (HalveDepth's window
// and cv::INTER_AREA are centred on 2u + 0.5), so the principal point is (c - 0.5) / 2.
PinholeCamera Halve(const PinholeCamera& c) {
  PinholeCamera h;
  h.fx = c.fx / 2;
  h.fy = c.fy / 2;
  h.cx = (c.cx - 0.5) / 2;
  h.cy = (c.cy - 0.5) / 2;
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

// The threads' partial sums (upper triangles) as one full system.
Normal6 Sum(const std::vector<Normal6>& parts) {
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
      double w = 1.0;
      if (o.noise_weighting) {
        const double dz = pc.z() - o.noise_z0, sigma = o.noise_a + o.noise_b * dz * dz;
        w = (o.noise_a / sigma) * (o.noise_a / sigma);
      }
      acc.A.selfadjointView<Eigen::Upper>().rankUpdate(J, w);
      acc.b += w * J * r;
      acc.sq += r * r;
      ++acc.inliers;
    }
  }
  return Sum(parts);
}

// Intensity in [0, 1] (ITU-R 601 luma, as Open3D's RGBDImage); empty without colour.
cv::Mat Intensity(const DepthImage& f) {
  if (f.color.size() != f.depth.size() || f.color.empty()) return cv::Mat();
  cv::Mat g(f.height, f.width, CV_32F);
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const Rgb& c = f.color[static_cast<std::size_t>(v) * f.width + u];
      g.at<float>(v, u) = static_cast<float>((0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2]) / 255.0);
    }
  return g;
}

cv::Mat DepthMat(const DepthImage& f, float dmin, float dmax) {
  cv::Mat raw(f.height, f.width, CV_32F);
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const float d = f.depth[static_cast<std::size_t>(v) * f.width + u];
      raw.at<float>(v, u) = d >= dmin && d <= dmax ? d : 0.f;
    }
  return raw;
}

// The previous frame at one level: intensity, its gradient (per pixel) and depth.
struct ColorLevel {
  cv::Mat gray, gx, gy, depth;
};

float Bilinear(const cv::Mat& m, double x, double y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float a = static_cast<float>(x - x0), b = static_cast<float>(y - y0);
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y0 + 1);
  return (1 - b) * ((1 - a) * r0[x0] + a * r0[x0 + 1]) + b * ((1 - a) * r1[x0] + a * r1[x0 + 1]);
}

// Photometric normal equations at pose T: every frame pixel with depth, moved into the
// previous camera, against the previous intensity there (Steinbruecker et al. 2011's
// residual, Open3D's hybrid odometry's Jacobian; left-multiplied twist in the world frame as
// Accumulate). Pixels whose depth disagrees with the previous depth there are occluded.
Normal6 AccumulateColor(const Level& L, const cv::Mat& gray, const ColorLevel& prev, const Eigen::Isometry3d& T,
                        const Eigen::Isometry3d& prev_from_world, const TrackingOptions& o, int threads) {
  const PinholeCamera& K = L.camera;
  const int W = gray.cols, H = gray.rows;
  const Eigen::Matrix3d R = T.rotation(), Rp = prev_from_world.rotation();
  const Eigen::Vector3d t = T.translation(), tp = prev_from_world.translation();
  const Eigen::Matrix3d RpT = Rp.transpose();
  std::vector<Normal6> parts(threads);
#pragma omp parallel num_threads(threads)
  {
    Normal6& acc = parts[omp_get_thread_num()];
#pragma omp for schedule(static)
    for (int i = 0; i < W * H; ++i) {
      const Eigen::Vector3f& pc = L.points[i];
      if (!pc.allFinite()) continue;
      ++acc.valid;
      const Eigen::Vector3d p = R * pc.cast<double>() + t;
      const Eigen::Vector3d X = Rp * p + tp;
      if (X.z() <= 0) continue;
      const double x = K.fx * X.x() / X.z() + K.cx, y = K.fy * X.y() / X.z() + K.cy;
      if (!(x >= 0 && y >= 0 && x < W - 1 && y < H - 1)) continue;
      const float d = prev.depth.at<float>(static_cast<int>(y + 0.5), static_cast<int>(x + 0.5));
      if (d <= 0 || std::abs(d - X.z()) > o.color_max_depth_difference) continue;
      const double r = Bilinear(prev.gray, x, y) - gray.at<float>(i / W, i % W);
      const double gu = Bilinear(prev.gx, x, y), gv = Bilinear(prev.gy, x, y);
      const double iz = 1.0 / X.z();
      const Eigen::Vector3d g_cam(gu * K.fx * iz, gv * K.fy * iz, -(gu * K.fx * X.x() + gv * K.fy * X.y()) * iz * iz);
      const Eigen::Vector3d g = RpT * g_cam;  // d r / d p (world)
      Eigen::Matrix<double, 6, 1> J;
      J.head<3>() = p.cross(g);
      J.tail<3>() = g;
      acc.A.selfadjointView<Eigen::Upper>().rankUpdate(J);
      acc.b += J * r;
      acc.sq += r * r;
      ++acc.inliers;
    }
  }
  return Sum(parts);
}

// Weakest / strongest eigenvalue of A with the rotation scaled by the mean depth (both parts
// then move scene points by metres); 0 for a singular system.
double Conditioning(const Eigen::Matrix<double, 6, 6>& A, double mean_depth) {
  Eigen::Matrix<double, 6, 1> s;
  s << Eigen::Vector3d::Constant(1.0 / mean_depth), Eigen::Vector3d::Ones();
  const Eigen::Matrix<double, 6, 6> As = s.asDiagonal() * A * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(As, Eigen::EigenvaluesOnly);
  const double hi = eig.eigenvalues()(5), lo = eig.eigenvalues()(0);
  return hi > 0 ? std::max(0.0, lo / hi) : 0.0;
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
  IRONKIT_CHECK_OPTION(noise_a > 0 && noise_b >= 0, "TrackingOptions.noise_a", noise_a, "> 0 m (noise_b >= 0)");
  IRONKIT_CHECK_OPTION(color_weight >= 0 && color_weight < 1, "TrackingOptions.color_weight", color_weight, "in [0, 1)");
  IRONKIT_CHECK_OPTION(color_max_depth_difference > 0, "TrackingOptions.color_max_depth_difference",
                       color_max_depth_difference, "> 0 m");
  IRONKIT_CHECK_OPTION(key_frame_translation >= 0, "TrackingOptions.key_frame_translation", key_frame_translation,
                       ">= 0 m (0 = the previous frame)");
  IRONKIT_CHECK_OPTION(key_frame_rotation_deg >= 0, "TrackingOptions.key_frame_rotation_deg", key_frame_rotation_deg,
                       ">= 0 deg");
  IRONKIT_CHECK_OPTION(min_conditioning >= 0 && min_conditioning < 1, "TrackingOptions.min_conditioning",
                       min_conditioning, "in [0, 1)");
}

namespace {
// The frame's vertex / normal pyramid (bilateral-filtered depth, finest first).
std::vector<Level> DepthPyramid(const cv::Mat& raw, const PinholeCamera& camera, const TrackingOptions& o) {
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
  return levels;
}

// Intensity pyramid (2x2 means: cv::INTER_AREA at half size), finest first.
std::vector<cv::Mat> GrayPyramid(const cv::Mat& gray, std::size_t count) {
  // Smoothed first, as Open3D's odometry filters its intensity images (Gaussian 3x3): a hard
  // colour edge sampled at pixel centres is not what bilinear interpolation between them
  // predicts, and that mismatch biases the aligned pose along the edges.
  cv::Mat smooth;
  cv::GaussianBlur(gray, smooth, cv::Size(0, 0), 1.0);
  std::vector<cv::Mat> out{smooth};
  for (std::size_t l = 1; l < count; ++l) {
    cv::Mat half;
    cv::resize(out.back(), half, cv::Size(out.back().cols / 2, out.back().rows / 2), 0, 0, cv::INTER_AREA);
    out.push_back(half);
  }
  return out;
}

std::vector<ColorLevel> ColorPyramid(const cv::Mat& gray, const cv::Mat& raw_depth, const TrackingOptions& o) {
  const std::vector<cv::Mat> grays = GrayPyramid(gray, o.iterations.size());
  std::vector<ColorLevel> out;
  cv::Mat depth = raw_depth;
  for (std::size_t l = 0; l < grays.size(); ++l) {
    if (l > 0) depth = HalveDepth(depth, o.bilateral_sigma_depth);
    ColorLevel c;
    c.gray = grays[l];
    cv::Sobel(c.gray, c.gx, CV_32F, 1, 0, 3, 1.0 / 8);  // intensity per pixel
    cv::Sobel(c.gray, c.gy, CV_32F, 0, 1, 3, 1.0 / 8);
    c.depth = depth;
    out.push_back(c);
  }
  return out;
}

double MeanDepth(const Level& L) {
  double sum = 0;
  int n = 0;
  for (const Eigen::Vector3f& p : L.points)
    if (p.allFinite()) {
      sum += p.z();
      ++n;
    }
  return n > 0 ? sum / n : 1.0;
}
}  // namespace

TrackingResult TrackFrame(const TsdfVolume& volume, const DepthImage& frame, const PinholeCamera& camera,
                          const Eigen::Isometry3d& previous, const TrackingOptions& o, const ColorReference& reference) {
  o.Check();
  const int threads = ResolveThreads(volume.options().threads);
  const float dmin = static_cast<float>(volume.options().min_depth), dmax = static_cast<float>(volume.options().max_depth);
  const std::vector<Level> levels = DepthPyramid(DepthMat(frame, dmin, dmax), camera, o);
  // Colour term: this frame's intensity against the previous frame's (both must have colour).
  std::vector<cv::Mat> grays;
  std::vector<ColorLevel> prev_color;
  const cv::Mat gray = Intensity(frame);
  const DepthImage* ref = reference.image;
  if (o.color_weight > 0 && ref && !gray.empty() && ref->width == frame.width && ref->height == frame.height) {
    const cv::Mat ref_gray = Intensity(*ref);
    if (!ref_gray.empty()) {
      grays = GrayPyramid(gray, levels.size());
      prev_color = ColorPyramid(ref_gray, DepthMat(*ref, dmin, dmax), o);
    }
  }
  const Eigen::Isometry3d reference_from_world = reference.world_from_camera.inverse();
  std::vector<Eigen::Vector3f> model_points, model_normals;
  volume.Raycast(camera, previous, &model_points, &model_normals);
  const Eigen::Isometry3d model_from_world = previous.inverse();
  const double wd = 1.0 - o.color_weight, wc = o.color_weight;
  // The combined normal equations at T on level l (depth weighted wd, colour wc).
  auto system = [&](int l, const Eigen::Isometry3d& T, Normal6* geometric, Normal6* color) {
    *geometric = Accumulate(levels[l], T, model_from_world, camera, model_points, model_normals, o, threads);
    Normal6 all = *geometric;
    all.A *= wd;
    all.b *= wd;
    if (!prev_color.empty()) {
      *color = AccumulateColor(levels[l], grays[l], prev_color[l], T, reference_from_world, o, threads);
      all.A += wc * color->A;
      all.b += wc * color->b;
    }
    return all;
  };

  TrackingResult res;
  Eigen::Isometry3d T = previous;  // constant-position prior, as KinectFusion
  Normal6 last, last_color;
  double weakest = 1;  // the lowest conditioning met on the way
  const double mean_depth = MeanDepth(levels[0]);
  for (int l = static_cast<int>(levels.size()) - 1; l >= 0 && weakest >= o.min_conditioning; --l) {
    for (int it = 0; it < o.iterations[l]; ++it) {
      const Normal6 ne = system(l, T, &last, &last_color);
      if (last.inliers < 6) break;
      // A degenerate system's step along its null directions is noise (or, singular, metres):
      // stop here and report the frame rather than take it.
      weakest = std::min(weakest, Conditioning(ne.A, mean_depth));
      if (weakest < o.min_conditioning) break;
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
  last_color = Normal6();
  const Normal6 final_system = system(0, T, &last, &last_color);
  res.world_from_camera = T;
  res.inliers = last.inliers;
  res.valid = last.valid;
  res.color_inliers = last_color.inliers;
  res.rms_residual = last.inliers > 0 ? std::sqrt(last.sq / last.inliers) : 0.0;
  res.conditioning = std::min(weakest, Conditioning(final_system.A, mean_depth));
  const Eigen::Isometry3d delta = previous.inverse() * T;
  const double move = delta.translation().norm();
  const double turn = Eigen::AngleAxisd(delta.rotation()).angle() * 180.0 / kPi;
  std::ostringstream why;
  why.precision(3);
  if (last.valid == 0) {
    why << "no depth reading in [" << dmin << ", " << dmax << "] m";
  } else if (res.conditioning < o.min_conditioning) {
    why << "degenerate: the scene does not constrain every direction of motion (weakest / strongest eigenvalue "
        << res.conditioning << ", need " << o.min_conditioning << "; e.g. one plane without texture)";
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

bool NeedsNewKeyFrame(const ColorReference& reference, const Eigen::Isometry3d& current, const TrackingOptions& o) {
  if (!reference.image) return true;
  const Eigen::Isometry3d delta = reference.world_from_camera.inverse() * current;
  return delta.translation().norm() > o.key_frame_translation ||
         Eigen::AngleAxisd(delta.rotation()).angle() * 180.0 / kPi > o.key_frame_rotation_deg;
}

}  // namespace ironkit::fusion
