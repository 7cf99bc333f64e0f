// The garments preset: garment structure (layers, seams, buttons) that is never labelled,
// compression creases (elongated, tapered, crossing, branching) that are, determinism, and the
// label rule and role in dataset.json.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/check.h"
#include "synth/dataset.h"
#include "synth/internal.h"
#include "synth/scene.h"

namespace ironkit::synth {
namespace {

Scene Garments(std::uint64_t seed, int index) { return MakeScene(SceneOptions{"garments", seed, index}); }

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

const GarmentPart* FindPart(const Scene& s, const std::string& name) {
  for (const GarmentPart& p : s.structure)
    if (p.name == name) return &p;
  return nullptr;
}

// Cells of the collar's ring (clear of its edges, its topstitch and the placket) on the board top.
std::vector<std::size_t> CollarRingCells(const Scene& s) {
  const GarmentPart* collar = FindPart(s, "collar");
  std::vector<std::size_t> out;
  if (!collar) return out;
  Vec2d c = Vec2d::Zero();
  for (const Vec2d& q : collar->outline) c += q;
  c /= static_cast<double>(collar->outline.size());
  const double r_out = (collar->outline[0] - c).norm(), r_in = 0.075;
  const GarmentGrid& g = s.garment;
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const std::size_t i = g.Index(ix, iy);
      const Vec2d p = g.CellCentre(ix, iy), uv = s.LayoutUv(p);
      const double r = (uv - c).norm();
      if (g.mask[i] && s.board.Contains(p) && r > r_in + 0.006 && r < r_out - 0.012 && std::abs(uv.y()) > 0.03 &&
          g.structure_kind[i] == static_cast<std::uint8_t>(StructureKind::kLayer))
        out.push_back(i);
    }
  return out;
}

TEST(SynthGarments, PresetIsRegisteredWithTwelveScans) {
  const auto names = PresetNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "garments"), names.end());
  EXPECT_EQ(PresetDefaultCount("garments"), 12);
}

TEST(SynthGarments, FlatStructuredShirtHasNoLabelsAndACollarThreeLayersUp) {
  const Scene s = Garments(5, 0);  // plan 0: a shirt or polo, no creases
  ASSERT_EQ(s.garment_type, GarmentType::kShirt);
  EXPECT_TRUE(s.wrinkles.empty());
  ASSERT_FALSE(s.structure.empty());
  ASSERT_GT(s.layer_thickness, 0.0);
  const LabelGrid labels = ComputeLabelGrid(s);
  EXPECT_EQ(labels.labelled_cells, 0u);
  EXPECT_GT(labels.garment_cells, 10000u);
  // The collar (collar + under collar + stand) stands 3 layers above the body.
  const std::vector<std::size_t> ring = CollarRingCells(s);
  ASSERT_GT(ring.size(), 200u);
  std::vector<double> step;
  for (std::size_t i : ring) step.push_back(s.garment.structure[i]);
  EXPECT_NEAR(Median(step), 3.0 * s.layer_thickness, 0.1 * s.layer_thickness);
  // Buttons and seams are there, and the structure is part of the flat surface (no excess).
  std::map<int, int> kinds;
  for (std::size_t i = 0; i < s.garment.mask.size(); ++i) {
    if (!s.garment.mask[i]) continue;
    ++kinds[s.garment.structure_kind[i]];
    EXPECT_EQ(s.garment.height[i], s.garment.flat[i]);
  }
  EXPECT_GT(kinds[static_cast<int>(StructureKind::kButton)], 20);
  EXPECT_GT(kinds[static_cast<int>(StructureKind::kSeam)], 500);
}

