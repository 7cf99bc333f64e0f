#include "eval/metrics.h"

#include "core/check.h"

namespace ironkit::eval {

Scores ScoreMasks(const std::vector<std::uint8_t>& detected,
                  const std::vector<std::uint8_t>& labelled) {
  IRONKIT_CHECK(detected.size() == labelled.size(), "ScoreMasks: detected mask has ",
                detected.size(), " vertices but the labels have ", labelled.size());
  Scores s;
  for (std::size_t i = 0; i < detected.size(); ++i) {
    const bool a = detected[i] != 0, b = labelled[i] != 0;
    s.detected += a;
    s.labelled += b;
    s.intersection += a && b;
    s.union_size += a || b;
  }
  s.correct_nothing = s.union_size == 0;
  s.jsi = s.correct_nothing ? 1.0 : double(s.intersection) / double(s.union_size);
  if (s.detected > 0) s.precision = double(s.intersection) / double(s.detected);
  if (s.labelled > 0) s.recall = double(s.intersection) / double(s.labelled);
  s.f1 = s.correct_nothing ? 1.0 : 2.0 * double(s.intersection) / double(s.detected + s.labelled);
  return s;
}

namespace {
std::vector<std::uint8_t> InputMaskOf(const Scan& scan, const PerceptionResult& result,
                                      const std::vector<std::uint8_t>* flags) {
  IRONKIT_CHECK(scan.input_index.size() == scan.points.size(), "scan '", scan.source,
                "': input_index has ", scan.input_index.size(), " entries for ",
                scan.points.size(), " points");
  IRONKIT_CHECK(!flags || flags->empty() || flags->size() == result.garment.size(),
                "perception result: garment_wrinkle has ", flags ? flags->size() : 0,
                " entries for ", result.garment.size(), " garment points");
  std::vector<std::uint8_t> mask(scan.input_vertex_count, 0);
  for (std::size_t g = 0; g < result.garment.size(); ++g) {
    if (flags && (flags->empty() || !(*flags)[g])) continue;
    const std::uint32_t point = result.garment[g];
    IRONKIT_CHECK(point < scan.points.size(), "perception result: garment index ", point,
                  " out of range (", scan.points.size(), " points)");
    const std::uint32_t vertex = scan.input_index[point];
    IRONKIT_CHECK(vertex < mask.size(), "scan '", scan.source, "': input index ", vertex,
                  " out of range (", mask.size(), " input vertices)");
    mask[vertex] = 1;
  }
  return mask;
}
}  // namespace

std::vector<std::uint8_t> DetectedInputMask(const Scan& scan, const PerceptionResult& result) {
  return InputMaskOf(scan, result, &result.garment_wrinkle);
}

std::vector<std::uint8_t> GarmentInputMask(const Scan& scan, const PerceptionResult& result) {
  return InputMaskOf(scan, result, nullptr);
}

}  // namespace ironkit::eval
