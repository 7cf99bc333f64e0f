// `import ironkit`: the perception of ironkit for Python scripts (pybind11 + numpy).
//   read_scan(path) -> dict of numpy arrays
//   perceive(path_or_points, colors=None, options=None, detector=None, up=None,
//            robot_from_scan=None, threads=0) -> dict (the same run as `ironkit perceive`)
//   normals(points, radius=0.02, threads=0), wild(points, normals, radius=0.03, threads=0)
//   jsi(labels, detection) -> dict (paper eq. 9)
//   fuse(sequence, output=None, poses=None, intrinsics=None, voxel=..., ...) -> dict
//            (the same run as `ironkit fuse`)
// Errors raise ironkit.Error / ironkit.FileError with the CLI's one-line messages. Long calls
// release the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/perceive_output.h"
#include "cli/scan_input.h"
#include "core/check.h"
#include "eval/dataset.h"
#include "eval/metrics.h"
#include "fusion/fuse.h"
#include "io/scan_io.h"
#include "perception/detectors.h"
#include "perception/normals.h"
#include "perception/options_json.h"
#include "perception/pipeline.h"
#include "perception/result_json.h"
#include "perception/wild.h"

namespace py = pybind11;

namespace {

using namespace ironkit;

template <typename T>
py::array_t<T> Array1(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
  return a;
}

template <typename Out, typename Vec>
py::array_t<Out> ArrayN3(const std::vector<Vec>& v, int cols = 3) {
  py::array_t<Out> a({static_cast<py::ssize_t>(v.size()), static_cast<py::ssize_t>(cols)});
  auto m = a.template mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < cols; ++k) m(i, k) = static_cast<Out>(v[i][k]);
  return a;
}

py::object Image(const cv::Mat& image) {
  if (image.empty()) return py::none();
  const cv::Mat m = image.isContinuous() ? image : image.clone();
  const std::vector<py::ssize_t> shape = m.channels() == 1
                                             ? std::vector<py::ssize_t>{m.rows, m.cols}
                                             : std::vector<py::ssize_t>{m.rows, m.cols, m.channels()};
  switch (m.depth()) {
    case CV_8U: {
      py::array_t<std::uint8_t> a(shape);
      std::memcpy(a.mutable_data(), m.data, m.total() * m.elemSize());
      return std::move(a);
    }
    case CV_32F: {
      py::array_t<float> a(shape);
      std::memcpy(a.mutable_data(), m.data, m.total() * m.elemSize());
      return std::move(a);
    }
    default: throw Error("internal: image depth " + std::to_string(m.depth()) + " has no numpy mapping");
  }
}