TEST(SynthGarments, FlatGarmentScanHasZeroLabelsAndTheCollarStandsUpInTheMesh) {
  const Scene s = Garments(5, 0);
  const KinfuResult r = SimulateKinfu(s, PresetScannerOptions("garments"));
  const auto& label = *r.scan.property("label");
  const auto* structure = r.scan.property("structure");
  ASSERT_NE(structure, nullptr);
  EXPECT_EQ(std::count_if(label.begin(), label.end(), [](double v) { return v != 0; }), 0);
  EXPECT_GT(std::count(structure->begin(), structure->end(), 1.0), 2000);
  // Board-frame height of the fused surface: collar ring vertices against plain body vertices.
  const Eigen::Isometry3d board_from_scan = r.board_from_scan;
  const GarmentPart* collar = FindPart(s, "collar");
  ASSERT_NE(collar, nullptr);
  Vec2d c = Vec2d::Zero();
  for (const Vec2d& q : collar->outline) c += q;
  c /= static_cast<double>(collar->outline.size());
  const double r_out = (collar->outline[0] - c).norm();
  std::vector<double> ring_z, body_z;
  const auto& garment = *r.scan.property("garment");
  for (std::size_t i = 0; i < r.scan.points.size(); ++i) {
    if (garment[i] == 0) continue;
    const Vec3d p = board_from_scan * r.scan.points[i].cast<double>();
    if (!s.board.Contains(p.head<2>())) continue;
    const Vec2d uv = s.LayoutUv(p.head<2>());
    const double rr = (uv - c).norm();
    if ((*structure)[i] == 1.0 && rr > 0.075 + 0.008 && rr < r_out - 0.012 && std::abs(uv.y()) > 0.03) ring_z.push_back(p.z());
    if ((*structure)[i] == 0.0 && rr > r_out + 0.03 && rr < r_out + 0.10 && std::abs(uv.y()) > 0.05) body_z.push_back(p.z());
  }
  ASSERT_GT(ring_z.size(), 100u);
  ASSERT_GT(body_z.size(), 100u);
  EXPECT_NEAR(Median(ring_z) - Median(body_z), 3.0 * s.layer_thickness, 0.0012);
}

TEST(SynthGarments, CompressionCreasesAreElongatedTaperedAndLabelled) {
  int checked = 0;
  for (int index : {1, 3, 7, 8, 10, 11}) {
    const Scene s = Garments(5, index);
    const LabelGrid labels = ComputeLabelGrid(s);
    const GarmentGrid& g = s.garment;
    for (std::size_t w = 0; w < s.wrinkles.size(); ++w) {
      const Wrinkle& wr = s.wrinkles[w];
      if (wr.kind != "compression") continue;
      // Tapered: nothing at either tip, the crest peak inside.
      EXPECT_EQ(wr.crest_height.front(), 0.0);
      EXPECT_NEAR(wr.crest_height.back(), 0.0, 1e-12);
      EXPECT_GT(wr.height, 0.002);
      // Labelled cells of this crease: elongated along it (PCA aspect ratio).
      Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
      Vec2d mean = Vec2d::Zero();
      std::vector<Vec2d> pts;
      for (int iy = 0; iy < g.ny; ++iy)
        for (int ix = 0; ix < g.nx; ++ix)
          if (labels.label[g.Index(ix, iy)] == w + 1) pts.push_back(g.CellCentre(ix, iy));
      if (pts.size() < 50) continue;  // a weak outer crease mostly owned by its neighbours
      for (const Vec2d& p : pts) mean += p;
      mean /= static_cast<double>(pts.size());
      for (const Vec2d& p : pts) cov += (p - mean) * (p - mean).transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
      const double aspect = std::sqrt(eig.eigenvalues()(1) / std::max(eig.eigenvalues()(0), 1e-12));
      EXPECT_GT(aspect, 2.5) << "index " << index << " crease " << w + 1;
      ++checked;
    }
  }
  EXPECT_GE(checked, 6);
}

TEST(SynthGarments, CrossingFamiliesCrossAndBothAreLabelled) {
  const Scene s = Garments(5, 3);  // trousers, two families, the second crossing the first
  std::map<int, std::vector<const Wrinkle*>> families;
  for (const Wrinkle& w : s.wrinkles)
    if (w.family > 0) families[w.family].push_back(&w);
  ASSERT_EQ(families.size(), 2u);
  double closest = 1e9, angle = 0;
  for (const Wrinkle* a : families.begin()->second)
    for (const Wrinkle* b : families.rbegin()->second)
      for (std::size_t i = 0; i < a->centreline.size(); ++i)
        for (std::size_t j = 0; j < b->centreline.size(); ++j) {
          const double d = (a->centreline[i] - b->centreline[j]).norm();
          if (d < closest) {
            closest = d;
            const Vec2d da = (a->centreline.back() - a->centreline.front()).normalized();
            const Vec2d db = (b->centreline.back() - b->centreline.front()).normalized();
            angle = std::acos(std::min(1.0, std::abs(da.dot(db)))) * 180.0 / 3.14159265358979;
          }
        }
  EXPECT_LT(closest, 0.006);
  EXPECT_GT(angle, 30.0);
  const LabelGrid labels = ComputeLabelGrid(s);
  std::map<int, std::size_t> per_family;
  for (std::size_t i = 0; i < labels.label.size(); ++i)
    if (labels.label[i]) ++per_family[s.wrinkles[labels.label[i] - 1].family];
  EXPECT_EQ(per_family.size(), 2u);
  for (const auto& [family, cells] : per_family) EXPECT_GT(cells, 300u) << "family " << family;
}

