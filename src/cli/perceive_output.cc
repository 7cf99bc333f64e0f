#include "cli/perceive_output.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "core/check.h"
#include "core/log.h"
#include "eval/dataset.h"
#include "io/image_io.h"
#include "io/scan_io.h"
#include "perception/detectors.h"
#include "perception/options_json.h"
#include "perception/presets.h"
#include "perception/result_json.h"

namespace ironkit::cli {

namespace fs = std::filesystem;

void WritePerceptionOutputs(const std::string& outdir, const Scan& scan, const PerceptionResult& r,
                            const PerceptionOptions& options, const nlohmann::json& extra, bool images) {
  std::error_code ec;
  fs::create_directories(outdir, ec);
  if (ec) throw FileError(outdir, "cannot create output directory: " + ec.message());
  const auto path = [&](const char* name) { return (fs::path(outdir) / name).string(); };
  {
    std::ofstream out(path("result.json"));
    if (!out) throw FileError(path("result.json"), "cannot open for writing");
    nlohmann::json j = ToJson(r, scan, options);
    if (extra.is_object()) j.update(extra);
    out << j.dump(2) << "\n";
  }
  if (!r.garment.empty()) {
    PlyMesh mesh;
    const Eigen::Isometry3f scan_from_board = r.grid.board_from_scan.inverse().cast<float>();
    PlyProperty index{"index", PlyProperty::Type::kInt, {}};
    PlyProperty value{r.detector, PlyProperty::Type::kFloat, {}};
    PlyProperty wrinkle{"wrinkle", PlyProperty::Type::kUChar, {}};
    for (std::size_t i = 0; i < r.garment.size(); ++i) {
      const std::uint32_t p = r.garment[i];
      mesh.points.push_back(scan_from_board * r.garment_board[i]);
      if (scan.has_colors()) mesh.colors.push_back(scan.colors[p]);
      index.values.push_back(scan.input_index[p]);
      value.values.push_back(i < r.descriptor.size() ? r.descriptor[i] : std::nan(""));
      wrinkle.values.push_back(i < r.garment_wrinkle.size() ? r.garment_wrinkle[i] : 0);
    }
    mesh.properties = {index, value, wrinkle};
    WritePly(path("garment.ply"), mesh);
  }
  const std::string value_image = r.detector + ".tif";
  const auto write_image = [&](const std::string& name, const cv::Mat& image) {
    if (images && !image.empty()) WriteImage(path(name.c_str()), image);
  };
  write_image(value_image, r.descriptor_image);
  write_image("normalized.tif", r.normalized_image);
  write_image("mask.png", r.mask);
  write_image("inner_mask.png", r.inner_mask);
  write_image("wrinkles.png", r.wrinkle_region);
  write_image("skeleton.png", r.skeleton);
  // Written when they were computed (height detector, relief gate, fold test): the evidence
  // behind a detection, for looking at a failure without a debugger.
  write_image("relief.tif", r.relief_image);
  write_image("fold_crests.png", r.fold_crests);
  std::ofstream csv(path("path.csv"));
  if (!csv) throw FileError(path("path.csv"), "cannot open for writing");
  csv << "index,col,row,board_x,board_y,board_z,scan_x,scan_y,scan_z";
  if (r.has_robot_frame) csv << ",robot_x,robot_y,robot_z";
  csv << "\n";
  csv.precision(9);
  for (std::size_t i = 0; i < r.path_pixels.size(); ++i) {
    csv << i << ',' << r.path_pixels[i].x() << ',' << r.path_pixels[i].y() << ',' << r.path_board[i].x() << ','
        << r.path_board[i].y() << ',' << r.path_board[i].z() << ',' << r.path_scan[i].x() << ','
        << r.path_scan[i].y() << ',' << r.path_scan[i].z();
    if (r.has_robot_frame)
      csv << ',' << r.path_robot[i].x() << ',' << r.path_robot[i].y() << ',' << r.path_robot[i].z();
    csv << "\n";
  }
}

namespace {

nlohmann::json ReadJsonFile(const std::string& file) {
  std::error_code ec;
  if (fs::is_directory(file, ec)) throw FileError(file, "is a directory, not a JSON file");
  std::ifstream in(file);
  if (!in) throw FileError(file, "cannot open (missing or unreadable)");
  nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw FileError(file, "malformed JSON");
  return j;
}

}  // namespace

Eigen::Vector3d ParseVector3(const std::string& text, const std::string& flag) {
  Eigen::Vector3d v;
  int n = 0;
  std::size_t start = 0;
  bool ok = true;
  while (ok) {
    const std::size_t comma = text.find(',', start);
    const std::string tok = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    double x = 0;
    ok = n < 3 && ParseFiniteNumber(tok, &x);
    if (ok) v[n++] = x;
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (!ok || n != 3)
    throw Error(flag + " '" + text + "' is invalid: expected three finite comma-separated numbers, e.g. 0,-1,0");
  return v;
}

bool ParseFiniteNumber(const std::string& text, double* out) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) return false;
  char* stop = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &stop);
  if (stop == text.c_str() || *stop != '\0' || errno == ERANGE || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool ApplyPerceptionPreset(const std::string& command, const std::string& option, const std::string& preset,
                           bool detector_given, std::string* detector, std::vector<std::string>* settings) {
  if (preset.empty()) return true;
  if (preset != "paper" || (detector_given && *detector != PresetDetector(preset))) {
    std::fprintf(stderr, "ironkit %s: %s %s%s\n", command.c_str(), option.c_str(), preset.c_str(),
                 preset != "paper" ? " is unknown (known: paper)" : " runs --detector wild only");
    return false;
  }
  *detector = PresetDetector(preset);
  std::vector<std::string> with_preset = PresetAssignments(preset);
  with_preset.insert(with_preset.end(), settings->begin(), settings->end());
  *settings = std::move(with_preset);
  return true;
}

PerceptionOptions LoadPerceptionOptions(const std::string& detector, const std::string& config_file,
                                        const std::vector<std::string>& settings,
                                        const std::string& robot_from_scan_file, const std::string& up,
                                        int threads) {
  PerceptionOptions options = DefaultOptionsFor(detector.empty() ? kCommandLineDefaultDetector : detector);
  if (!config_file.empty()) {
    const nlohmann::json j = ReadJsonFile(config_file);
    try {
      // A config may name a detector: start from that detector's defaults.
      if (detector.empty() && j.is_object() && j.contains("detector") && j["detector"].is_string())
        options = DefaultOptionsFor(j["detector"].get<std::string>());
      options = FromJson(j.is_object() && j.contains("options") ? j["options"] : j, options);
      options.Check();  // a bad value in the file is the file's error
    } catch (const Error& e) {
      throw FileError(config_file, e.what());
    }
  }
  const auto axis = [](std::string a) -> std::optional<Eigen::Vector3d> {
    // "+z", "-y", "x": the same axis names dataset.json accepts.
    double sign = 1.0;
    if (!a.empty() && (a[0] == '+' || a[0] == '-')) {
      sign = a[0] == '-' ? -1.0 : 1.0;
      a = a.substr(1);
    }
    if (a == "x" || a == "X") return sign * Eigen::Vector3d::UnitX();
    if (a == "y" || a == "Y") return sign * Eigen::Vector3d::UnitY();
    if (a == "z" || a == "Z") return sign * Eigen::Vector3d::UnitZ();
    return std::nullopt;
  };
  if (up == "auto") {
    options.plane.estimate_up = true;
  } else if (const std::optional<Eigen::Vector3d> named = axis(up)) {
    options.plane.up = *named;
    options.plane.estimate_up = false;
  } else if (!up.empty()) {
    const Eigen::Vector3d v = ParseVector3(up, "--up");
    options.plane.up = v;
    options.plane.estimate_up = false;
  }
  for (const std::string& s : settings) options = ApplySetting(s, options);
  if (!robot_from_scan_file.empty()) {
    std::error_code ec;
    if (fs::is_directory(robot_from_scan_file, ec)) throw FileError(robot_from_scan_file, "is a directory, not a transform file");
    std::ifstream in(robot_from_scan_file);
    if (!in) throw FileError(robot_from_scan_file, "cannot open (missing or unreadable)");
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) {  // plain text: 16 numbers
      std::stringstream ns(text);
      j = nlohmann::json::array();
      double x;
      while (ns >> x) j.push_back(x);
      if (!ns.eof()) throw FileError(robot_from_scan_file, "expected a JSON 4x4 array or 16 numbers");
    }
    try {
      options.robot_from_scan = IsometryFromJson(j);
    } catch (const std::exception& e) {
      throw FileError(robot_from_scan_file, e.what());
    }
  }
  if (threads > 0) options.threads = threads;
  options.Check();
  const std::string warning = ThresholdsWarning(*FindDetector(options.detector), options.region);
  if (!warning.empty()) log::Warning(warning);
  return options;
}

bool UpComesFromDataset(const std::string& up, const std::string& config_file,
                        const std::vector<std::string>& settings) {
  return up.empty() && config_file.empty() &&
         std::none_of(settings.begin(), settings.end(), [](const std::string& s) {
           return s.rfind("plane.up", 0) == 0 || s.rfind("plane.estimate_up", 0) == 0;
         });
}

std::string UpArgumentFrom(const eval::DatasetScan& scan, const std::string& command) {
  if (!scan.up) return "auto";
  std::ostringstream text;
  text << scan.up->x() << "," << scan.up->y() << "," << scan.up->z();
  log::Info("[" + command + "] up axis " + text.str() + " from the dataset.json beside " + scan.path);
  return text.str();
}

}  // namespace ironkit::cli