py::object FromJson(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

std::vector<Vec3f> PointsFrom(const py::array_t<float, py::array::c_style | py::array::forcecast>& a,
                              const char* what) {
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw Error(std::string(what) + " must be an N x 3 array, got " + std::to_string(a.ndim()) + " dimensions" +
                (a.ndim() == 2 ? " of width " + std::to_string(a.shape(1)) : std::string()));
  std::vector<Vec3f> points(static_cast<std::size_t>(a.shape(0)));
  if (!points.empty()) std::memcpy(points.data()->data(), a.data(), points.size() * 3 * sizeof(float));
  return points;
}

std::vector<Rgb> ColorsFrom(const py::object& colors, std::size_t n) {
  std::vector<Rgb> out;
  if (colors.is_none()) return out;
  const auto a = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(colors);
  if (!a || a.ndim() != 2 || a.shape(1) != 3 || static_cast<std::size_t>(a.shape(0)) != n)
    throw Error("colors must be an N x 3 uint8 array with one row per point (" + std::to_string(n) + ")");
  out.resize(n);
  if (n) std::memcpy(out.data()->data(), a.data(), n * 3);
  return out;
}

py::dict ScanDict(const Scan& s) {
  py::dict d;
  d["source"] = s.source;
  d["points"] = ArrayN3<float>(s.points);
  d["colors"] = s.has_colors() ? py::object(ArrayN3<std::uint8_t>(s.colors)) : py::none();
  d["normals"] = s.normals.empty() ? py::object(py::none()) : py::object(ArrayN3<float>(s.normals));
  d["input_index"] = Array1(s.input_index);
  d["input_vertex_count"] = s.input_vertex_count;
  d["dropped_nonfinite"] = s.dropped_nonfinite;
  py::dict props;
  for (const auto& [name, values] : s.vertex_properties) props[py::str(name)] = Array1(values);
  d["properties"] = props;
  d["faces"] = ArrayN3<std::uint32_t>(s.faces);
  return d;
}

py::dict ResultDict(const Scan& scan, const PerceptionResult& r, const PerceptionOptions& options,
                    const nlohmann::json& extra) {
  py::dict d;
  d["status"] = std::string(ToString(r.status));
  d["message"] = r.message;
  d["detector"] = r.detector;
  d["up_scan"] = py::make_tuple(r.up_scan.x(), r.up_scan.y(), r.up_scan.z());
  d["plane_scan"] = py::make_tuple(r.plane_scan[0], r.plane_scan[1], r.plane_scan[2], r.plane_scan[3]);
  d["plane_inliers"] = Array1(r.plane_inliers);
  d["colour_separation"] = r.colour_separation;
  d["colour_distance"] = r.colour_distance;
  d["garment"] = Array1(r.garment);  // indices into the scan's points
  std::vector<std::uint32_t> garment_input(r.garment.size());
  for (std::size_t i = 0; i < r.garment.size(); ++i) garment_input[i] = scan.input_index[r.garment[i]];
  d["garment_input_index"] = Array1(garment_input);  // vertex indices of the file (garment.ply "index")
  d["garment_board"] = ArrayN3<float>(r.garment_board);
  d["garment_normals"] = ArrayN3<float>(r.garment_normals);
  d["descriptor"] = Array1(r.descriptor);
  d["garment_wrinkle"] = Array1(r.garment_wrinkle);
  d["wrinkle_input_mask"] = Array1(eval::DetectedInputMask(scan, r));  // per input vertex, for jsi()
  d["wrinkleness"] = r.wrinkleness;
  d["wrinkle_pixels"] = r.wrinkle_pixels;
  py::dict images;
  images[py::str(r.detector)] = Image(r.descriptor_image);
  images["normalized"] = Image(r.normalized_image);
  images["mask"] = Image(r.mask);
  images["inner_mask"] = Image(r.inner_mask);
  images["wrinkles"] = Image(r.wrinkle_region);
  images["relief"] = Image(r.relief_image);
  images["skeleton"] = Image(r.skeleton);
  d["images"] = images;
  d["grid"] = FromJson(ToJson(r.grid));
  py::dict path;
  path["pixels"] = ArrayN3<std::int32_t>(r.path_pixels, 2);
  path["board"] = ArrayN3<double>(r.path_board);
  path["scan"] = ArrayN3<double>(r.path_scan);
  path["robot"] = r.has_robot_frame ? py::object(ArrayN3<double>(r.path_robot)) : py::object(py::none());
  d["path"] = path;
  py::dict timings;
  for (const auto& [stage, seconds] : r.timings_s) timings[py::str(stage)] = seconds;
  d["timings"] = timings;
  nlohmann::json j = ToJson(r, scan, options);  // what `ironkit perceive` writes
  j.update(extra);                              // "frame" for a depth frame, as the CLI's
  d["result_json"] = FromJson(j);
  return d;
}

std::string SettingValue(const py::handle& value) {
  return py::module_::import("json").attr("dumps")(value).cast<std::string>();
}

// As the PLY/PCD readers: non-finite rows are dropped (and counted, their input index kept), and
// an array with no finite row is an error, like a file with none.
Scan FiniteScan(std::vector<Vec3f> points, std::vector<Rgb> colors) {
  Scan scan;
  scan.input_vertex_count = points.size();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    scan.points.push_back(points[i]);
    if (!colors.empty()) scan.colors.push_back(colors[i]);
    scan.input_index.push_back(static_cast<std::uint32_t>(i));
  }
  scan.dropped_nonfinite = points.size() - scan.points.size();
  if (!points.empty() && scan.points.empty())
    throw Error("points: no finite point (all " + std::to_string(points.size()) + " rows have a NaN or infinite coordinate)");
  return scan;
}

// A 4x4 array of finite numbers (IsometryFromJson checks that it is rigid).
Eigen::Isometry3d RobotFromScan(const py::object& value) {
  py::object a;
  try {
    a = py::module_::import("numpy").attr("asarray")(value, "float64");
  } catch (const py::error_already_set&) {
    throw Error("robot_from_scan must be a 4x4 array of numbers, got " + py::repr(value).cast<std::string>());
  }
  const auto m = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!m || m.ndim() != 2 || m.shape(0) != 4 || m.shape(1) != 4)
    throw Error("robot_from_scan must be a 4x4 array of numbers, got " + py::repr(value).cast<std::string>());
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) {
      const double x = m.at(r, c);
      if (!std::isfinite(x)) throw Error("robot_from_scan must hold finite numbers, got " + std::to_string(x) + " in row " + std::to_string(r));
      row.push_back(x);
    }
    rows.push_back(row);
  }
  return IsometryFromJson(rows);
}

