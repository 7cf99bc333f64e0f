// Lloyd's k-means with k-means++ seeding from a local, explicitly seeded RNG. Written here
// because cv::kmeans draws its seeds from OpenCV's thread-global RNG (style: local RNGs only).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace ironkit {

struct KMeansOptions {
  int k = 2;
  int attempts = 3;        // restarts; the lowest within-cluster sum of squares is kept
  int max_iterations = 100;
  unsigned random_seed = 7;
  void Check() const;
};

struct KMeansResult {
  std::vector<int> labels;         // per row
  Eigen::MatrixXd centers;         // k x d
  double inertia = 0.0;            // within-cluster sum of squares
};

// features: n x d (row per sample).
KMeansResult KMeans(const Eigen::MatrixXd& features, const KMeansOptions& options);

}  // namespace ironkit
