#include "tests/support/processed_sample.hpp"

#include <stdexcept>

#include "appliance/pipeline/process_capture.hpp"
#include "common/scan/scan_dir.hpp"
#include "host/calib/calibrate.hpp"

namespace bodybooth::testing {

ProcessedSample processAndCalibrate(const std::filesystem::path& capture,
                                    const std::filesystem::path& root) {
  ProcessedSample s{root / "scan", root / "cameras.json", {}};
  std::vector<scan::StepError> errors;
  const scan::Manifest m = pipeline::processCapture(
      pipeline::loadCapture(capture, errors), s.scan_dir, pipeline::PipelineOptions{}, errors);
  if (!m.ok())
    throw std::runtime_error(capture.string() + ": the appliance failed the capture");
  const calib::Cube cube = calib::loadCube(capture / "calib/cube_marks.json");
  scan::writeFileAtomic(
      s.cameras_file,
      calib::camerasJson(
          {calib::calibrateFromImage(cube, "front", capture / "images/cube_front.jpg"),
           calib::calibrateFromImage(cube, "side", capture / "images/cube_side.jpg")}));
  s.cameras = camera::readCameras(s.cameras_file);
  return s;
}

}  // namespace bodybooth::testing
