// Compression creases: what a sheet pushed together along one direction buckles into.
//
// Model (inextensible cloth lying on the board): pushing the cloth together by delta over a
// line lifts it into a ridge whose arc length exceeds its base by delta. For a raised-cosine
// ridge of height h and base width w the excess is pi^2 h^2 / (4 w) (small slopes), so a
// crease that absorbs a shortening delta(s) at arc position s stands
//     h(s) = (2 / pi) sqrt(delta(s) w(s)).
// The push is strongest in the middle of the pushed region and vanishes at its ends, so every
// crease tapers to nothing at both tips: delta(s) = delta_max g(t), t = s / length,
//     g(t) = sin(pi t^q)^p  (q skews the thick part towards one end, p sets how sharp the tips
// are), and the crease narrows towards its tips: w(s) = w_max (0.5 + 0.5 sqrt(g)). One push
// makes a family of n creases about one buckling wavelength apart (3.5-6.5 cm for shirting on a
// board), the middle one strongest; they fan in or out and bend together. Where the push
// splits, a crease forks: a branch leaves the strongest crease at 20-35 deg and takes part of
// its shortening. A second push in another direction makes a crossing family.
#include <algorithm>
#include <cmath>

#include "synth/internal.h"
#include "synth/scene.h"

namespace ironkit::synth {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr int kSamples = 48;  // centreline segments per crease
using internal::Rng;

double CrestHeight(double delta, double width) { return 2.0 / kPi * std::sqrt(std::max(delta, 0.0) * width); }

void Finish(Wrinkle* w) {
  w->length = 0;
  for (std::size_t k = 0; k + 1 < w->centreline.size(); ++k) w->length += (w->centreline[k + 1] - w->centreline[k]).norm();
  w->height = *std::max_element(w->crest_height.begin(), w->crest_height.end());
  w->width = *std::max_element(w->crest_width.begin(), w->crest_width.end());
}

bool FitsOnTop(const Wrinkle& w, const std::function<double(const Vec2d&)>& clearance) {
  for (std::size_t k = 0; k < w.centreline.size(); ++k)
    if (clearance(w.centreline[k]) < 0.5 * w.crest_width[k] + 0.006) return false;
  return true;
}

// Clear of the wrinkles that the new family must not touch (all but `crossing_family`).
bool ClearOf(const Wrinkle& w, const std::vector<Wrinkle>& others, int crossing_family) {
  for (const Wrinkle& o : others) {
    if (crossing_family > 0 && o.family == crossing_family) continue;
    for (std::size_t k = 0; k < w.centreline.size(); k += 2)
      for (const Vec2d& q : o.centreline)
        if ((w.centreline[k] - q).norm() < 0.5 * (w.crest_width[k] + o.width) + 0.01) return false;
  }
  return true;
}

struct FamilyShape {
  Vec2d centre, dir, perp;
  double length, spacing, delta_max, width_max, q, p, fan, bend;
  int creases;
};

// Crease i of a family, over the fraction [t0, t1] of the family's length.
Wrinkle FamilyCrease(const FamilyShape& f, int i, double weight, double t0, double t1) {
  Wrinkle w;
  w.kind = "compression";
  const double offset = (i - 0.5 * (f.creases - 1)) * f.spacing;
  for (int k = 0; k <= kSamples; ++k) {
    const double t = static_cast<double>(k) / kSamples, sn = t0 + (t1 - t0) * t;
    const double lateral = offset * (1.0 - f.fan * (sn - 0.5)) + f.bend * f.length * 4.0 * sn * (1.0 - sn);
    w.centreline.push_back(f.centre + f.dir * (sn - 0.5) * f.length + f.perp * lateral);
    const double g = (k == 0 || k == kSamples) ? 0.0 : std::pow(std::sin(kPi * std::pow(t, f.q)), f.p);
    const double width = f.width_max * (0.5 + 0.5 * std::sqrt(g));
    w.crest_width.push_back(width);
    w.crest_height.push_back(CrestHeight(f.delta_max * weight * g, width));
  }
  return w;
}

// A branch forking off `parent` at sample k0: it takes `share` of the parent's shortening
// there (the parent keeps the rest beyond the fork) and tapers to nothing.
Wrinkle Branch(Wrinkle* parent, int k0, double angle, double length, double share, double p) {
  Wrinkle b;
  b.kind = "branch";
  b.family = parent->family;
  const Vec2d tangent = (parent->centreline[k0 + 1] - parent->centreline[k0 - 1]).normalized();
  const Vec2d dir(std::cos(angle) * tangent.x() - std::sin(angle) * tangent.y(),
                  std::sin(angle) * tangent.x() + std::cos(angle) * tangent.y());
  const double w0 = parent->crest_width[k0], h0 = parent->crest_height[k0];
  const double delta0 = kPi * kPi * h0 * h0 / (4.0 * w0) * share;
  for (int k = 0; k <= kSamples; ++k) {
    const double t = static_cast<double>(k) / kSamples;
    b.centreline.push_back(parent->centreline[k0] + dir * t * length);
    const double g = std::pow(1.0 - t, p) * (k == kSamples ? 0.0 : 1.0);
    const double width = w0 * (0.5 + 0.5 * std::sqrt(g));
    b.crest_width.push_back(width);
    b.crest_height.push_back(CrestHeight(delta0 * g, width));
  }
  for (int k = k0; k <= kSamples; ++k) {  // the parent beyond the fork keeps 1 - share
    const double ramp = std::min(1.0, (k - k0) / 4.0);
    const double keep = 1.0 - share * ramp;
    parent->crest_height[k] *= std::sqrt(keep);  // h ~ sqrt(delta)
  }
  return b;
}
}  // namespace

