#include <gtest/gtest.h>

#include <map>

#include "core/check.h"
#include "eval/gates.h"

namespace ironkit::eval {
namespace {

MetricLookup Table(std::map<std::string, double> values) {
  return [values](const GateMetric& m) -> std::optional<double> {
    auto it = values.find(m.Name());
    if (it == values.end()) return std::nullopt;
    return it->second;
  };
}

TEST(EvalGates, AbsoluteGate) {
  const Gate g = ParseGate("wild.mean_jsi>=0.60");
  EXPECT_EQ(g.op, ">=");
  ASSERT_EQ(g.Metrics().size(), 1u);
  EXPECT_EQ(g.Metrics()[0].descriptor, "wild");
  EXPECT_EQ(g.Metrics()[0].field, "mean_jsi");
  EXPECT_TRUE(EvaluateGate(g, Table({{"wild.mean_jsi", 0.61}})).passed);
  const GateOutcome fail = EvaluateGate(g, Table({{"wild.mean_jsi", 0.59}}));
  EXPECT_FALSE(fail.passed);
  EXPECT_NE(fail.message.find("wild.mean_jsi>=0.60"), std::string::npos) << fail.message;
  EXPECT_NE(fail.message.find("failed"), std::string::npos);
}

TEST(EvalGates, RelativeGate) {
  const Gate g = ParseGate(" wild.mean_jsi >= 1.25 * rsd.mean_jsi ");
  // 0.5 >= 1.25 * 0.4 = 0.5 holds; 0.49 does not.
  EXPECT_TRUE(EvaluateGate(g, Table({{"wild.mean_jsi", 0.5}, {"rsd.mean_jsi", 0.4}})).passed);
  const GateOutcome o = EvaluateGate(g, Table({{"wild.mean_jsi", 0.49}, {"rsd.mean_jsi", 0.4}}));
  EXPECT_FALSE(o.passed);
  ASSERT_TRUE(o.rhs);
  EXPECT_DOUBLE_EQ(*o.rhs, 0.5);
}

TEST(EvalGates, ReferenceWithMargin) {
  const Gate g = ParseGate("shape_index.mean_jsi>=ref.shape_index.mean_jsi-0.02");
  ASSERT_EQ(g.rhs.size(), 2u);
  EXPECT_TRUE(g.rhs[0].metric && g.rhs[0].metric->reference);
  EXPECT_DOUBLE_EQ(g.rhs[1].factor, -0.02);
  auto values = [](double now) {
    return Table({{"shape_index.mean_jsi", now}, {"ref.shape_index.mean_jsi", 0.30}});
  };
  EXPECT_TRUE(EvaluateGate(g, values(0.285)).passed);
  EXPECT_FALSE(EvaluateGate(g, values(0.279)).passed);
}

TEST(EvalGates, MissingValueFailsWithItsName) {
  const GateOutcome o = EvaluateGate(ParseGate("rsd.mean_jsi>0"), Table({}));
  EXPECT_FALSE(o.passed);
  EXPECT_NE(o.message.find("rsd.mean_jsi has no value"), std::string::npos) << o.message;
}

TEST(EvalGates, OtherOperators) {
  EXPECT_TRUE(EvaluateGate(ParseGate("wild.mean_descriptor_time_s<=2"), Table({{"wild.mean_descriptor_time_s", 2.0}})).passed);
  EXPECT_FALSE(EvaluateGate(ParseGate("wild.mean_descriptor_time_s<2"), Table({{"wild.mean_descriptor_time_s", 2.0}})).passed);
  EXPECT_TRUE(EvaluateGate(ParseGate("wild.scored_scans>9"), Table({{"wild.scored_scans", 10}})).passed);
}

TEST(EvalGates, BadGatesThrowNamingTheGate) {
  for (const char* bad : {"wild.mean_jsi", "wild>=0.6", "wild.jsi>=0.6", "wild.mean_jsi>=",
                          "wild.mean_jsi>=0.6x", "ref.mean_jsi>=0.1"}) {
    try {
      ParseGate(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace ironkit::eval
