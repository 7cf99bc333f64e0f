// The closed loop (closed_loop/closed_loop.h) on a simple scene with exact ground truth: ridges of
// cloth on a board that the mock arm flattens, and a stand-in perception that sees the ridge
// cells above its own threshold. Convergence (ground truth vs perception's belief), base moves,
// path splitting, the board-tilt refusal and the Table II writer.
#include <gtest/gtest.h>

#include <cmath>

#include "closed_loop/closed_loop.h"
#include "core/check.h"

namespace ironkit::closed_loop {
namespace {

using namespace control;  // the controller, arm and mock the loop runs

constexpr double kFlat = 0.002;  // m, flat cloth on the whole board

struct Ridge {
  Eigen::Vector2d start, end;  // board frame, m
  double height = 0.008;       // m above the flat cloth
  double half_width = 0.01;    // m
};

// A board (|x| <= 0.4, |y| <= 0.3) with ridges of cloth on a 2 mm grid; ridge cells belong to
// the nearest ridge.
class RidgeScene : public IroningScene {
 public:
  static constexpr double kCell = 0.002, kHalfX = 0.4, kHalfY = 0.3;
  RidgeScene(std::vector<Ridge> ridges, Eigen::Isometry3d robot_from_board)
      : perceived_(robot_from_board), ridges_(std::move(ridges)), robot_from_board_(robot_from_board),
        nx_(static_cast<int>(2 * kHalfX / kCell) + 1), ny_(static_cast<int>(2 * kHalfY / kCell) + 1),
        excess_(nx_ * ny_, 0.0f), owner_(nx_ * ny_, -1), surface_(this) {
    for (int iy = 0; iy < ny_; ++iy)
      for (int ix = 0; ix < nx_; ++ix) {
        const Eigen::Vector2d p = Cell(ix, iy);
        for (std::size_t r = 0; r < ridges_.size(); ++r) {
          const Ridge& rd = ridges_[r];
          const Eigen::Vector2d d = rd.end - rd.start;
          const double t = std::clamp((p - rd.start).dot(d) / d.squaredNorm(), 0.0, 1.0);
          if ((rd.start + t * d - p).norm() <= rd.half_width) {
            excess_[iy * nx_ + ix] = static_cast<float>(rd.height);
            owner_[iy * nx_ + ix] = static_cast<int>(r);
          }
        }
      }
  }

  // Perception stand-in: wrinkle cells are ridge cells with excess >= perception_threshold;
  // the path runs along the centreline of each ridge that still has such cells, in robot frame.
  Observation Observe(int look) override {
    ++observed;
    Observation o;
    int wrinkle = 0, garment = 0;
    std::vector<bool> seen(ridges_.size(), false);
    for (std::size_t i = 0; i < excess_.size(); ++i) {
      ++garment;
      if (owner_[i] >= 0 && excess_[i] >= perception_threshold) {
        ++wrinkle;
        seen[owner_[i]] = true;
      }
    }
    o.wrinkleness = static_cast<double>(wrinkle) / garment;
    o.status = wrinkle > 0 ? "ok" : "no_wrinkles";
    o.brief = "look " + std::to_string(look) + ": " + std::to_string(wrinkle) + " wrinkle cells";
    for (std::size_t r = 0; r < ridges_.size(); ++r) {
      if (!seen[r] && !path_always) continue;
      const Ridge& rd = ridges_[r];
      const int n = std::max(1, static_cast<int>(std::lround((rd.end - rd.start).norm() / 0.005)));
      for (int k = 0; k <= n; ++k) {
        const Eigen::Vector2d p = rd.start + (rd.end - rd.start) * (static_cast<double>(k) / n) + path_offset;
        o.path_robot.push_back(robot_from_board_ * Eigen::Vector3d(p.x(), p.y(), kFlat));
      }
    }
    if (path_always && o.wrinkleness == 0.0) o.wrinkleness = 1e-3;  // a perception that never converges
    o.robot_from_board = perceived_;
    return o;
  }
  ContactSurface* Surface() override { return &surface_; }
  Eigen::Isometry3d RobotFromBoard() const override { return robot_from_board_; }
  bool CanRescan() const override { return can_rescan; }
  int TrueVisibleWrinkles() const override {
    if (!has_truth) return -1;
    std::vector<float> peak(ridges_.size(), 0.0f);
    for (std::size_t i = 0; i < excess_.size(); ++i)
      if (owner_[i] >= 0) peak[owner_[i]] = std::max(peak[owner_[i]], excess_[i]);
    int visible = 0;
    for (float p : peak) visible += p >= kVisible ? 1 : 0;
    return visible;
  }
  double Peak() const {
    float m = 0;
    for (float e : excess_) m = std::max(m, e);
    return m;
  }

