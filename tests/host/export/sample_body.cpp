#include "tests/host/export/sample_body.hpp"

#include <unistd.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "host/pipeline/reconstruct_scan.hpp"
#include "tests/support/processed_sample.hpp"

namespace bodybooth::testing {
namespace {

namespace fs = std::filesystem;

SampleBody build() {
  const fs::path sample = BODYBOOTH_SAMPLE_DIR;
  SampleBody s;
  const fs::path root =
      fs::temp_directory_path() / ("bodybooth-sample-body-" + std::to_string(::getpid()));
  fs::remove_all(root);
  const ProcessedSample processed = processAndCalibrate(sample, root);
  s.scan_dir = processed.scan_dir;
  s.cameras_file = processed.cameras_file;
  s.cameras = processed.cameras;
  const auto& cameras = s.cameras;
  const pipeline::ScanReport report =
      pipeline::reconstructScan(s.scan_dir, cameras, pipeline::ReconstructOptions{});
  if (!report.ok)
    throw std::runtime_error("the sample did not reconstruct: " + report.error);
  s.measurements = report.measurements;
  s.body = pipeline::bodyOfScan(s.scan_dir, cameras, {});
  s.frame = exporter::humanoidFrame(s.body);
  s.meshes = exporter::buildMeshes(s.body, s.frame);
  for (const exporter::Mesh& m : s.meshes) {
    const fs::path file = s.scan_dir / ("texture_" + m.segment + ".png");
    s.textures.push_back({m.segment, cv::imread(file.string(), cv::IMREAD_COLOR)});
    if (s.textures.back().image.empty())
      throw std::runtime_error(file.string() + " was not written");
  }
  s.skinned = exporter::buildSkinnedMesh(s.body, s.meshes, s.frame, s.textures);
  static const fs::path cleanup = root;
  std::atexit([] { fs::remove_all(cleanup); });
  return s;
}

}  // namespace

const SampleBody& sampleBody() {
  static const SampleBody s = build();
  return s;
}

}  // namespace bodybooth::testing
