// The camera model against OpenCV's projectPoints/undistortPoints, and the camera file's
// checks.
#include "common/camera/camera.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

namespace bodybooth::camera {
namespace {

Camera boothCamera(std::vector<double> distortion) {
  Camera c;
  c.name = "front";
  c.width = 1280;
  c.height = 960;
  c.k << 995.5, 0, 639.5, 0, 995.5, 479.5, 0, 0, 1;
  c.r << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // looks along +Y, Z up
  c.t = -c.r * Vec3(0.01, -3.3, 1.3);
  c.distortion = std::move(distortion);
  return c;
}

TEST(CameraTest, ProjectsLikeOpenCv) {
  for (const auto& d :
       {std::vector<double>{}, std::vector<double>{-0.12, 0.03, 1e-3, -5e-4, 0.01}}) {
    const Camera c = boothCamera(d);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.8, 0.8);
    std::vector<cv::Point3d> world;
    for (int i = 0; i < 50; ++i)
      world.emplace_back(u(rng), u(rng), 1.0 + u(rng));
    cv::Mat k, r, rvec, tvec = (cv::Mat_<double>(3, 1) << c.t.x(), c.t.y(), c.t.z());
    cv::eigen2cv(c.k, k);
    cv::eigen2cv(c.r, r);
    cv::Rodrigues(r, rvec);
    std::vector<cv::Point2d> expected;
    cv::projectPoints(world, rvec, tvec, k, d.empty() ? cv::Mat() : cv::Mat(d), expected);
    for (size_t i = 0; i < world.size(); ++i) {
      const Vec2 p = c.project({world[i].x, world[i].y, world[i].z});
      EXPECT_NEAR(p.x(), expected[i].x, 1e-9);
      EXPECT_NEAR(p.y(), expected[i].y, 1e-9);
      // The ray through the pixel passes through the point (undistortion inverts distortion).
      const Camera::Ray ray = c.ray(p);
      const Vec3 x(world[i].x, world[i].y, world[i].z);
      const Vec3 v = x - ray.origin;
      EXPECT_LT((v - v.dot(ray.direction) * ray.direction).norm(), 1e-9);
      EXPECT_GT(v.dot(ray.direction), 0);
    }
  }
}

TEST(CameraTest, ProjectionMatrixAgreesWithProject) {
  const Camera c = boothCamera({});
  const Vec3 x(0.2, 0.1, 1.5);
  const Eigen::Vector3d h = c.projection() * x.homogeneous();
  EXPECT_NEAR((h.hnormalized() - c.project(x)).norm(), 0, 1e-9);
  EXPECT_NEAR((c.centre() - Vec3(0.01, -3.3, 1.3)).norm(), 0, 1e-12);
}

constexpr const char* kGood = R"({"schema": "bodybooth.cameras/1", "cameras": {"front": {
  "K": [[995.5, 0, 639.5], [0, 995.5, 479.5], [0, 0, 1]], "distortion": [0.01, 0, 0, 0, 0],
  "R": [[1, 0, 0], [0, 0, -1], [0, 1, 0]], "t": [0, 1.3, 3.3], "image_size": [1280, 960]}}})";

TEST(CameraFileTest, ReadsWhatCalibrateWrites) {
  const auto cams = camerasFromJson(kGood, "cameras.json");
  ASSERT_EQ(cams.size(), 1u);
  const Camera& c = cams.at("front");
  EXPECT_EQ(c.width, 1280);
  EXPECT_EQ(c.height, 960);
  EXPECT_DOUBLE_EQ(c.distortion[0], 0.01);
  EXPECT_NEAR((c.centre() - Vec3(0, -3.3, 1.3)).norm(), 0, 1e-12);
}

// A calibration's id is its cameras' digest: the same however the file is laid out, another
// for any other parameter.
TEST(CameraFileTest, TheCalibrationIdNamesTheParameters) {
  const std::string id = calibrationIdFromJson(kGood, "a");
  EXPECT_EQ(id.substr(0, 7), "sha256:");
  EXPECT_EQ(calibrationIdFromJson(nlohmann::json::parse(kGood).dump(2), "b"), id);
  std::string moved = kGood;
  moved.replace(moved.find("1.3, 3.3"), 8, "1.3, 3.4");
  EXPECT_NE(calibrationIdFromJson(moved, "c"), id);
  EXPECT_THROW(calibrationIdFromJson("{}", "d"), CameraFileError);
}

TEST(CameraFileTest, RejectsForeignAndMalformedFiles) {
  auto message = [](const std::string& text) {
    try {
      camerasFromJson(text, "cams.json");
    } catch (const CameraFileError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("{").find("cams.json: not JSON"), std::string::npos);
  EXPECT_NE(message(R"({"cameras": {"f": 1e999}})").find("cams.json: not JSON"), std::string::npos);
  EXPECT_NE(message(R"({"cameras": {}})").find("no \"schema\""), std::string::npos);
  EXPECT_NE(message(R"({"schema": "bodybooth.cameras/2", "cameras": {}})").find("expected"),
            std::string::npos);
  std::string bad_r = kGood;
  bad_r.replace(bad_r.find("[[1, 0, 0]"), 10, "[[2, 0, 0]");
  EXPECT_NE(message(bad_r).find("camera \"front\": R is not a rotation"), std::string::npos)
      << message(bad_r);
  std::string bad_k = kGood;
  bad_k.replace(bad_k.find("[0, 0, 1]]"), 9, "[0, 0]");
  EXPECT_NE(message(bad_k).find("K row 2"), std::string::npos) << message(bad_k);
  std::string no_size = kGood;
  no_size.replace(no_size.find("[1280, 960]"), 11, "[1280, -1]");
  EXPECT_NE(message(no_size).find("image_size must be positive"), std::string::npos);
  EXPECT_THROW(readCameras("/nonexistent/cameras.json"), CameraFileError);
}

}  // namespace
}  // namespace bodybooth::camera
