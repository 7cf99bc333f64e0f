// The board frame: origin on the board plane under the centroid of its inliers, +z along the
// plane normal (up), +x along the board's long axis (principal direction of the inliers).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/scan.h"

namespace ironkit {

// plane_scan: unit normal pointing up. inliers: indices into points_scan of the plane.
Eigen::Isometry3d BoardFromScan(const std::vector<Vec3f>& points_scan,
                                const std::vector<std::uint32_t>& inliers,
                                const Eigen::Vector4d& plane_scan);

std::vector<Vec3f> Transform(const Eigen::Isometry3d& b_from_a, const std::vector<Vec3f>& p_a);

}  // namespace ironkit