namespace internal {

int AddCompressionCreases(const CreasePlan& plan, const std::vector<Vec2d>& candidates,
                          const std::function<double(const Vec2d&)>& clearance, Rng* rng, Scene* scene) {
  if (candidates.empty()) return 0;
  int placed = 0;
  FamilyShape first{};
  int first_family = 0;
  for (int fam = 0; fam < plan.families; ++fam) {
    const int family_id = 1 + static_cast<int>(scene->wrinkles.empty() ? 0 : std::max_element(scene->wrinkles.begin(), scene->wrinkles.end(),
        [](const Wrinkle& x, const Wrinkle& y) { return x.family < y.family; })->family);
    const bool cross = plan.crossing && first_family > 0;
    bool ok = false;
    for (int attempt = 0; attempt < 400 && !ok; ++attempt) {
      const double shrink = attempt > 300 ? 0.55 : attempt > 150 ? 0.75 : 1.0;
      FamilyShape f;
      double theta;
      if (cross) {
        const double turn = rng->Uniform(45.0, 90.0) * kPi / 180.0 * (rng->Uniform() < 0.5 ? 1 : -1);
        theta = std::atan2(first.dir.y(), first.dir.x()) + turn;
        f.centre = first.centre + first.dir * rng->Uniform(-0.25, 0.25) * first.length +
                   first.perp * rng->Uniform(-0.5, 0.5) * first.spacing * first.creases;
      } else {
        theta = rng->Uniform(0, kPi);
        f.centre = candidates[static_cast<std::size_t>(rng->Uniform() * candidates.size())];
      }
      f.dir = Vec2d(std::cos(theta), std::sin(theta));
      f.perp = Vec2d(-f.dir.y(), f.dir.x());
      f.length = rng->Uniform(0.14, 0.34) * shrink;
      f.creases = rng->Int(1, 4);
      if (shrink < 1 && f.creases > 2) f.creases = 2;
      f.spacing = rng->Uniform(0.035, 0.065);
      f.delta_max = rng->Uniform(0.002, 0.012);
      f.width_max = rng->Uniform(0.02, 0.045) * std::max(shrink, 0.75);
      f.q = rng->Uniform(0.6, 1.6);
      f.p = rng->Uniform(0.7, 1.3);
      f.fan = rng->Uniform(-0.5, 0.5);
      f.bend = rng->Uniform(-0.12, 0.12);
      std::vector<Wrinkle> creases;
      int strongest = 0;
      double best_weight = 0;
      for (int i = 0; i < f.creases; ++i) {
        const double x = (i - 0.5 * (f.creases - 1)) / std::max(0.8, 0.45 * f.creases);
        const double weight = std::exp(-0.5 * x * x) * rng->Uniform(0.75, 1.0);
        const double span = rng->Uniform(0.7, 1.0), t0 = (1.0 - span) * rng->Uniform();
        creases.push_back(FamilyCrease(f, i, weight, t0, t0 + span));
        creases.back().family = family_id;
        if (weight > best_weight) { best_weight = weight; strongest = i; }
      }
      if (plan.branching) {
        Wrinkle& parent = creases[strongest];
        const int k0 = static_cast<int>(kSamples * rng->Uniform(0.4, 0.7));
        const double angle = rng->Uniform(20.0, 35.0) * kPi / 180.0 * (rng->Uniform() < 0.5 ? 1 : -1);
        Wrinkle b = Branch(&parent, k0, angle, rng->Uniform(0.3, 0.6) * (1.0 - k0 / double(kSamples)) * f.length + 0.03,
                           rng->Uniform(0.35, 0.6), rng->Uniform(0.8, 1.3));
        creases.push_back(std::move(b));
      }
      ok = true;
      for (const Wrinkle& w : creases) ok = ok && FitsOnTop(w, clearance) && ClearOf(w, scene->wrinkles, cross ? first_family : 0);
      if (!ok) continue;
      for (Wrinkle& w : creases) {
        Finish(&w);
        scene->wrinkles.push_back(std::move(w));
      }
      if (first_family == 0) {
        first = f;
        first_family = family_id;
      }
      ++placed;
    }
  }
  return placed;
}

}  // namespace internal
}  // namespace ironkit::synth
