// The calibrated camera model both sides share (DESIGN.md "camera file"): a pinhole with
// OpenCV's distortion model, s (u, v, 1)ᵀ = K (R X + t) before distortion, pixels with
// (0, 0) the centre of the top-left pixel. World: metres, Z up. The reader of the camera
// file `bodybooth.cameras/1` that `bodybooth-host calibrate` writes.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace bodybooth::camera {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

class CameraFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Camera {
  std::string name;  // "front" | "side"
  int width = 0;     // px
  int height = 0;    // px
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  std::vector<double> distortion;                   // k1 k2 p1 p2 k3 (any prefix; missing = 0)
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();  // camera_from_world
  Vec3 t = Vec3::Zero();

  Vec3 centre() const { return -r.transpose() * t; }
  // Depth along the optical axis (metres); positive in front of the camera.
  double depth(const Vec3& world) const { return (r * world + t).z(); }
  // The pixel of a world point in front of the camera, distortion applied.
  Vec2 project(const Vec3& world) const;
  // The viewing ray of a pixel (distortion removed): from the optical centre, unit
  // direction into the scene.
  struct Ray {
    Vec3 origin;
    Vec3 direction;
    Vec3 at(double s) const { return origin + s * direction; }
  };
  Ray ray(const Vec2& pixel) const;
  // The 3×4 projection matrix K [R | t] of the undistorted camera.
  Eigen::Matrix<double, 3, 4> projection() const;
  bool hasDistortion() const;
};

// Parses and validates a camera file; `origin` (the path) starts every error message.
std::map<std::string, Camera> camerasFromJson(std::string_view text, std::string_view origin);
std::map<std::string, Camera> readCameras(const std::filesystem::path& path);
// Names a calibration: the digest of its cameras' parameters (sys::sha256Digest of the file's
// "cameras" object, keys in order), the same for the same calibration however the file is
// laid out. Booths carry it in each scan (their `calibration_id`); throws CameraFileError.
std::string calibrationIdFromJson(std::string_view text, std::string_view origin);
std::string readCalibrationId(const std::filesystem::path& path);

// Where `bodybooth-host calibrate` puts a camera's cube image with its found marks drawn,
// beside the camera file: cameras.json → cameras_front_marks.jpg.
std::filesystem::path marksImagePath(const std::filesystem::path& camera_file,
                                     const std::string& camera);

}  // namespace bodybooth::camera
