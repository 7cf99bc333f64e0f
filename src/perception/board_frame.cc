#include "perception/board_frame.h"

#include <Eigen/Eigenvalues>

namespace ironkit {

Eigen::Isometry3d BoardFromScan(const std::vector<Vec3f>& points_scan,
                                const std::vector<std::uint32_t>& inliers,
                                const Eigen::Vector4d& plane_scan) {
  const Eigen::Vector3d n = plane_scan.head<3>().normalized();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::uint32_t i : inliers) centroid += points_scan[i].cast<double>();
  if (!inliers.empty()) centroid /= static_cast<double>(inliers.size());
  // Project the centroid on the plane.
  centroid -= (n.dot(centroid) + plane_scan[3]) * n;

  // Long axis: principal direction of the inliers within the plane.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::uint32_t i : inliers) {
    Eigen::Vector3d d = points_scan[i].cast<double>() - centroid;
    d -= n.dot(d) * n;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d x = eig.eigenvectors().col(2);
  x -= n.dot(x) * n;
  if (x.norm() < 1e-9) {  // degenerate: any axis orthogonal to n
    x = n.unitOrthogonal();
  }
  x.normalize();
  // Fix the sign deterministically: +x has a non-negative component along the scan's
  // dominant axis of x (ties -> scan x, then y).
  int k = 0;
  x.cwiseAbs().maxCoeff(&k);
  if (x[k] < 0) x = -x;
  const Eigen::Vector3d y = n.cross(x);
  Eigen::Matrix3d scan_R_board;
  scan_R_board.col(0) = x;
  scan_R_board.col(1) = y;
  scan_R_board.col(2) = n;
  Eigen::Isometry3d scan_from_board = Eigen::Isometry3d::Identity();
  scan_from_board.linear() = scan_R_board;
  scan_from_board.translation() = centroid;
  return scan_from_board.inverse();
}

std::vector<Vec3f> Transform(const Eigen::Isometry3d& b_from_a, const std::vector<Vec3f>& p_a) {
  const Eigen::Isometry3f t = b_from_a.cast<float>();
  std::vector<Vec3f> out(p_a.size());
  for (std::size_t i = 0; i < p_a.size(); ++i) out[i] = t * p_a[i];
  return out;
}

}  // namespace ironkit
