#include "perception/skeleton_path.h"

#include <opencv2/imgproc.hpp>

#include <queue>

#include "perception/thinning.h"

namespace ironkit {

void PathOptions::Check() const {}

namespace {

constexpr int kDc[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDr[8] = {0, 1, 1, 1, 0, -1, -1, -1};

// Iterative DFS from start; returns the pixel chain start -> target (the DFS tree path).
std::vector<int> DfsPath(const cv::Mat& skel, int start, int target) {
  const int cols = skel.cols;
  std::vector<int> parent(static_cast<std::size_t>(skel.total()), -2);
  std::vector<int> stack{start};
  parent[start] = -1;
  while (!stack.empty()) {
    const int cur = stack.back();
    stack.pop_back();
    if (cur == target) break;
    const int r = cur / cols, c = cur % cols;
    for (int k = 7; k >= 0; --k) {  // reversed so neighbour 0 is explored first
      const int rr = r + kDr[k], cc = c + kDc[k];
      if (rr < 0 || cc < 0 || rr >= skel.rows || cc >= cols) continue;
      const int nb = rr * cols + cc;
      if (!skel.at<std::uint8_t>(rr, cc) || parent[nb] != -2) continue;
      parent[nb] = cur;
      stack.push_back(nb);
    }
  }
  std::vector<int> chain;
  if (parent[target] == -2) return chain;
  for (int p = target; p != -1; p = parent[p]) chain.push_back(p);
  std::reverse(chain.begin(), chain.end());
  return chain;
}

// Furthest skeleton pixel from `from` in graph steps (for loops without leaves).
int FurthestInGraph(const cv::Mat& skel, int from) {
  const int cols = skel.cols;
  std::vector<int> dist(static_cast<std::size_t>(skel.total()), -1);
  std::queue<int> q;
  q.push(from);
  dist[from] = 0;
  int last = from;
  while (!q.empty()) {
    const int cur = q.front();
    q.pop();
    last = cur;
    const int r = cur / cols, c = cur % cols;
    for (int k = 0; k < 8; ++k) {
      const int rr = r + kDr[k], cc = c + kDc[k];
      if (rr < 0 || cc < 0 || rr >= skel.rows || cc >= cols) continue;
      const int nb = rr * cols + cc;
      if (!skel.at<std::uint8_t>(rr, cc) || dist[nb] >= 0) continue;
      dist[nb] = dist[cur] + 1;
      q.push(nb);
    }
  }
  return last;
}

}  // namespace

SkeletonPath ComputeIroningPath(const cv::Mat& blob, const cv::Mat& inner_mask, const PathOptions& options) {
  options.Check();
  SkeletonPath out;
  out.skeleton = cv::Mat::zeros(blob.size(), CV_8U);
  if (cv::countNonZero(blob) == 0) return out;
  out.skeleton = ThinZhangSuen(blob);

  // Distance of each pixel to the garment contour (boundary of the inner mask).
  cv::Mat padded, dist;
  cv::copyMakeBorder(inner_mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::distanceTransform(padded, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  dist = dist(cv::Rect(1, 1, inner_mask.cols, inner_mask.rows));

  const int cols = blob.cols;
  std::vector<int> pixels, leaves;
  for (int r = 0; r < blob.rows; ++r)
    for (int c = 0; c < cols; ++c) {
      if (!out.skeleton.at<std::uint8_t>(r, c)) continue;
      pixels.push_back(r * cols + c);
      int degree = 0;
      for (int k = 0; k < 8; ++k) {
        const int rr = r + kDr[k], cc = c + kDc[k];
        if (rr >= 0 && cc >= 0 && rr < blob.rows && cc < cols && out.skeleton.at<std::uint8_t>(rr, cc)) ++degree;
      }
      if (degree <= 1) leaves.push_back(r * cols + c);
    }
  if (pixels.empty()) return out;
  out.leaves = static_cast<int>(leaves.size());
  const auto d = [&](int p) { return dist.at<float>(p / cols, p % cols); };
  int start = -1, end = -1;
  if (leaves.size() >= 2 || (leaves.size() == 1 && pixels.size() == 1)) {
    // Paper: start = leaf closest to the contour, end = furthest. Ties -> lower index.
    int closest = leaves[0], furthest = leaves[0];
    for (int l : leaves) {
      if (d(l) < d(closest)) closest = l;
      if (d(l) > d(furthest)) furthest = l;
    }
    if (closest == furthest && leaves.size() >= 2) furthest = (leaves[0] == closest) ? leaves[1] : leaves[0];
    start = options.authors_start_end ? furthest : closest;
    end = options.authors_start_end ? closest : furthest;
  } else {
    // A loop (no leaf) or a single leaf on a loop: start at the skeleton pixel closest to the
    // contour (or the leaf), end at the pixel furthest along the skeleton.
    out.loop = leaves.empty();
    start = leaves.empty() ? pixels[0] : leaves[0];
    if (leaves.empty())
      for (int p : pixels)
        if (d(p) < d(start)) start = p;
    end = FurthestInGraph(out.skeleton, start);
  }
  for (int p : DfsPath(out.skeleton, start, end)) out.pixels.emplace_back(p % cols, p / cols);
  return out;
}

}  // namespace ironkit