  static constexpr double kVisible = 0.001;  // m, ground truth: a ridge is visible above 1 mm
  double perception_threshold = 0.001;       // m
  Eigen::Vector2d path_offset = Eigen::Vector2d::Zero();  // a perception that points beside the ridge
  bool path_always = false;
  bool can_rescan = true, has_truth = true;
  Eigen::Isometry3d perceived_;
  int observed = 0;

 private:
  class Cloth : public ContactSurface {
   public:
    explicit Cloth(RidgeScene* s) : s_(s) {}
    bool Sample(double x, double y, double* h) const override {
      if (std::abs(x) > kHalfX || std::abs(y) > kHalfY) return false;
      const int ix = std::clamp(static_cast<int>(std::lround((x + kHalfX) / kCell)), 0, s_->nx_ - 1);
      const int iy = std::clamp(static_cast<int>(std::lround((y + kHalfY) / kCell)), 0, s_->ny_ - 1);
      *h = kFlat + s_->excess_[iy * s_->nx_ + ix];
      return true;
    }
    void Press(const Eigen::Vector2d& c, double yaw, const Eigen::Vector2d& half, double keep) override {
      const double reach = half.norm();
      for (int iy = std::max(0, static_cast<int>((c.y() - reach + kHalfY) / kCell));
           iy <= std::min(s_->ny_ - 1, static_cast<int>((c.y() + reach + kHalfY) / kCell) + 1); ++iy)
        for (int ix = std::max(0, static_cast<int>((c.x() - reach + kHalfX) / kCell));
             ix <= std::min(s_->nx_ - 1, static_cast<int>((c.x() + reach + kHalfX) / kCell) + 1); ++ix) {
          const Eigen::Vector2d d = Eigen::Rotation2Dd(-yaw) * (s_->Cell(ix, iy) - c);
          if (std::abs(d.x()) <= half.x() && std::abs(d.y()) <= half.y())
            s_->excess_[iy * s_->nx_ + ix] *= static_cast<float>(keep);
        }
    }

   private:
    RidgeScene* s_;
  };

  Eigen::Vector2d Cell(int ix, int iy) const { return {-kHalfX + ix * kCell, -kHalfY + iy * kCell}; }

  std::vector<Ridge> ridges_;
  Eigen::Isometry3d robot_from_board_;
  int nx_, ny_;
  std::vector<float> excess_;
  std::vector<int> owner_;
  Cloth surface_;
};

// The board far from the arm's reach and turned: only the base moves make it ironable.
Eigen::Isometry3d FarBoard() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(0.9, 0.4, -0.35));
  t.rotate(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()));
  return t;
}

ClosedLoopOptions Quiet() {
  ClosedLoopOptions o;
  o.mock.force_noise = 0.5;
  return o;
}

double ArcLength(const std::vector<Eigen::Vector3d>& path) {
  double s = 0;
  for (std::size_t i = 1; i < path.size(); ++i) s += (path[i] - path[i - 1]).head<2>().norm();
  return s;
}

std::vector<Eigen::Vector3d> Line(double length, double spacing) {
  std::vector<Eigen::Vector3d> path;
  const int n = static_cast<int>(std::lround(length / spacing));
  for (int i = 0; i <= n; ++i) path.emplace_back(0.1 + i * spacing * 0.6, -0.2 - i * spacing * 0.8, -0.2);
  return path;
}

TEST(ClosedLoopOptions, DefaultsAreValid) { EXPECT_NO_THROW(ClosedLoopOptions().Check()); }

TEST(ClosedLoopOptions, InvalidNamesTheField) {
  ClosedLoopOptions o;
  o.max_piece_length = 0;
  try {
    o.Check();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ClosedLoopOptions.max_piece_length"), std::string::npos) << e.what();
  }
}

