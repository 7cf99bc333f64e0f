// Writes a perception result as the files of `ironkit perceive -o OUTDIR`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/scan.h"
#include "eval/dataset.h"
#include "perception/perception_options.h"
#include "perception/perception_result.h"

namespace ironkit::cli {

// result.json, garment.ply, <detector>.tif (wild.tif for WiLD), normalized.tif, mask.png,
// inner_mask.png, wrinkles.png, skeleton.png, path.csv. The keys of `extra` (an object) are
// added to result.json (e.g. "frame": how a depth frame was read); images = false (perceive
// --no-images) writes result.json, garment.ply and path.csv only. @throws FileError.
void WritePerceptionOutputs(const std::string& outdir, const Scan& scan, const PerceptionResult& result,
                            const PerceptionOptions& options, const nlohmann::json& extra, bool images);

// Loads PerceptionOptions from --config / --set / --robot-from-scan flags (shared by the
// subcommands that run the perception). @throws Error / FileError.
PerceptionOptions LoadPerceptionOptions(const std::string& detector, const std::string& config_file,
                                        const std::vector<std::string>& settings,
                                        const std::string& robot_from_scan_file, const std::string& up,
                                        int threads);

// --preset NAME (perceive) / --perception-preset NAME (iron), shared: the preset's detector,
// and its assignments ahead of the user's --set ones (which so apply on top). A no-op for "".
// detector_given: --detector was on the command line (it must then be the preset's).
// Returns false after one usage line on stderr ("ironkit CMD: OPTION NAME is unknown (known:
// paper)" or "... runs --detector wild only"): the command then exits 2.
bool ApplyPerceptionPreset(const std::string& command, const std::string& option, const std::string& preset,
                           bool detector_given, std::string* detector, std::vector<std::string>* settings);

// "x,y,z" as three finite numbers, nothing else (no fourth value, no trailing junk).
// @throws Error naming `flag` and the text.
Eigen::Vector3d ParseVector3(const std::string& text, const std::string& flag);
// The whole of `text` as one finite number (strtod syntax); false otherwise.
bool ParseFiniteNumber(const std::string& text, double* out);

// Help text of --up, shared by the subcommands that perceive a scan (see UpComesFromDataset).
inline constexpr const char* kUpOptionHelp =
    "up axis of the scan frame, e.g. 0,-1,0 or -y, or auto (from the scan's largest plane); default: the "
    "up axis of a dataset.json beside the scan, else auto";

// True when nothing on the command line decides the up axis (no --up, no config file, no
// --set plane.up / plane.estimate_up): it then comes from the scan's dataset.json, else "auto"
// (estimated from the scan's largest plane). A scan that sees more than the board (floor,
// walls) needs the right up to choose the board over the floor.
bool UpComesFromDataset(const std::string& up, const std::string& config_file,
                        const std::vector<std::string>& settings);
// The --up argument a scan's dataset.json gives (logged), or "auto" when it records none.
// `scan` is the scan's entry of eval::ReadDataset(scan path).
std::string UpArgumentFrom(const eval::DatasetScan& scan, const std::string& command);

}  // namespace ironkit::cli