// `threads` as the CLI's --threads: 0 (all cores) or a positive int. Taken as a 64-bit integer so
// that 2**40 is an ironkit.Error naming the argument, not pybind11's signature dump.
int ThreadsArg(long long threads) {
  if (threads < 0 || threads > std::numeric_limits<int>::max())
    throw Error("threads = " + std::to_string(threads) + " is invalid: must be in [0, " +
                std::to_string(std::numeric_limits<int>::max()) + "] (0 = all cores), as --threads");
  return static_cast<int>(threads);
}

py::dict Perceive(const py::object& input, const py::object& colors, const py::object& options_dict,
                  const py::object& detector_arg, const py::object& up_arg, const py::object& robot_from_scan,
                  long long threads_arg) {
  const bool from_file = py::isinstance<py::str>(input) || py::hasattr(input, "__fspath__");
  const std::string path = from_file ? py::str(py::module_::import("os").attr("fspath")(input)).cast<std::string>()
                                     : std::string();
  std::vector<std::string> settings;
  if (!options_dict.is_none()) {
    for (const auto& [key, value] : options_dict.cast<py::dict>())
      settings.push_back(py::str(key).cast<std::string>() + "=" + SettingValue(value));
  }
  const int threads = ThreadsArg(threads_arg);
  if (!detector_arg.is_none() && !py::isinstance<py::str>(detector_arg))
    throw Error("detector must be a string (e.g. 'height'), got " + py::repr(detector_arg).cast<std::string>());
  const std::string detector = detector_arg.is_none() ? std::string() : detector_arg.cast<std::string>();
  std::string up;
  if (!up_arg.is_none()) {
    if (py::isinstance<py::str>(up_arg)) {
      up = up_arg.cast<std::string>();
    } else {
      const auto v = up_arg.cast<std::vector<double>>();
      if (v.size() != 3) throw Error("up must be 'auto' or three numbers");
      std::ostringstream text;
      text.precision(17);
      text << v[0] << "," << v[1] << "," << v[2];
      up = text.str();
    }
  }
  Scan scan;
  if (from_file) {
    py::gil_scoped_release release;
    scan = cli::ReadScanInput(path, DepthFrameOptions{});  // as `ironkit perceive` without --intrinsics
  } else {
    const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(input);
    if (!a) throw Error("perceive: expected a scan path or an N x 3 array of points");
    std::vector<Vec3f> points = PointsFrom(a, "points");
    std::vector<Rgb> rgb = ColorsFrom(colors, points.size());
    scan = FiniteScan(std::move(points), std::move(rgb));
  }
  // The same option rules as `ironkit perceive`: the CLI's default detector, the up axis from
  // a dataset.json beside the scan file, else estimated.
  const bool up_from_dataset = cli::UpComesFromDataset(up, "", settings);
  if (up_from_dataset) {
    up = from_file ? cli::UpArgumentFrom(eval::ReadDataset(path).scans.front(), "perceive") : "auto";
  }
  PerceptionOptions options = cli::LoadPerceptionOptions(detector, "", settings, "", up, threads);
  if (up_from_dataset && from_file && !options.plane.estimate_up) options.plane.up_source = "dataset.json";
  if (!robot_from_scan.is_none()) {
    options.robot_from_scan = RobotFromScan(robot_from_scan);
    options.Check();
  }
  PerceptionResult result;
  {
    py::gil_scoped_release release;
    result = RunPerception(scan, options);
  }
  return ResultDict(scan, result, options,
                    from_file ? cli::FrameJson(path, scan, DepthFrameOptions{}) : nlohmann::json::object());
}

std::vector<std::uint8_t> MaskFrom(const py::object& o, const char* what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(
      py::module_::import("numpy").attr("asarray")(o, "float64"));
  if (!a || a.ndim() != 1) throw Error(std::string(what) + " must be a 1-D array (one value per input vertex)");
  std::vector<std::uint8_t> m(static_cast<std::size_t>(a.shape(0)));
  for (std::size_t i = 0; i < m.size(); ++i) m[i] = a.data()[i] != 0.0 ? 1 : 0;
  return m;
}

py::object Optional(const std::optional<double>& v) { return v ? py::object(py::float_(*v)) : py::object(py::none()); }

}  // namespace

