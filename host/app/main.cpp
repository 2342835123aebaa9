// bodybooth-host: the host's command line. `calibrate` calibrates the two booth cameras from
// one image of the cube each.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "common/scan/scan_dir.hpp"
#include "common/sys/memory.hpp"
#include "host/calib/calibrate.hpp"

namespace {
namespace fs = std::filesystem;
using namespace bodybooth;

calib::CameraCalibration calibrateOne(const calib::Cube& cube, const std::string& camera,
                                      const fs::path& image_path) {
  const cv::Mat image = cv::imread(image_path.string(), cv::IMREAD_COLOR);
  if (image.empty()) {
    throw calib::CalibrationError(image_path.string() + ": cannot read it as an image");
  }
  const auto detected = calib::detectMarks(image, calib::MarkOptions{}, image_path.string());
  const auto marks = calib::identifyMarks(detected, cube, camera, image_path.string());
  return calib::calibrateCamera(camera, marks, image.size());
}

void report(const calib::CameraCalibration& c) {
  double worst = 0;
  std::string worst_name;
  for (const auto& r : c.residuals) {
    const double e = std::hypot(r.du, r.dv);
    if (e > worst) {
      worst = e;
      worst_name = r.name;
    }
  }
  std::printf("%s camera: %zu marks, RMS %.3f px (worst %.3f px at %s)\n", c.camera.c_str(),
              c.residuals.size(), c.rms_px, worst, worst_name.c_str());
  std::printf("  f %.2f px, k1 %.5f%s, centre (%.4f, %.4f, %.4f) m\n", c.k(0, 0), c.distortion[0],
              c.k1_significant ? "" : " (not significant: fixed)", c.centre_world.x(),
              c.centre_world.y(), c.centre_world.z());
  std::printf("  linear stage (Tsai): f %.2f px, sx %.4f\n", c.linear.f_px, c.linear.sx);
  std::printf("  OpenCV cross-check: f %.2f px (%+.2f %%), centre %.1f mm away, RMS %.3f px\n",
              c.opencv_f_px, 100.0 * (c.opencv_f_px - c.k(0, 0)) / c.k(0, 0),
              1000.0 * (c.opencv_centre_world - c.centre_world).norm(), c.opencv_rms_px);
}

}  // namespace

int main(int argc, char** argv) {
  sys::retainFreedMemory();
  CLI::App app{"bodybooth host: calibrate the booth, reconstruct and measure bodies"};
  app.set_version_flag("--version", std::string("bodybooth-host ") + BODYBOOTH_VERSION);
  app.require_subcommand(1);

  fs::path cube_path, front, side, out;
  CLI::App* calibrate = app.add_subcommand(
      "calibrate", "calibrate the front and side cameras from one image of the cube each");
  calibrate->add_option("--cube", cube_path, "cube file (mark ids, faces, centres)")->required();
  calibrate->add_option("--front", front, "front camera image of the cube")->required();
  calibrate->add_option("--side", side, "side camera image of the cube")->required();
  calibrate->add_option("--out", out, "camera file to write")->required();

  CLI11_PARSE(app, argc, argv);
  try {
    if (*calibrate) {
      const calib::Cube cube = calib::loadCube(cube_path);
      std::vector<calib::CameraCalibration> cameras;
      cameras.push_back(calibrateOne(cube, "front", front));
      cameras.push_back(calibrateOne(cube, "side", side));
      for (const auto& c : cameras)
        report(c);
      scan::writeFileAtomic(out, calib::camerasJson(cameras));
      std::printf("cameras written to %s\n", fs::absolute(out).string().c_str());
    }
  } catch (const std::exception& e) {
    std::cerr << "bodybooth-host: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