TEST(SynthGarments, BranchesForkFromTheirCrease) {
  int branches = 0;
  for (int index : {7, 9, 10, 11}) {
    const Scene s = Garments(5, index);
    for (const Wrinkle& b : s.wrinkles) {
      if (b.kind != "branch") continue;
      ++branches;
      double d = 1e9;  // the branch starts on a crease of its family
      for (const Wrinkle& p : s.wrinkles)
        if (&p != &b && p.family == b.family) {
          double dist;
          internal::PolylineNearest(p.centreline, b.centreline.front(), &dist, nullptr, nullptr, nullptr);
          d = std::min(d, dist);
        }
      EXPECT_LT(d, 1e-9);
      EXPECT_GT(b.crest_height.front(), 0.5 * b.height);  // full height at the fork, tapering away
      EXPECT_NEAR(b.crest_height.back(), 0.0, 1e-12);
    }
  }
  EXPECT_GE(branches, 3);
}

TEST(SynthGarments, DishclothsLieOnATable) {
  const Scene s = Garments(5, 6);
  EXPECT_EQ(s.garment_type, GarmentType::kDishcloth);
  EXPECT_EQ(s.support, "table");
  EXPECT_GE(s.board.tail_half_width, 0.35);
  EXPECT_EQ(s.board.nose_radius, s.board.tail_half_width);
  EXPECT_LE(s.layer_thickness, 0.0015);  // thin cloth
  EXPECT_EQ(ComputeLabelGrid(s).labelled_cells, 0u);
}

TEST(SynthGarments, DeterministicPerSeedAndDifferentAcrossSeeds) {
  for (int index : {0, 3, 8}) {
    const Scene a = Garments(6, index), b = Garments(6, index), c = Garments(7, index);
    EXPECT_EQ(a.garment.height, b.garment.height);
    EXPECT_EQ(a.garment.structure_kind, b.garment.structure_kind);
    EXPECT_EQ(a.wrinkles.size(), b.wrinkles.size());
    EXPECT_NE(a.garment.height, c.garment.height);
  }
}

TEST(SynthGarments, HouseholdMixesStructureThatIsNeverLabelled) {
  int structured = 0, compression = 0;
  for (int index = 0; index < 24; ++index) {
    const Scene s = MakeScene(SceneOptions{"household", index < 12 ? 2026u : 1u, index % 12});
    structured += !s.structure.empty();
    for (const Wrinkle& w : s.wrinkles) compression += w.kind == "compression";
    if (s.structure.empty()) continue;
    // The structure never shows in the labels: a structured household garment without
    // wrinkles is labelled flat.
    if (s.wrinkles.empty()) {
      EXPECT_EQ(ComputeLabelGrid(s).labelled_cells, 0u);
    }
  }
  EXPECT_GE(structured, 6);
  EXPECT_LE(structured, 18);
  EXPECT_GE(compression, 1);
}

TEST(SynthGarments, DatasetJsonRecordsTheLabelRuleTheRoleAndTheStructure) {
  DatasetOptions o;
  o.preset = "garments";
  o.seed = 5;
  o.count = 2;
  o.points = 20000;
  o.role = "tuning";
  std::vector<GeneratedScan> scans;
  for (int i = 0; i < o.count; ++i) scans.push_back(GenerateScan(o, i));
  const nlohmann::json j = nlohmann::json::parse(DatasetJson(o, scans));
  EXPECT_EQ(j.at("role"), "tuning");
  const std::string labels = j.at("labels").get<std::string>();
  EXPECT_EQ(labels.rfind("synthetic, rule: ", 0), 0u) << labels;
  EXPECT_NE(labels.find("never labelled"), std::string::npos);
  EXPECT_NE(j.at("command").get<std::string>().find("--role tuning"), std::string::npos);
  EXPECT_EQ(j["scans"][0].at("labelled_vertices"), 0);
  EXPECT_GT(j["scans"][0].at("structure").size(), 3u);
  EXPECT_GT(j["scans"][1].at("labelled_vertices").get<int>(), 0);
  EXPECT_EQ(j["scans"][1]["wrinkle_list"][0].at("kind"), "compression");
  DatasetOptions bad = o;
  bad.role = "evaluation";
  EXPECT_THROW(bad.Check(), Error);
}

}  // namespace
}  // namespace ironkit::synth
