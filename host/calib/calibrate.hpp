// Camera calibration from the identified cube marks (thesis §6.1.1): Tsai's non-coplanar
// linear stage (the radial alignment constraint, then f and T_z), refined by OpenCV's
// Levenberg–Marquardt (cv::calibrateCamera from the linear estimate: focal length, one radial
// term κ1 where the marks support it, and the pose; square pixels, principal point at the
// image centre), cross-checked by
// a calibration that OpenCV starts from its own linear estimate (a DLT).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

#include "host/calib/cube.hpp"
#include "host/calib/marks.hpp"

namespace bodybooth::calib {

// Tsai's linear stage: pose and focal length with the principal point given, no distortion.
struct TsaiLinear {
  double f_px = 0.0;
  double sx = 1.0;                                  // horizontal scale factor (1 for square pixels)
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();  // camera_from_world
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};
// Needs ≥ 7 non-coplanar points. Throws CalibrationError when they are degenerate.
TsaiLinear tsaiLinear(const std::vector<cv::Point3d>& world, const std::vector<cv::Point2d>& pixels,
                      cv::Point2d principal);

struct MarkResidual {
  int id = 0;
  std::string name;
  double du = 0.0;  // px, observed − reprojected
  double dv = 0.0;
  cv::Point2d observed;  // px, where the mark was found
};

struct CameraCalibration {
  std::string camera;
  cv::Size image_size;
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  std::vector<double> distortion;                   // OpenCV order k1 k2 p1 p2 k3
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();  // camera_from_world
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, 4> p;  // K [R | t]
  Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();
  double rms_px = 0.0;
  bool k1_significant = false;  // κ1 was fitted (else fixed at 0: the marks did not need it)
  std::vector<MarkResidual> residuals;
  TsaiLinear linear;
  // OpenCV's own calibration of the same marks, from its DLT start.
  double opencv_f_px = 0.0;
  Eigen::Vector3d opencv_centre_world = Eigen::Vector3d::Zero();
  double opencv_rms_px = 0.0;
};

CameraCalibration calibrateCamera(const std::string& camera,
                                  const std::vector<IdentifiedMark>& marks, cv::Size image_size);

// Detects, identifies and calibrates from one image of the cube; errors name the image.
CameraCalibration calibrateFromImage(const Cube& cube, const std::string& camera,
                                     const std::filesystem::path& image_path);

// The cube's part of the image (twice the marks' extent, enlarged 2×) with each found mark
// circled and named, and its residual drawn 100 times as long (green under 0.5 px, red
// above), with the camera's RMS: what the console's calibration page shows.
cv::Mat drawMarks(const cv::Mat& image, const CameraCalibration& calibration);

// The camera file: schema "bodybooth.cameras/1", per camera K, distortion, R, t, P, image
// size, centre, per-mark residuals and RMS, and the cross-check.
std::string camerasJson(const std::vector<CameraCalibration>& cameras);

}  // namespace bodybooth::calib