TEST(SplitPath, PiecesAreAtMostTheMaxLengthAndShareTheirEnds) {
  const auto path = Line(1.0, 0.005);  // 201 waypoints, 1 m
  const auto pieces = SplitPath(path, 0.3);
  ASSERT_EQ(pieces.size(), 4u);  // 0.3 + 0.3 + 0.3 + 0.1
  std::vector<Eigen::Vector3d> joined = pieces.front();
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    EXPECT_LE(ArcLength(pieces[k]), 0.3 + 1e-9) << "piece " << k;
    EXPECT_GE(pieces[k].size(), 2u);
    if (k > 0) {
      EXPECT_EQ(pieces[k].front(), pieces[k - 1].back());
      joined.insert(joined.end(), pieces[k].begin() + 1, pieces[k].end());
    }
  }
  EXPECT_NEAR(ArcLength(pieces[0]), 0.3, 1e-9);
  EXPECT_NEAR(ArcLength(pieces[3]), 0.1, 1e-9);
  EXPECT_EQ(joined, path);  // nothing lost, nothing repeated
  EXPECT_EQ(SplitPath(path, 5.0).size(), 1u);
}

TEST(SplitPath, LongSegmentAndEdgeCases) {
  const std::vector<Eigen::Vector3d> path = {{0, 0, 0}, {0.01, 0, 0}, {0.5, 0, 0}, {0.51, 0, 0}};
  const auto pieces = SplitPath(path, 0.1);
  ASSERT_EQ(pieces.size(), 3u);
  EXPECT_EQ(pieces[1], (std::vector<Eigen::Vector3d>{{0.01, 0, 0}, {0.5, 0, 0}}));  // 0.49 m alone
  EXPECT_TRUE(SplitPath({}, 0.1).empty());
  EXPECT_EQ(SplitPath({{1, 2, 3}}, 0.1).size(), 1u);
  EXPECT_THROW(SplitPath(path, 0.0), Error);
}

TEST(BaseMove, PutsTheCentroidAtTheReachCentreAlongRobotY) {
  ClosedLoopOptions o;
  std::vector<Eigen::Vector3d> piece;
  for (int i = 0; i <= 40; ++i) piece.emplace_back(0.7 + 0.005 * i * std::cos(0.4), 0.3 + 0.005 * i * std::sin(0.4), -0.35);
  const Eigen::Isometry3d move = BaseMove(piece, -0.352, o);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : piece) c += move * p;
  c /= piece.size();
  EXPECT_NEAR(c.x(), o.reach_centre.x(), 1e-12);
  EXPECT_NEAR(c.y(), o.reach_centre.y(), 1e-12);
  EXPECT_NEAR(c.z(), -o.board_below_waist + 0.002, 1e-12);  // the path is 2 mm above the board top
  const Eigen::Vector3d dir = move.linear() * (piece.back() - piece.front()).normalized();
  EXPECT_NEAR(std::abs(dir.y()), 1.0, 1e-9);  // long axis along robot y
  EXPECT_NEAR(move.linear()(2, 2), 1.0, 1e-15);  // a rotation about z only
}

TEST(BoardTilt, AngleFromRobotZ) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  EXPECT_NEAR(BoardTiltDeg(t), 0.0, 1e-12);
  t.rotate(Eigen::AngleAxisd(5.0 * M_PI / 180, Eigen::Vector3d(1, 1, 0).normalized()));
  EXPECT_NEAR(BoardTiltDeg(t), 5.0, 1e-9);
}

// One ridge on a far, turned board: one pass (after the base move) flattens it; ground truth
// and perception agree that the loop converged.
TEST(ClosedLoop, ConvergesOnASimpleScene) {
  RidgeScene scene({{{-0.1, -0.05}, {0.1, 0.05}}}, FarBoard());
  const ClosedLoopOptions o = Quiet();
  const ClosedLoopResult r = RunClosedLoop(scene, o, "test");
  EXPECT_TRUE(r.abort_reason.empty()) << r.BriefReport() << " " << r.abort_detail;
  EXPECT_EQ(r.passes, 1) << r.BriefReport();
  ASSERT_TRUE(r.converged.has_value());
  EXPECT_TRUE(*r.converged) << r.BriefReport();
  EXPECT_TRUE(r.perception_converged);
  ASSERT_EQ(r.looks.size(), 2u);
  EXPECT_EQ(r.looks[0].observation.true_visible_wrinkles, 1);
  EXPECT_GT(r.looks[0].observation.wrinkleness, 0.0);
  EXPECT_EQ(r.looks[1].observation.true_visible_wrinkles, 0);
  EXPECT_EQ(r.looks[1].observation.wrinkleness, 0.0);
  EXPECT_LT(scene.Peak(), RidgeScene::kVisible);
  ASSERT_EQ(r.looks[0].pieces.size(), 1u);
  EXPECT_TRUE(r.looks[0].pieces[0].result.completed);
  EXPECT_EQ(r.log.runs.size(), 1u);
  EXPECT_EQ(r.log.runs[0].iteration, 1);
}

