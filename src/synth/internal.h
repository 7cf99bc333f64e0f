// Private helpers of ironkit_synth (not installed, not for other modules).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "synth/scene.h"

namespace ironkit::synth::internal {

// Portable, explicitly seeded RNG (SplitMix64): the same stream on every standard library,
// unlike std::uniform_real_distribution / std::normal_distribution.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  int Int(int lo, int hi) { return lo + static_cast<int>(Uniform() * (hi - lo + 1)); }  // [lo, hi]
  double Normal() {  // Box-Muller, one value per call
    double u1 = Uniform(), u2 = Uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

// Mixes several values into one seed.
inline std::uint64_t MixSeed(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0) {
  Rng r(a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull) ^ (c * 0xD1B54A32D192ED03ull));
  r.Next();
  return r.Next();
}

// Nearest point of the board top's outline to p (board xy). Returns the signed distance
// (negative inside); *q = nearest outline point, *n = unit outward normal direction at q as
// seen from p (p = q + distance * n for points outside).
double NearestOutlinePoint(const Board& board, const Vec2d& p, Vec2d* q, Vec2d* n);

// Nearest point of a polyline to p: distance, arc length there, segment index and the
// parameter t in [0, 1] along that segment (s, segment, t may be null).
void PolylineNearest(const std::vector<Vec2d>& line, const Vec2d& p, double* dist, double* s,
                     std::size_t* segment, double* t);

// Garment structure (structure.cc): the parts of a garment of `type` whose outline has half
// sizes a (along u) and b (across v) in its layout frame; `sleeves` = a shirt's sleeves stick
// out (else they are folded over the body). Sets *style ("polo", "shirt", ...).
std::vector<GarmentPart> MakeGarmentStructure(GarmentType type, double a, double b, bool sleeves,
                                              Rng* rng, std::string* style);
// Adds the relief of scene->structure (layers of scene->layer_thickness, seams, buttons) to
// garment.flat over the garment's mask and fills garment.structure / structure_kind.
void ApplyStructure(Scene* scene);

// Compression crease families (creases.cc). A family is what a sheet pushed together along one
// direction buckles into: n roughly parallel creases, each shortening the cloth by delta(s)
// along its length, tapered to zero at both tips.
struct CreasePlan {
  int families = 0;        // compression families to add
  bool crossing = false;   // the second family crosses the first (turned 45-90 deg)
  bool branching = false;  // the strongest crease of each family forks near one end
};
// Appends the families' creases to scene->wrinkles (kind "compression" / "branch"), every crest
// at least its half width + 6 mm inside the garment's top (clearance(p): distance of board xy p
// to the top mask's edge, m); centres are drawn from `candidates` (board xy). Returns the number
// of families placed.
int AddCompressionCreases(const CreasePlan& plan, const std::vector<Vec2d>& candidates,
                          const std::function<double(const Vec2d&)>& clearance, Rng* rng,
                          Scene* scene);

// Adds the household preset's room, furniture, objects, patterns, sensor pose and export plan
// to a base scene made by MakeScene (household.cc).
void MakeHouseholdExtras(Scene* scene, Rng* rng);

// Lambert shading of a base colour under the scene's fixed light (board frame).
Rgb Shade(const Rgb& base, const Vec3d& normal_board, double jitter);

}  // namespace ironkit::synth::internal
