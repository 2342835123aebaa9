// A capture directory of the booth (the bundled sample, the second person) taken through the
// product's first two steps, as `bodybooth-appliance process` and `bodybooth-host calibrate`
// take it: the scan package in ROOT/scan and the cameras, calibrated from the capture's cube
// images, in ROOT/cameras.json.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "common/camera/camera.hpp"

namespace bodybooth::testing {

struct ProcessedSample {
  std::filesystem::path scan_dir;
  std::filesystem::path cameras_file;
  std::map<std::string, camera::Camera> cameras;
};

// Throws std::runtime_error when the appliance fails the capture.
ProcessedSample processAndCalibrate(const std::filesystem::path& capture,
                                    const std::filesystem::path& root);

}  // namespace bodybooth::testing