// Every piece the arm irons is where the arm reaches: centroid at reach_centre, long axis
// along robot y, board top board_below_waist under the waist; a 0.5 m ridge with pieces of at
// most 0.2 m is ironed in 3 pieces, each after its own base move, and flattened.
TEST(ClosedLoop, LongPathIsIronedInPiecesEachAfterABaseMove) {
  RidgeScene scene({{{-0.25, 0.0}, {0.25, 0.0}}}, FarBoard());
  ClosedLoopOptions o = Quiet();
  o.max_piece_length = 0.2;
  const ClosedLoopResult r = RunClosedLoop(scene, o, "test");
  ASSERT_GE(r.looks.size(), 1u);
  ASSERT_EQ(r.looks[0].pieces.size(), 3u) << r.BriefReport();
  EXPECT_TRUE(r.converged.value_or(false)) << r.BriefReport() << " " << r.abort_detail;
  for (std::size_t k = 0; k < 3; ++k) {
    const ArmLogRun& run = r.log.runs[k];
    EXPECT_LE(ArcLength(run.path_robot), o.max_piece_length + 1e-9);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : run.path_robot) c += p;
    c /= run.path_robot.size();
    EXPECT_NEAR(c.x(), o.reach_centre.x(), 1e-9);
    EXPECT_NEAR(c.y(), o.reach_centre.y(), 1e-9);
    EXPECT_NEAR(c.z(), -o.board_below_waist + kFlat, 1e-9);
    const Eigen::Vector3d d = run.path_robot.back() - run.path_robot.front();
    EXPECT_LT(std::abs(d.x()), 1e-9 + 1e-6 * d.norm());
    EXPECT_TRUE(r.looks[0].pieces[k].result.completed) << r.looks[0].pieces[k].result.BriefReport();
    // Consecutive base moves differ (the base walks along the path).
    if (k > 0) {
      EXPECT_GT((r.looks[0].pieces[k].base_move.translation() - r.looks[0].pieces[k - 1].base_move.translation()).norm(),
                0.1);
    }
  }
}

// Perception blind to a low ridge (sees only >= 4 mm, the ridge is 3 mm): it believes the
// garment flat at the first look; ground truth says the loop did not converge.
TEST(ClosedLoop, FalseConvergenceIsNotConvergence) {
  RidgeScene scene({{{-0.1, 0.0}, {0.1, 0.0}, 0.003}}, FarBoard());
  scene.perception_threshold = 0.004;
  const ClosedLoopResult r = RunClosedLoop(scene, Quiet(), "test");
  EXPECT_TRUE(r.perception_converged);
  ASSERT_TRUE(r.converged.has_value());
  EXPECT_FALSE(*r.converged);
  EXPECT_EQ(r.final_true_visible_wrinkles, 1);
  EXPECT_EQ(r.passes, 0);
  const Table2 t = MakeTable2({r});
  EXPECT_NE(t.summary.find("Converged (true visible wrinkles 0): 0 of 1"), std::string::npos) << t.summary;
  EXPECT_NE(t.summary.find("false convergence (perception 0 while a wrinkle remains): 1"), std::string::npos)
      << t.summary;
}

