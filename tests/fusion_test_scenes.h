// Analytic scenes for the fusion tests: a floor plane z = 0 and two spheres, seen by a pinhole
// camera (world_from_camera; camera x right, y down, z forward), depth exact per pixel.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <vector>

#include "fusion/tsdf_volume.h"

namespace ironkit::testing {

struct Sphere {
  Eigen::Vector3d centre;
  double radius;
};

struct AnalyticScene {
  std::vector<Sphere> spheres = {{{0.0, 0.0, 0.08}, 0.12}, {{0.25, 0.12, 0.05}, 0.07}};
  double checker = 0;  // > 0: the floor is a two-colour checkerboard of squares this wide (m)
  // Distance of p to the nearest surface (floor or sphere).
  double Distance(const Eigen::Vector3d& p) const {
    double d = std::abs(p.z());
    for (const Sphere& s : spheres) d = std::min(d, std::abs((p - s.centre).norm() - s.radius));
    return d;
  }
  // Which surface a ray hits first: 0 floor, 1 + sphere index, -1 none; *depth along z_cam.
  int Hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double* t_out) const {
    double best = std::numeric_limits<double>::infinity();
    int which = -1;
    if (dir.z() < 0) {
      const double t = -origin.z() / dir.z();
      if (t > 0 && std::abs((origin + t * dir).x()) < 1.0 && std::abs((origin + t * dir).y()) < 1.0) {
        best = t;
        which = 0;
      }
    }
    for (std::size_t k = 0; k < spheres.size(); ++k) {
      const Eigen::Vector3d oc = origin - spheres[k].centre;
      const double b = oc.dot(dir), c = oc.squaredNorm() - spheres[k].radius * spheres[k].radius;
      const double disc = b * b - dir.squaredNorm() * c;
      if (disc < 0) continue;
      const double t = (-b - std::sqrt(disc)) / dir.squaredNorm();
      if (t > 0 && t < best) {
        best = t;
        which = static_cast<int>(k) + 1;
      }
    }
    *t_out = best;
    return which;
  }
  Rgb FloorColor(const Eigen::Vector3d& p) const {
    if (checker <= 0) return Rgb{40, 200, 40};
    const long cell = std::lround(std::floor(p.x() / checker)) + std::lround(std::floor(p.y() / checker));
    return cell % 2 == 0 ? Rgb{40, 200, 40} : Rgb{230, 230, 230};
  }
  fusion::DepthImage Render(const PinholeCamera& K, const Eigen::Isometry3d& world_from_camera) const {
    fusion::DepthImage img;
    img.width = K.width;
    img.height = K.height;
    img.depth.assign(static_cast<std::size_t>(K.width) * K.height, 0.f);
    img.color.assign(img.depth.size(), Rgb{0, 0, 0});
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        const Eigen::Vector3d dir = world_from_camera.rotation() * Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        double t;
        const int which = Hit(world_from_camera.translation(), dir, &t);
        if (which < 0) continue;
        const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
        img.depth[i] = static_cast<float>(t);  // dir has z_cam = 1: t is the depth
        img.color[i] = which == 0 ? FloorColor(world_from_camera.translation() + t * dir) : Rgb{220, 30, 30};
      }
    return img;
  }
};

inline PinholeCamera TestCamera(int width = 320, int height = 240) {
  PinholeCamera K;
  K.width = width;
  K.height = height;
  K.fx = K.fy = 525.0 * width / 640.0;
  K.cx = (width - 1) / 2.0;
  K.cy = (height - 1) / 2.0;
  return K;
}

// A camera at `eye` looking at `target`, image y pointing roughly to world -z (down).
inline Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

}  // namespace ironkit::testing
