#include "control/arm_log.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/check.h"

namespace ironkit::control {

using nlohmann::json;

namespace {

template <int N>
json Array(const Eigen::Matrix<double, N, 1>& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

template <int N>
Eigen::Matrix<double, N, 1> Vector(const json& j, const char* field) {
  IRONKIT_CHECK(j.is_array() && static_cast<int>(j.size()) == N, "field '", field, "' must be an array of ",
                N, " numbers");
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    IRONKIT_CHECK(j[i].is_number(), "field '", field, "' element ", i, " is not a number");
    v(i) = j[i].get<double>();
  }
  return v;
}

const json& Field(const json& j, const char* name) {
  IRONKIT_CHECK(j.is_object() && j.contains(name), "missing field '", name, "'");
  return j.at(name);
}

double Number(const json& j, const char* name) {
  const json& v = Field(j, name);
  IRONKIT_CHECK(v.is_number(), "field '", name, "' is not a number");
  return v.get<double>();
}

// A whole number written as one (5, not 5.0 or 5.5), within [0, 2^31).
long long Integer(const json& j, const char* name) {
  const json& v = Field(j, name);
  IRONKIT_CHECK(v.is_number_integer(), "field '", name, "' = ", v.dump(), " is not a whole number");
  const long long x = v.is_number_unsigned() ? static_cast<long long>(std::min<std::uint64_t>(v.get<std::uint64_t>(), 1ULL << 62))
                                             : v.get<long long>();
  IRONKIT_CHECK(x >= 0 && x < (1LL << 31), "field '", name, "' = ", x, " is out of range [0, 2^31)");
  return x;
}

// Reads `name` into *out when present (options files may omit fields: defaults stay).
template <typename T>
void Optional(const json& j, const char* name, T* out) {
  if (!j.contains(name)) return;
  const json& v = j.at(name);
  if constexpr (std::is_same_v<T, bool>) {
    IRONKIT_CHECK(v.is_boolean(), "field '", name, "' is not a boolean");
  } else if constexpr (std::is_arithmetic_v<T>) {
    IRONKIT_CHECK(v.is_number(), "field '", name, "' is not a number");
  }
  *out = v.get<T>();
}

json ForceJson(const ForceStats& f) {
  return {{"samples", f.samples}, {"mean", f.mean}, {"rms", f.rms}, {"max_abs", f.max_abs},
          {"mean_abs", f.mean_abs}};
}

// The plain numeric fields of each options struct, named once for writing and for reading
// (files may omit fields: defaults stay). Vectors, enums and lists are handled beside.
template <class F>
void ArmModelNumbers(ArmModelOptions& o, F&& f) {
  f("axial_trunk_deg", o.axial_trunk_deg);
  f("frontal_trunk_deg", o.frontal_trunk_deg);
  f("max_joint_velocity", o.max_joint_velocity);
  f("joint_limit_margin_deg", o.joint_limit_margin_deg);
  f("ik_eps", o.ik_eps);
  f("ik_max_iterations", o.ik_max_iterations);
  f("ik_position_tolerance", o.ik_position_tolerance);
  f("ik_orientation_tolerance", o.ik_orientation_tolerance);
  f("pinv_eps", o.pinv_eps);
}

template <class F>
void ControllerNumbers(ControllerOptions& o, F&& f) {
  f("approach_joint_speed", o.approach_joint_speed);
  f("approach_height", o.approach_height);
  f("tool_yaw_deg", o.tool_yaw_deg);
  f("tare_time", o.tare_time);
  f("descent_speed", o.descent_speed);
  f("tangential_speed", o.tangential_speed);
  f("force_gain", o.force_gain);
  f("max_vertical_speed", o.max_vertical_speed);
  f("orientation_gain", o.orientation_gain);
  f("waypoint_tolerance", o.waypoint_tolerance);
  f("waypoint_time_factor", o.waypoint_time_factor);
  f("waypoint_time_margin", o.waypoint_time_margin);
  f("approach_timeout", o.approach_timeout);
  f("ascent_speed", o.ascent_speed);
  f("ascent_distance", o.ascent_distance);
  f("max_descent", o.max_descent);
  f("force_limit", o.force_limit);
  f("sensor_timeout", o.sensor_timeout);
  f("settle_time", o.settle_time);
}

}  // namespace

json ToJson(const ArmModelOptions& options) {
  ArmModelOptions o = options;
  json j = {{"tcp_offset", Array<3>(o.tcp_offset)}};
  ArmModelNumbers(o, [&](const char* name, const auto& v) { j[name] = v; });
  return j;
}

ArmModelOptions ArmModelOptionsFromJson(const json& j) {
  IRONKIT_CHECK(j.is_object(), "arm_model options must be an object");
  ArmModelOptions o;
  ArmModelNumbers(o, [&](const char* name, auto& v) { Optional(j, name, &v); });
  if (j.contains("tcp_offset")) o.tcp_offset = Vector<3>(j.at("tcp_offset"), "tcp_offset");
  o.Check();
  return o;
}

json ToJson(const ControllerOptions& options) {
  ControllerOptions o = options;
  json approach = json::array();
  for (const JointVector& w : o.approach_deg) approach.push_back(Array<6>(w));
  json j = {{"strategy", ToString(o.strategy)},
            {"approach_deg", approach},
            {"ironing_seed_deg", Array<6>(o.ironing_seed_deg)},
            {"contact_threshold", Array<6>(o.contact_threshold)},
            {"contact_rule", o.contact_rule == ControllerOptions::ContactRule::kAny ? "any" : "all"}};
  ControllerNumbers(o, [&](const char* name, const auto& v) { j[name] = v; });
  return j;
}

ControllerOptions ControllerOptionsFromJson(const json& j) {
  IRONKIT_CHECK(j.is_object(), "controller options must be an object");
  ControllerOptions o;
  if (j.contains("strategy")) o.strategy = StrategyFromString(Field(j, "strategy").get<std::string>());
  if (j.contains("approach_deg")) {
    const json& a = j.at("approach_deg");
    IRONKIT_CHECK(a.is_array(), "field 'approach_deg' must be an array of 6-vectors");
    o.approach_deg.clear();
    for (const json& w : a) o.approach_deg.push_back(Vector<6>(w, "approach_deg"));
  }
  if (j.contains("ironing_seed_deg"))
    o.ironing_seed_deg = Vector<6>(j.at("ironing_seed_deg"), "ironing_seed_deg");
  if (j.contains("contact_threshold"))
    o.contact_threshold = Vector<6>(j.at("contact_threshold"), "contact_threshold");
  if (j.contains("contact_rule")) {
    const std::string rule = j.at("contact_rule").get<std::string>();
    IRONKIT_CHECK(rule == "any" || rule == "all", "field 'contact_rule' = '", rule,
                  "' must be any or all");
    o.contact_rule = rule == "any" ? ControllerOptions::ContactRule::kAny
                                   : ControllerOptions::ContactRule::kAll;
  }
  ControllerNumbers(o, [&](const char* name, auto& v) { Optional(j, name, &v); });
  o.Check();
  return o;
}

json ToJson(const IroningResult& r) {
  json visited = r.visited;
  json phases = json::array();
  for (const auto& [name, t] : r.phase_start) phases.push_back({{"phase", name}, {"t", t}});
  return {{"completed", r.completed},
          {"abort_reason", r.abort_reason == AbortReason::kNone ? json(nullptr)
                                                                 : json(ToString(r.abort_reason))},
          {"abort_detail", r.abort_detail},
          {"steps", r.steps},
          {"sim_time_s", r.sim_time},
          {"contact_time_s", r.contact_time},
          {"follow_time_s", r.follow_time},
          {"waypoints_visited", r.visited.size()},
          {"force_error_iu", ForceJson(r.force)},
          {"force_error_steady_iu", ForceJson(r.force_steady)},
          {"phases", phases}};
}

std::string ArmLogRunHeader(const ArmLogRun& run) {
  json path = json::array();
  for (const Eigen::Vector3d& w : run.path_robot) path.push_back(Array<3>(w));
  const json j = {{"type", "run"},
                  {"version", kArmLogVersion},
                  {"run", run.run},
                  {"iteration", run.iteration},
                  {"control_period", run.control_period},
                  {"arm_model", ToJson(run.arm_model)},
                  {"controller", ToJson(run.controller)},
                  {"path_robot", path}};
  return j.dump();
}

std::string ArmLogStepLine(int run, const StepRecord& s) {
  const json j = {
      {"type", "step"},
      {"run", run},
      {"step", s.step},
      {"t", s.reading.time},
      {"phase", ToString(s.phase)},
      {"q", Array<6>(s.reading.q)},
      {"wrench", s.reading.has_wrench ? Array<6>(s.reading.wrench) : json(nullptr)},
      {"command", {{"mode", ToString(s.command.mode)}, {"value", Array<6>(s.command.value)}}}};
  return j.dump();
}

std::string ArmLogFooter(std::size_t runs, std::size_t steps) {
  return json{{"type", "end"}, {"runs", runs}, {"steps", steps}}.dump();
}

void WriteArmLog(const std::string& path, const ArmLog& log) {
  std::ofstream out(path);
  if (!out) throw FileError(path, "cannot open for writing");
  std::size_t steps = 0;
  for (const ArmLogRun& run : log.runs) {
    out << ArmLogRunHeader(run) << '\n';
    for (const StepRecord& s : run.steps) out << ArmLogStepLine(run.run, s) << '\n';
    steps += run.steps.size();
  }
  out << ArmLogFooter(log.runs.size(), steps) << '\n';
  out.flush();
  if (!out) throw FileError(path, "write failed");
}

ArmLog ReadArmLog(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a directory, not an arm log");
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open (missing or unreadable)");
  ArmLog log;
  std::string line;
  int line_no = 0;
  int version = 0;
  bool ended = false;
  std::size_t total_steps = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      IRONKIT_CHECK(!ended, "data after the end line");
      const json j = json::parse(line);
      const json& type_field = Field(j, "type");
      IRONKIT_CHECK(type_field.is_string(), "field 'type' is not a string");
      const std::string type = type_field.get<std::string>();
      if (type == "run") {
        const long long v = Integer(j, "version");
        IRONKIT_CHECK(v == 1 || v == kArmLogVersion, "unsupported log version ", v, " (this build reads 1 and ",
                      kArmLogVersion, ")");
        IRONKIT_CHECK(version == 0 || v == version, "run of log version ", v, " after runs of version ", version);
        version = static_cast<int>(v);
        ArmLogRun run;
        run.run = static_cast<int>(Integer(j, "run"));
        run.iteration = static_cast<int>(Integer(j, "iteration"));
        run.control_period = Number(j, "control_period");
        IRONKIT_CHECK(run.control_period > 0, "control_period must be > 0");
        run.arm_model = ArmModelOptionsFromJson(Field(j, "arm_model"));
        run.controller = ControllerOptionsFromJson(Field(j, "controller"));
        // Version 1 had K_f per control step; it is per second since version 2.
        if (v == 1) run.controller.force_gain /= run.control_period;
        const json& p = Field(j, "path_robot");
        IRONKIT_CHECK(p.is_array(), "field 'path_robot' must be an array");
        for (const json& w : p) run.path_robot.push_back(Vector<3>(w, "path_robot"));
        log.runs.push_back(std::move(run));
      } else if (type == "step") {
        IRONKIT_CHECK(!log.runs.empty(), "a step line before any run line");
        ArmLogRun& run = log.runs.back();
        IRONKIT_CHECK(Integer(j, "run") == run.run, "step of run ", Integer(j, "run"), " inside run ", run.run);
        StepRecord s;
        s.step = static_cast<int>(Integer(j, "step"));
        IRONKIT_CHECK(s.step == static_cast<int>(run.steps.size()), "step ", s.step,
                      " out of order (expected ", run.steps.size(), ")");
        s.reading.time = Number(j, "t");
        s.reading.q = Vector<6>(Field(j, "q"), "q");
        const json& w = Field(j, "wrench");
        s.reading.has_wrench = !w.is_null();
        if (s.reading.has_wrench) s.reading.wrench = Vector<6>(w, "wrench");
        const json& c = Field(j, "command");
        s.command.mode = CommandModeFromString(Field(c, "mode").get<std::string>());
        s.command.value = Vector<6>(Field(c, "value"), "command.value");
        run.steps.push_back(s);
        ++total_steps;
      } else if (type == "end") {
        IRONKIT_CHECK(Integer(j, "runs") == static_cast<long long>(log.runs.size()) &&
                          Integer(j, "steps") == static_cast<long long>(total_steps),
                      "the end line counts ", Integer(j, "runs"), " runs and ", Integer(j, "steps"), " steps, the log has ",
                      log.runs.size(), " runs and ", total_steps, " steps (runs or steps removed?)");
        ended = true;
      } else {
        throw Error("unknown line type '" + type + "'");
      }
    } catch (const json::exception& e) {
      throw FileError(path + ":" + std::to_string(line_no), std::string("malformed JSON: ") + e.what());
    } catch (const Error& e) {
      throw FileError(path + ":" + std::to_string(line_no), e.what());
    }
  }
  if (log.runs.empty()) throw FileError(path, "no run in the log (empty file?)");
  // Version 1 logs (before the end line) stay readable; a shortened one cannot be told apart.
  if (version >= 2 && !ended)
    throw FileError(path, "truncated: no end line after " + std::to_string(log.runs.size()) + " runs and " +
                              std::to_string(total_steps) + " steps");
  return log;
}

}  // namespace ironkit::control