// A perception that points beside the ridge never flattens it: the loop stops after
// max_iterations passes, not converged by either measure.
TEST(ClosedLoop, StopsAfterMaxIterations) {
  RidgeScene scene({{{-0.1, 0.0}, {0.1, 0.0}}}, FarBoard());
  scene.path_offset = Eigen::Vector2d(0.0, 0.12);
  scene.path_always = true;
  ClosedLoopOptions o = Quiet();
  o.max_iterations = 2;
  const ClosedLoopResult r = RunClosedLoop(scene, o, "test");
  EXPECT_EQ(r.passes, 2) << r.BriefReport() << " " << r.abort_detail;
  EXPECT_EQ(r.looks.size(), 3u);
  EXPECT_FALSE(r.perception_converged);
  EXPECT_FALSE(r.converged.value_or(true));
  EXPECT_EQ(r.final_true_visible_wrinkles, 1);
  EXPECT_NEAR(scene.Peak(), 0.008, 1e-9);
}

TEST(ClosedLoop, TiltedBoardIsRefused) {
  RidgeScene scene({{{-0.1, 0.0}, {0.1, 0.0}}}, FarBoard());
  scene.perceived_ = FarBoard() * Eigen::AngleAxisd(5.0 * M_PI / 180, Eigen::Vector3d::UnitX());
  ClosedLoopResult r = RunClosedLoop(scene, Quiet(), "test");
  EXPECT_EQ(r.abort_reason, "board_not_level");
  EXPECT_NE(r.abort_detail.find("max_board_tilt_deg"), std::string::npos) << r.abort_detail;
  EXPECT_EQ(r.passes, 0);
  EXPECT_TRUE(r.log.runs.empty());
  ClosedLoopOptions lenient = Quiet();
  lenient.max_board_tilt_deg = 6.0;
  r = RunClosedLoop(scene, lenient, "test");
  EXPECT_EQ(r.passes, 1) << r.BriefReport();
}

// A scene that cannot be looked at again (a stored scan) is ironed once; without ground truth
// convergence is unknown.
TEST(ClosedLoop, OneLookSceneIsIronedOnce) {
  RidgeScene scene({{{-0.1, 0.0}, {0.1, 0.0}}}, FarBoard());
  scene.can_rescan = false;
  scene.has_truth = false;
  const ClosedLoopResult r = RunClosedLoop(scene, Quiet(), "test");
  EXPECT_EQ(scene.observed, 1);
  EXPECT_EQ(r.passes, 1);
  EXPECT_EQ(r.looks.size(), 1u);
  EXPECT_FALSE(r.converged.has_value());
  EXPECT_FALSE(r.perception_converged);
  const nlohmann::json j = ToJson(r, Quiet());
  EXPECT_TRUE(j["converged"].is_null());
  EXPECT_EQ(j["iterations"], 1);
}

TEST(Table2, GroundTruthIsTheHeadlineRowBesidePerception) {
  ClosedLoopResult flat, fooled;
  flat.passes = 1;
  flat.converged = true;
  flat.perception_converged = true;
  flat.final_true_visible_wrinkles = 0;
  flat.looks.resize(2);
  flat.looks[0].observation.true_visible_wrinkles = 2;
  flat.looks[0].observation.wrinkleness = 0.2;
  flat.looks[0].pieces.resize(1);
  flat.looks[1].look = 1;
  flat.looks[1].observation.true_visible_wrinkles = 0;
  fooled = flat;
  fooled.converged = false;
  fooled.final_true_visible_wrinkles = 1;
  fooled.looks[1].observation.true_visible_wrinkles = 1;
  const Table2 t = MakeTable2({flat, fooled});
  const std::string first_row = t.markdown.substr(t.markdown.find("|---|"));
  const std::size_t row1 = first_row.find('\n') + 1;
  const std::string headline = first_row.substr(row1, first_row.find('\n', row1) - row1);
  EXPECT_NE(headline.find("true visible wrinkles 0"), std::string::npos) << headline;
  EXPECT_NE(headline.find("**yes**"), std::string::npos) << headline;
  EXPECT_NE(headline.find("**no**"), std::string::npos) << headline;
  EXPECT_NE(t.markdown.find("| Perception's belief: converged (wrinkleness 0) | yes | yes |"), std::string::npos)
      << t.markdown;
  EXPECT_NE(t.markdown.find("| 2 -> 0 | 2 -> 1 |"), std::string::npos) << t.markdown;
  EXPECT_NE(t.summary.find("1 of 2"), std::string::npos) << t.summary;
  EXPECT_NE(t.fig5_csv.find("2,1,0,1\n"), std::string::npos) << t.fig5_csv;
}

}  // namespace
}  // namespace ironkit::closed_loop
