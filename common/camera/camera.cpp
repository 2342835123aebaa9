#include "common/camera/camera.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/sys/digest.hpp"

namespace bodybooth::camera {
namespace {

struct Radial {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
};
Radial coefficients(const std::vector<double>& d) {
  Radial c;
  double* fields[] = {&c.k1, &c.k2, &c.p1, &c.p2, &c.k3};
  for (size_t i = 0; i < d.size() && i < 5; ++i)
    *fields[i] = d[i];
  return c;
}

// Normalised image point (x/z, y/z) → distorted normalised point (OpenCV's model).
Vec2 distort(const Vec2& p, const Radial& c) {
  const double r2 = p.squaredNorm();
  const double radial = 1 + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3));
  const double x = p.x(), y = p.y();
  return {x * radial + 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x),
          y * radial + c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y};
}

// Inverse of distort() by fixed-point iteration (converges for the mild distortion of a
// calibrated booth lens; 20 rounds reach 1e-12 for |k1| r² < 0.3).
Vec2 undistort(const Vec2& d, const Radial& c) {
  Vec2 p = d;
  for (int i = 0; i < 20; ++i)
    p += d - distort(p, c);
  return p;
}

}  // namespace

bool Camera::hasDistortion() const {
  for (double d : distortion) {
    if (d != 0.0)
      return true;
  }
  return false;
}

Vec2 Camera::project(const Vec3& world) const {
  const Vec3 c = r * world + t;
  Vec2 n(c.x() / c.z(), c.y() / c.z());
  if (hasDistortion())
    n = distort(n, coefficients(distortion));
  return {k(0, 0) * n.x() + k(0, 1) * n.y() + k(0, 2), k(1, 1) * n.y() + k(1, 2)};
}

Camera::Ray Camera::ray(const Vec2& pixel) const {
  const double ny = (pixel.y() - k(1, 2)) / k(1, 1);
  const double nx = (pixel.x() - k(0, 2) - k(0, 1) * ny) / k(0, 0);
  Vec2 n(nx, ny);
  if (hasDistortion())
    n = undistort(n, coefficients(distortion));
  return {centre(), (r.transpose() * Vec3(n.x(), n.y(), 1.0)).normalized()};
}

Eigen::Matrix<double, 3, 4> Camera::projection() const {
  Eigen::Matrix<double, 3, 4> p;
  p.leftCols<3>() = k * r;
  p.col(3) = k * t;
  return p;
}

std::map<std::string, Camera> camerasFromJson(std::string_view text, std::string_view origin) {
  using nlohmann::json;
  const std::string where(origin);
  auto fail = [&](const std::string& what) -> CameraFileError {
    return CameraFileError(where + ": " + what);
  };
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {  // syntax, or a number out of range
    throw fail(std::string("not JSON: ") + e.what());
  }
  if (!doc.is_object() || !doc.contains("schema") || !doc["schema"].is_string()) {
    throw fail("no \"schema\" field: not a bodybooth camera file");
  }
  if (doc["schema"] != "bodybooth.cameras/1") {
    throw fail("schema is \"" + doc["schema"].get<std::string>() +
               "\", expected \"bodybooth.cameras/1\"");
  }
  if (!doc.contains("cameras") || !doc["cameras"].is_object() || doc["cameras"].empty()) {
    throw fail("\"cameras\" is missing or empty");
  }
  auto matrix = [&](const json& j, const std::string& field, int rows, int cols) {
    Eigen::MatrixXd m(rows, cols);
    if (!j.contains(field) || !j[field].is_array() || static_cast<int>(j[field].size()) != rows) {
      throw fail(field + " must be a " + std::to_string(rows) + "×" + std::to_string(cols) +
                 " array");
    }
    for (int i = 0; i < rows; ++i) {
      const json& row = j[field][static_cast<size_t>(i)];
      if (cols == 1) {
        if (!row.is_number())
          throw fail(field + "[" + std::to_string(i) + "] is not a number");
        m(i, 0) = row.get<double>();
        continue;
      }
      if (!row.is_array() || static_cast<int>(row.size()) != cols) {
        throw fail(field + " row " + std::to_string(i) + " must have " + std::to_string(cols) +
                   " numbers");
      }
      for (int c = 0; c < cols; ++c) {
        if (!row[static_cast<size_t>(c)].is_number())
          throw fail(field + "[" + std::to_string(i) + "][" + std::to_string(c) +
                     "] is not a number");
        m(i, c) = row[static_cast<size_t>(c)].get<double>();
      }
    }
    if (!m.allFinite())
      throw fail(field + " has a non-finite entry");
    return m;
  };
  std::map<std::string, Camera> cameras;
  for (const auto& [name, j] : doc["cameras"].items()) {
    const std::string prefix = "camera \"" + name + "\": ";
    try {
      Camera cam;
      cam.name = name;
      cam.k = matrix(j, "K", 3, 3);
      cam.r = matrix(j, "R", 3, 3);
      cam.t = matrix(j, "t", 3, 1);
      const Eigen::MatrixXd size = matrix(j, "image_size", 2, 1);
      cam.width = static_cast<int>(size(0));
      cam.height = static_cast<int>(size(1));
      if (j.contains("distortion")) {
        const json& d = j["distortion"];
        if (!d.is_array() || d.size() > 5)
          throw fail("distortion must be an array of at most 5 numbers (k1 k2 p1 p2 k3)");
        for (const json& v : d) {
          if (!v.is_number() || !std::isfinite(v.get<double>()))
            throw fail("distortion has an entry that is not a finite number");
          cam.distortion.push_back(v.get<double>());
        }
      }
      if (cam.width <= 0 || cam.height <= 0)
        throw fail("image_size must be positive");
      if (cam.k(0, 0) <= 0 || cam.k(1, 1) <= 0)
        throw fail("K has a non-positive focal length");
      if (!(cam.r * cam.r.transpose()).isIdentity(1e-6) || cam.r.determinant() < 0) {
        throw fail("R is not a rotation");
      }
      cameras.emplace(name, std::move(cam));
    } catch (const CameraFileError& e) {
      const std::string msg = e.what();
      throw CameraFileError(where + ": " + prefix + msg.substr(where.size() + 2));
    }
  }
  return cameras;
}

namespace {
std::string readCameraFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw CameraFileError(path.string() + ": cannot open the camera file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}
}  // namespace

std::map<std::string, Camera> readCameras(const std::filesystem::path& path) {
  return camerasFromJson(readCameraFile(path), path.string());
}

std::string calibrationIdFromJson(std::string_view text, std::string_view origin) {
  camerasFromJson(text, origin);  // a valid camera file, or its error
  return sys::sha256Digest(nlohmann::json::parse(text)["cameras"].dump());
}

std::string readCalibrationId(const std::filesystem::path& path) {
  return calibrationIdFromJson(readCameraFile(path), path.string());
}

std::filesystem::path marksImagePath(const std::filesystem::path& camera_file,
                                     const std::string& camera) {
  return camera_file.parent_path() / (camera_file.stem().string() + "_" + camera + "_marks.jpg");
}

}  // namespace bodybooth::camera
