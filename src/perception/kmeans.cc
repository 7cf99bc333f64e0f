#include "perception/kmeans.h"

#include <limits>
#include <random>

#include "core/check.h"

namespace ironkit {

void KMeansOptions::Check() const {
  IRONKIT_CHECK_OPTION(k >= 1, "kmeans.k", k, ">= 1");
  IRONKIT_CHECK_OPTION(attempts >= 1, "kmeans.attempts", attempts, ">= 1");
  IRONKIT_CHECK_OPTION(max_iterations >= 1, "kmeans.max_iterations", max_iterations, ">= 1");
}

KMeansResult KMeans(const Eigen::MatrixXd& x, const KMeansOptions& options) {
  options.Check();
  const Eigen::Index n = x.rows(), d = x.cols();
  IRONKIT_CHECK(n >= options.k, "k-means needs at least k=", options.k, " samples, got ", n);
  std::mt19937_64 rng(options.random_seed);
  KMeansResult best;
  best.inertia = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < options.attempts; ++attempt) {
    // k-means++ seeding.
    Eigen::MatrixXd centers(options.k, d);
    std::uniform_int_distribution<Eigen::Index> pick(0, n - 1);
    centers.row(0) = x.row(pick(rng));
    Eigen::VectorXd dist2 = (x.rowwise() - centers.row(0)).rowwise().squaredNorm();
    for (int c = 1; c < options.k; ++c) {
      const double total = dist2.sum();
      Eigen::Index chosen = pick(rng);
      if (total > 0) {
        double r = std::uniform_real_distribution<double>(0.0, total)(rng);
        for (Eigen::Index i = 0; i < n; ++i) {
          r -= dist2[i];
          if (r <= 0) {
            chosen = i;
            break;
          }
        }
      }
      centers.row(c) = x.row(chosen);
      dist2 = dist2.cwiseMin((x.rowwise() - centers.row(c)).rowwise().squaredNorm());
    }
    std::vector<int> labels(n, -1);
    double inertia = 0;
    for (int it = 0; it < options.max_iterations; ++it) {
      bool changed = false;
      inertia = 0;
      for (Eigen::Index i = 0; i < n; ++i) {
        int arg = 0;
        double bestd = std::numeric_limits<double>::infinity();
        for (int c = 0; c < options.k; ++c) {
          const double dd = (x.row(i) - centers.row(c)).squaredNorm();
          if (dd < bestd) {
            bestd = dd;
            arg = c;
          }
        }
        inertia += bestd;
        if (labels[i] != arg) {
          labels[i] = arg;
          changed = true;
        }
      }
      Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(options.k, d);
      Eigen::VectorXd counts = Eigen::VectorXd::Zero(options.k);
      for (Eigen::Index i = 0; i < n; ++i) {
        sums.row(labels[i]) += x.row(i);
        counts[labels[i]] += 1;
      }
      for (int c = 0; c < options.k; ++c)
        if (counts[c] > 0) centers.row(c) = sums.row(c) / counts[c];
      if (!changed) break;
    }
    if (inertia < best.inertia) {
      best.inertia = inertia;
      best.labels = labels;
      best.centers = centers;
    }
  }
  return best;
}

}  // namespace ironkit