// ironkit.fuse: `ironkit fuse` as a function (mesh arrays back; files only when asked).
py::dict Fuse(const std::string& sequence_path, const std::string& output, const std::string& poses_arg,
              const std::string& intrinsics, double voxel, double truncation, double max_weight, double min_depth,
              double max_depth, double max_memory_mb, long long threads) {
  fusion::FuseOptions options;
  options.tsdf.voxel = voxel;
  options.tsdf.truncation = truncation;
  options.tsdf.max_weight = static_cast<float>(max_weight);
  options.tsdf.min_depth = min_depth;
  options.tsdf.max_depth = max_depth;
  options.tsdf.max_memory_mb = max_memory_mb;
  options.tsdf.threads = ThreadsArg(threads);
  fusion::FuseResult res;
  {
    py::gil_scoped_release release;
    options.Check();
    fusion::SequenceOptions seq_options;
    seq_options.intrinsics = intrinsics;
    const fusion::RgbdSequence seq = fusion::ReadSequence(sequence_path, seq_options);
    std::optional<std::vector<Eigen::Isometry3d>> given;
    if (!poses_arg.empty()) {
      std::string path = poses_arg;
      if (path == "groundtruth") {
        if (seq.groundtruth.empty()) throw FileError(sequence_path, "poses='groundtruth': no groundtruth.txt in the sequence");
        path = seq.groundtruth;
      }
      given = fusion::PosesForFrames(seq, fusion::ReadTumPoses(path), path, seq_options.max_time_difference);
    }
    res = fusion::FuseSequence(seq, given, options);
    if (!output.empty()) {
      WritePly(output, res.mesh, true);
      std::filesystem::path p(output);
      p.replace_extension(".poses.txt");
      fusion::WriteTumPoses(p.string(), res.poses);
    }
  }
  const std::size_t n = res.mesh.points.size(), f = res.mesh.faces.size();
  py::array_t<float> points({n, static_cast<std::size_t>(3)});
  py::array_t<std::uint8_t> colors({n, static_cast<std::size_t>(3)});
  py::array_t<std::uint32_t> faces({f, static_cast<std::size_t>(3)});
  if (n) std::memcpy(points.mutable_data(), res.mesh.points.data(), n * 3 * sizeof(float));
  if (n) std::memcpy(colors.mutable_data(), res.mesh.colors.data(), n * 3);
  if (f) std::memcpy(faces.mutable_data(), res.mesh.faces.data(), f * 3 * sizeof(std::uint32_t));
  py::array_t<double> poses({res.poses.size(), static_cast<std::size_t>(4), static_cast<std::size_t>(4)});
  for (std::size_t k = 0; k < res.poses.size(); ++k) {
    const Eigen::Matrix4d M = res.poses[k].world_from_camera.matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) poses.mutable_at(k, r, c) = M(r, c);
  }
  py::dict d;
  d["points"] = points;
  d["colors"] = colors;
  d["faces"] = faces;
  d["poses"] = poses;
  d["frames"] = res.frames;
  d["summary"] = res.Summary();
  d["peak_memory_mb"] = res.peak_memory_mb;
  d["integrate_seconds"] = res.integrate_seconds;
  d["mesh_seconds"] = res.mesh_seconds;
  d["track_seconds"] = res.track_seconds;
  return d;
}

