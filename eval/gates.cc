#include "eval/gates.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>

#include "core/check.h"

namespace ironkit::eval {

namespace {
const char* const kFields[] = {"mean_jsi",  "mean_precision",         "mean_recall",
                               "mean_f1",   "mean_descriptor_time_s", "mean_total_time_s",
                               "scans",     "scored_scans",           "precision_scans",
                               "recall_scans", "f1_scans",            "expected_scans"};

class Parser {
 public:
  explicit Parser(const std::string& text) : text_(text) {
    for (char c : text)
      if (!std::isspace(static_cast<unsigned char>(c))) s_ += c;
  }

  Gate Parse() {
    Gate g;
    g.text = text_;
    g.lhs = Expr();
    if (Eat(">=")) g.op = ">=";
    else if (Eat("<=")) g.op = "<=";
    else if (Eat(">")) g.op = ">";
    else if (Eat("<")) g.op = "<";
    else Fail("expected one of >= <= > < after the left side");
    g.rhs = Expr();
    if (pos_ != s_.size()) Fail("unexpected '" + s_.substr(pos_) + "'");
    return g;
  }

 private:
  [[noreturn]] void Fail(const std::string& why) const {
    throw Error("invalid gate '" + text_ + "': " + why +
                " (form: DESC.FIELD>=[K*]DESC.FIELD|NUMBER, e.g. wild.mean_jsi>=0.60)");
  }
  bool Eat(const std::string& tok) {
    if (s_.compare(pos_, tok.size(), tok) != 0) return false;
    pos_ += tok.size();
    return true;
  }
  std::vector<GateTerm> Expr() {
    std::vector<GateTerm> terms{Term()};
    while (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) {
      const bool minus = s_[pos_++] == '-';
      GateTerm t = Term();
      if (minus) t.factor = -t.factor;
      terms.push_back(t);
    }
    return terms;
  }
  bool AtNumber() const {
    return pos_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '.');
  }
  GateTerm Term() {
    GateTerm t;
    if (AtNumber()) {
      const char* begin = s_.c_str() + pos_;
      char* end = nullptr;
      t.factor = std::strtod(begin, &end);
      if (end == begin) Fail("bad number at '" + s_.substr(pos_) + "'");
      pos_ += static_cast<std::size_t>(end - begin);
      if (!Eat("*")) return t;
    }
    t.metric = Metric();
    return t;
  }
  std::string Ident() {
    const std::size_t start = pos_;
    while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_'))
      ++pos_;
    if (pos_ == start) Fail("expected a name at '" + s_.substr(pos_) + "'");
    return s_.substr(start, pos_ - start);
  }
  GateMetric Metric() {
    GateMetric m;
    std::string first = Ident();
    if (!Eat(".")) Fail("'" + first + "' must be DESCRIPTOR.FIELD");
    if (first == "ref") {
      m.reference = true;
      first = Ident();
      if (!Eat(".")) Fail("'ref." + first + "' must be ref.DESCRIPTOR.FIELD");
    }
    m.descriptor = first;
    m.field = Ident();
    if (!IsSummaryField(m.field)) Fail("unknown field '" + m.field + "'");
    return m;
  }

  std::string text_, s_;
  std::size_t pos_ = 0;
};

std::string Format(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.4f", v);
  return buf;
}
}  // namespace

std::string GateMetric::Name() const {
  return (reference ? "ref." : "") + descriptor + "." + field;
}

std::vector<GateMetric> Gate::Metrics() const {
  std::vector<GateMetric> out;
  for (const auto* side : {&lhs, &rhs})
    for (const GateTerm& t : *side)
      if (t.metric) out.push_back(*t.metric);
  return out;
}

bool IsSummaryField(const std::string& field) {
  for (const char* f : kFields)
    if (field == f) return true;
  return false;
}

Gate ParseGate(const std::string& text) { return Parser(text).Parse(); }

std::vector<Gate> ParseGates(const std::vector<std::string>& texts) {
  std::vector<Gate> gates;
  for (const std::string& t : texts) gates.push_back(ParseGate(t));
  return gates;
}

std::string GateUsageProblem(const Gate& gate, const std::vector<std::string>& descriptors, bool have_reference) {
  std::string list;
  for (const std::string& d : descriptors) list += (list.empty() ? "" : ", ") + d;
  for (const GateMetric& m : gate.Metrics()) {
    if (m.reference && !have_reference)
      return "gate '" + gate.text + "' uses '" + m.Name() + "' but no --reference was given";
    if (!m.reference && std::find(descriptors.begin(), descriptors.end(), m.descriptor) == descriptors.end())
      return "gate '" + gate.text + "' needs descriptor '" + m.descriptor + "', which is not in --descriptors (" +
             list + ")";
  }
  return "";
}

GateOutcome EvaluateGate(const Gate& gate, const MetricLookup& lookup) {
  GateOutcome out;
  std::string missing;
  auto sum = [&](const std::vector<GateTerm>& terms) -> std::optional<double> {
    double total = 0.0;
    for (const GateTerm& t : terms) {
      if (!t.metric) {
        total += t.factor;
        continue;
      }
      const std::optional<double> v = lookup(*t.metric);
      if (!v) {
        if (missing.empty()) missing = t.metric->Name();
        return std::nullopt;
      }
      total += t.factor * *v;
    }
    return total;
  };
  out.lhs = sum(gate.lhs);
  out.rhs = sum(gate.rhs);
  if (!out.lhs || !out.rhs) {
    out.message = "gate '" + gate.text + "' failed: " + missing + " has no value";
    return out;
  }
  const double a = *out.lhs, b = *out.rhs;
  if (gate.op == ">=") out.passed = a >= b;
  else if (gate.op == "<=") out.passed = a <= b;
  else if (gate.op == ">") out.passed = a > b;
  else out.passed = a < b;
  out.message = "gate '" + gate.text + "' " + (out.passed ? "passed" : "failed") + ": " +
                Format(a) + " " + gate.op + " " + Format(b) + " is " +
                (out.passed ? "true" : "false");
  return out;
}

std::vector<std::string> PartialGateFailures(const std::vector<Gate>& gates, bool floors, std::size_t missing) {
  const std::string why = ": the evaluation is partial (" + std::to_string(missing) +
                          " scan x detector scores missing), so its means cannot pass a gate";
  std::vector<std::string> out;
  for (const Gate& g : gates) out.push_back("gate '" + g.text + "' failed" + why);
  if (floors) out.push_back("floors failed" + why);
  return out;
}

}  // namespace ironkit::eval
