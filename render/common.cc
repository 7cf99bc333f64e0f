// Options, colour map, figure dispatch and file helpers (no VTK here).
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "io/image_io.h"
#include "render/figures.h"
#include "render/internal.h"

namespace ironkit {
namespace render_internal {

const std::array<Rgb, 256>& Viridis() {
  static const std::array<Rgb, 256> table = [] {
    cv::Mat ramp(1, 256, CV_8UC1);
    for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
    cv::Mat bgr;
    cv::applyColorMap(ramp, bgr, cv::COLORMAP_VIRIDIS);
    std::array<Rgb, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const cv::Vec3b c = bgr.at<cv::Vec3b>(0, i);
      t[i] = {c[2], c[1], c[0]};
    }
    return t;
  }();
  return table;
}

Rgb MapViridis(double v, double lo, double hi) {
  if (!std::isfinite(v)) return kNoValue;
  const double t = hi > lo ? (v - lo) / (hi - lo) : 0.5;
  return Viridis()[static_cast<int>(std::lround(255.0 * std::clamp(t, 0.0, 1.0)))];
}

int FontSize(const FigureOptions& options, double size_at_960) {
  return std::max(8, static_cast<int>(std::lround(size_at_960 * options.height / 960.0)));
}

}  // namespace render_internal

namespace render {

void WriteFigure(const std::string& path, const cv::Mat& image) {
  IRONKIT_CHECK(image.type() == CV_8UC3 && !image.empty(),
                "WriteFigure: expected a non-empty CV_8UC3 BGR image");
  WriteImage(path, image);  // OpenImageIO, format by extension
}

ImageDifference CompareImageFiles(const std::string& path_a, const std::string& path_b,
                                  double threshold) {
  OIIO::ImageBuf a(path_a);
  OIIO::ImageBuf b(path_b);
  if (!a.read()) throw FileError(path_a, "cannot read image: " + a.geterror());
  if (!b.read()) throw FileError(path_b, "cannot read image: " + b.geterror());
  IRONKIT_CHECK(a.spec().width == b.spec().width && a.spec().height == b.spec().height &&
                    a.spec().nchannels == b.spec().nchannels,
                "CompareImageFiles: ", path_a, " is ", a.spec().width, "x", a.spec().height, "x",
                a.spec().nchannels, " but ", path_b, " is ", b.spec().width, "x",
                b.spec().height, "x", b.spec().nchannels);
  const OIIO::ImageBufAlgo::CompareResults r =
      OIIO::ImageBufAlgo::compare(a, b, static_cast<float>(threshold), 0.0f);
  // r.error only says that some pixels exceeded the threshold (nfail > 0); real failures
  // show up as errors on the buffers.
  IRONKIT_CHECK(!a.has_error() && !b.has_error(), "CompareImageFiles: OpenImageIO compare failed: ",
                a.geterror(), b.geterror());
  ImageDifference d;
  d.mean_error = r.meanerror;
  d.max_error = r.maxerror;
  d.pixels_over = static_cast<long long>(r.nfail);
  d.pixels = static_cast<long long>(a.spec().width) * a.spec().height;
  return d;
}

cv::Mat RenderScanFigure(const std::string& name, const Scan& scan, const PerceptionResult& result,
                         const std::vector<std::uint8_t>* truth_per_vertex,
                         const FigureOptions& options) {
  if (name == "scene") return RenderScene(scan, result, options);
  if (name == "plane") return RenderPlane(scan, result, options);
  if (name == "garment") return RenderGarment(scan, result, options);
  if (name == "wild3d") return RenderWild3d(scan, result, options);
  if (name == "wild2d") return RenderWild2d(result, options);
  if (name == "labels") {
    IRONKIT_CHECK(truth_per_vertex != nullptr,
                  "figure 'labels' needs ground-truth labels (a per-vertex 'label' property)");
    return RenderLabels(scan, result, *truth_per_vertex, options);
  }
  throw Error("unknown figure '" + name +
              "': expected one of scene, plane, garment, wild3d, wild2d, labels");
}

std::vector<std::pair<std::string, std::string>> WriteScanFigures(
    const Scan& scan, const PerceptionResult& result, const std::vector<std::uint8_t>* truth_per_vertex,
    const std::string& directory, const std::string& prefix, const FigureOptions& options,
    const std::vector<std::string>& names) {
  std::vector<std::string> todo = names;
  if (todo.empty()) {
    for (const std::string& n : ScanFigureNames())
      if (n != "labels" || truth_per_vertex != nullptr) todo.push_back(n);
  }
  std::vector<std::pair<std::string, std::string>> written;
  for (const std::string& name : todo) {
    const std::string path = directory + "/" + prefix + name + ".png";
    WriteFigure(path, RenderScanFigure(name, scan, result, truth_per_vertex, options));
    written.emplace_back(name, path);
  }
  return written;
}

}  // namespace render
}  // namespace ironkit