PYBIND11_MODULE(ironkit, m) {
  m.doc() = "ironkit: the WiLD wrinkle perception of Estevez et al. (IROS 2017) for Python (see the README)";
  // A subclass of ValueError: every ironkit.Error is about a bad argument or input.
  static py::exception<ironkit::Error> error(m, "Error", PyExc_ValueError);
  static py::exception<ironkit::FileError> file_error(m, "FileError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ironkit::FileError& e) {
      file_error(e.what());
    } catch (const ironkit::Error& e) {
      error(e.what());
    } catch (const py::cast_error& e) {  // an argument of the wrong type (pybind11 says RuntimeError)
      PyErr_SetString(PyExc_TypeError, e.what());
    }
  });

  m.def(
      "read_scan", [](const std::string& path) {
        ironkit::Scan scan;
        {
          py::gil_scoped_release release;
          scan = ironkit::cli::ReadScanInput(path, ironkit::DepthFrameOptions{});
        }
        return ScanDict(scan);
      },
      py::arg("path"),
      "Reads a .ply / .pcd scan or a depth frame (NAME.depth.png with NAME.intrinsics.json or the intrinsics of a "
      "dataset.json beside it): dict with points (N x 3 float32, metres), colors (N x 3 uint8 or None), "
      "normals, input_index (file vertex of each point), input_vertex_count, dropped_nonfinite, properties "
      "(per input vertex, e.g. 'label'), faces.");
  {
    const fusion::TsdfOptions t;
    m.def("fuse", &Fuse, py::arg("sequence"), py::arg("output") = "", py::arg("poses") = "",
          py::arg("intrinsics") = "", py::arg("voxel") = t.voxel, py::arg("truncation") = t.truncation,
          py::arg("max_weight") = static_cast<double>(t.max_weight), py::arg("min_depth") = t.min_depth,
          py::arg("max_depth") = t.max_depth, py::arg("max_memory_mb") = t.max_memory_mb, py::arg("threads") = 0,
          "KinectFusion on the CPU, as `ironkit fuse`: a TUM-style folder or a folder of NAME.depth.png frames -> "
          "dict with points (N x 3 float32, m), colors (N x 3 uint8), faces (F x 3 uint32), poses (frames x 4 x 4 "
          "world_from_camera), summary, timings. poses: '' = track with ICP, 'groundtruth' or a TUM file. output: "
          "also write the PLY and OUTPUT.poses.txt.");
  }
  m.def("perceive", &Perceive, py::arg("scan"), py::arg("colors") = py::none(), py::arg("options") = py::none(),
        py::arg("detector") = py::none(), py::arg("up") = py::none(), py::arg("robot_from_scan") = py::none(),
        py::arg("threads") = 0,
        "Runs the perception on a scan file (path) or on points (N x 3) with optional colors (N x 3 uint8). "
        "options: dict of --set names, e.g. {'region.lower_threshold': 0.3}. detector: default 'height' as the "
        "CLI; up: 'auto' or 3 numbers (default: the dataset.json beside the file, else auto). Returns a dict: "
        "status, plane, garment indices, descriptor, garment_wrinkle, wrinkle_input_mask, images, path "
        "(pixels, board, scan, robot), timings, result_json (as ironkit perceive writes it).");
  m.def(
      "normals",
      [](const py::array_t<float, py::array::c_style | py::array::forcecast>& points, double radius, long long threads) {
        std::vector<ironkit::Vec3f> p = PointsFrom(points, "points");
        ironkit::NormalOptions options;
        options.radius = radius;
        options.threads = ThreadsArg(threads);
        ironkit::NormalsResult r;
        {
          py::gil_scoped_release release;
          r = ironkit::EstimateNormals(p, options);
        }
        py::dict d;
        d["normals"] = ArrayN3<float>(r.normals);
        d["curvature"] = Array1(r.curvature);
        d["neighbors"] = Array1(r.neighbors);
        return d;
      },
      py::arg("points"), py::arg("radius") = 0.02, py::arg("threads") = 0,
      "Normals of every point over its radius ball (NaN with < 3 points), orientation toward +z at 1000 m: "
      "dict with normals (N x 3), curvature, neighbors.");
  m.def(
      "wild",
      [](const py::array_t<float, py::array::c_style | py::array::forcecast>& points,
         const py::array_t<float, py::array::c_style | py::array::forcecast>& normals, double radius,
         long long threads) {
        std::vector<ironkit::Vec3f> p = PointsFrom(points, "points");
        std::vector<ironkit::Vec3f> n = PointsFrom(normals, "normals");
        ironkit::WildOptions options;
        options.radius = radius;
        options.threads = ThreadsArg(threads);
        std::vector<float> w;
        {
          py::gil_scoped_release release;
          w = ironkit::ComputeWild(p, n, options);
        }
        return Array1(w);
      },
      py::arg("points"), py::arg("normals"), py::arg("radius") = 0.03, py::arg("threads") = 0,
      "WiLD (paper eq. 7) per point: mean of n_i . n_j over the radius ball (NaN where the normal is NaN).");
  m.def(
      "jsi",
      [](const py::object& labels, const py::object& detection) {
        const ironkit::eval::Scores s =
            ironkit::eval::ScoreMasks(MaskFrom(detection, "detection"), MaskFrom(labels, "labels"));
        py::dict d;
        d["jsi"] = Optional(s.jsi);
        d["precision"] = Optional(s.precision);
        d["recall"] = Optional(s.recall);
        d["f1"] = Optional(s.f1);
        d["detected"] = s.detected;
        d["labelled"] = s.labelled;
        d["intersection"] = s.intersection;
        d["union"] = s.union_size;
        return d;
      },
      py::arg("labels"), py::arg("detection"),
      "Jaccard similarity index (paper eq. 9) of two per-input-vertex masks (nonzero = in the set), e.g. "
      "jsi(scan['properties']['label'], result['wrinkle_input_mask']).");
}
