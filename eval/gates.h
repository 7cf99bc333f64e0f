// Accuracy gates for `ironkit eval --require GATE` (exit 3 when one fails).
//
// Grammar (spaces ignored):
//   gate   := expr OP expr            OP: >=  <=  >  <
//   expr   := term { (+|-) term }
//   term   := NUMBER | [NUMBER *] metric
//   metric := [ref.] DESCRIPTOR . FIELD
// FIELD is a summary field: mean_jsi, mean_precision, mean_recall, mean_f1,
// mean_descriptor_time_s, mean_total_time_s, scans, scored_scans. "ref." reads the summary of
// a reference results.json (--reference), e.g. wild.mean_jsi>=ref.wild.mean_jsi-0.02.
// Examples: wild.mean_jsi>=0.60   wild.mean_jsi>=1.25*rsd.mean_jsi
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ironkit::eval {

struct GateMetric {
  bool reference = false;  // "ref." prefix
  std::string descriptor;
  std::string field;
  std::string Name() const;
};

struct GateTerm {
  double factor = 1.0;
  std::optional<GateMetric> metric;  // none: the term is the constant `factor`
};

struct Gate {
  std::string text;  // as given
  std::vector<GateTerm> lhs, rhs;  // sums of terms
  std::string op;  // ">=", "<=", ">", "<"
  std::vector<GateMetric> Metrics() const;
};

// @throws Error naming the gate and what is wrong with it.
Gate ParseGate(const std::string& text);

// ParseGate of each. @throws Error naming the first bad gate.
std::vector<Gate> ParseGates(const std::vector<std::string>& texts);
// What makes a parsed gate unusable in a run of `descriptors` ("" = nothing): a "ref." term
// without a reference results.json, or a descriptor the run does not evaluate.
std::string GateUsageProblem(const Gate& gate, const std::vector<std::string>& descriptors, bool have_reference);

// Looks a metric up; none when missing or null (no scored scans).
using MetricLookup = std::function<std::optional<double>(const GateMetric&)>;

struct GateOutcome {
  bool passed = false;
  std::optional<double> lhs, rhs;
  std::string message;  // "gate 'wild.mean_jsi>=0.60' failed: 0.4123 >= 0.6000 is false"
};

GateOutcome EvaluateGate(const Gate& gate, const MetricLookup& lookup);

bool IsSummaryField(const std::string& field);

// Issue 23 item 3: an evaluation with scans not scored (MissingScores, `missing` of them) has
// partial means, and every gate fails on it: one failure line per --require gate and one for
// the floors when there are floors.
std::vector<std::string> PartialGateFailures(const std::vector<Gate>& gates, bool floors, std::size_t missing);

}  // namespace ironkit::eval
