// Test tool: simulated single RGB-D frames in the agreed frame format (NAME.depth.png in mm,
// NAME.color.png registered, NAME.intrinsics.json), one per synth scene, seen from the scan
// pose (the head's reference pose). Stands in for `ironkit synth` single-frame export in the
// walkthrough test.   write_frames OUTDIR PRESET SEED COUNT
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/image_io.h"
#include "synth/scene.h"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: write_frames OUTDIR PRESET SEED COUNT\n");
    return 2;
  }
  using namespace ironkit;
  const std::string dir = argv[1];
  std::filesystem::create_directories(dir);
  const int count = std::atoi(argv[4]);
  for (int index = 0; index < count; ++index) {
    synth::SceneOptions so;
    so.preset = argv[2];
    so.seed = std::strtoull(argv[3], nullptr, 10);
    so.index = index;
    const synth::Scene scene = synth::MakeScene(so);
    synth::ScannerOptions o = synth::PresetScannerOptions(so.preset);
    const Eigen::Isometry3d board_from_cam = scene.BoardFromScan();
    const synth::DepthFrame f = synth::RenderDepth(scene, board_from_cam, o, 1000 + index);
    const synth::LabelGrid labels = synth::ComputeLabelGrid(scene, o.labels);
    const synth::CameraIntrinsics& k = o.intrinsics;
    cv::Mat depth(f.height, f.width, CV_16UC1, cv::Scalar(0));
    cv::Mat color(f.height, f.width, CV_8UC3, cv::Scalar(90, 90, 90));
    for (int v = 0; v < f.height; ++v) {
      for (int u = 0; u < f.width; ++u) {
        const float z = f.depth[static_cast<std::size_t>(v) * f.width + u];
        if (!(z > 0)) continue;
        depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(z * 1000.0));
        const Eigen::Vector3d p_cam((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z);
        const synth::PointTruth t = synth::ClassifyPoint(scene, labels, board_from_cam * p_cam);
        if (t.surface != synth::Surface::kNone) color.at<cv::Vec3b>(v, u) = cv::Vec3b(t.color[2], t.color[1], t.color[0]);
      }
    }
    char name[64];
    std::snprintf(name, sizeof(name), "frame_%02d", index);
    const std::string base = dir + "/" + name;
    WriteImage(base + ".depth.png", depth);
    WriteImage(base + ".color.png", color);
    std::ofstream(base + ".intrinsics.json") << "{\"fx\": " << k.fx << ", \"fy\": " << k.fy << ", \"cx\": " << k.cx
                                             << ", \"cy\": " << k.cy << ", \"width\": " << k.width
                                             << ", \"height\": " << k.height << ", \"depth_scale\": 0.001}\n";
    std::printf("%s.depth.png (%s, %zu wrinkles)\n", base.c_str(), scene.color_name.c_str(), scene.wrinkles.size());
  }
  return 0;
}
