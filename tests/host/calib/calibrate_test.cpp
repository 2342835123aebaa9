#include "host/calib/calibrate.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace bodybooth::calib {
namespace {
namespace fs = std::filesystem;

const fs::path kSample = BODYBOOTH_SAMPLE_DIR;

nlohmann::json sampleJson(const char* file) {
  std::ifstream in(kSample / "calib" / file);
  return nlohmann::json::parse(in);
}

class SampleCalibrationTest : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    if (!fs::exists(kSample / "calib" / "cube_marks.json"))
      GTEST_SKIP() << "no sample booth";
  }
};

TEST_P(SampleCalibrationTest, FindsIdentifiesAndCalibrates) {
  const std::string camera = GetParam();
  const Cube cube = loadCube(kSample / "calib" / "cube_marks.json");
  const cv::Mat image = cv::imread((kSample / "images" / ("cube_" + camera + ".jpg")).string());
  const auto detected = detectMarks(image, MarkOptions{}, "cube_" + camera);
  ASSERT_EQ(detected.size(), 24u);
  const auto marks = identifyMarks(detected, cube, camera, "cube_" + camera);
  // Every mark is identified as the cube mark whose projection it is.
  const nlohmann::json truth = sampleJson("cube_marks.json");
  double sum_error = 0;
  for (const IdentifiedMark& m : marks) {
    const auto& p = truth["marks"][m.mark->id]["projection"][camera];
    const double e = std::hypot(m.pixel.x - p[0].get<double>(), m.pixel.y - p[1].get<double>());
    EXPECT_LT(e, 0.5) << m.mark->name;
    sum_error += e;
  }
  const double mean_error = sum_error / static_cast<double>(marks.size());
  std::printf("%s: marks %.3f px from their true projections on average\n", camera.c_str(),
              mean_error);
  EXPECT_LT(mean_error, 0.2);
  const CameraCalibration c = calibrateCamera(camera, marks, image.size());
  const nlohmann::json cams = sampleJson("cameras.json")["cameras"][camera];
  const double f_true = cams["K"][0][0];
  const Eigen::Vector3d centre_true(cams["center_world"][0], cams["center_world"][1],
                                    cams["center_world"][2]);
  const double centre_error_mm = 1000.0 * (c.centre_world - centre_true).norm();
  const double f_error = (c.k(0, 0) - f_true) / f_true;
  std::printf(
      "%s: RMS %.3f px, f %.2f px (%+.2f %%), centre %.1f mm off; OpenCV check f %.2f, "
      "centre %.1f mm off\n",
      camera.c_str(), c.rms_px, c.k(0, 0), 100 * f_error, centre_error_mm, c.opencv_f_px,
      1000.0 * (c.opencv_centre_world - centre_true).norm());
  EXPECT_LE(c.rms_px, 0.5);
  EXPECT_LE(std::abs(f_error), 0.01);
  // One 0.5 m cube at 3.3 m couples focal length and distance: this is the bound that holds
  // least easily (the front camera: 23 mm, see docs/accuracy.md).
  EXPECT_LE(centre_error_mm, 25.0);
  EXPECT_EQ(c.residuals.size(), 24u);
  const auto json = nlohmann::json::parse(camerasJson({c}));
  EXPECT_EQ(json["schema"], "bodybooth.cameras/1");
  EXPECT_EQ(json["cameras"][camera]["residuals_px"].size(), 24u);
}

INSTANTIATE_TEST_SUITE_P(Cameras, SampleCalibrationTest, ::testing::Values("front", "side"));

TEST(TsaiLinearTest, RecoversAKnownCameraExactlyFromNoiseFreeMarks) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-1.5, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d t(0.05, 1.2, 3.4);
  const double f = 1200.0;
  const cv::Point2d c(639.5, 479.5);
  std::vector<cv::Point3d> world;
  std::vector<cv::Point2d> pixels;
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d x(u(rng), u(rng), 1.0 + u(rng));
    const Eigen::Vector3d q = r * x + t;
    world.emplace_back(x.x(), x.y(), x.z());
    pixels.emplace_back(c.x + f * q.x() / q.z(), c.y + f * q.y() / q.z());
  }
  const TsaiLinear l = tsaiLinear(world, pixels, c);
  EXPECT_NEAR(l.f_px, f, 1e-6 * f);
  EXPECT_NEAR(l.sx, 1.0, 1e-9);
  EXPECT_TRUE(l.r.isApprox(r, 1e-9));
  EXPECT_TRUE(l.t.isApprox(t, 1e-9));
  world.resize(5);
  pixels.resize(5);
  EXPECT_THROW(tsaiLinear(world, pixels, c), CalibrationError);
}

class BadCalibrationInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kSample / "calib" / "cube_marks.json"))
      GTEST_SKIP() << "no sample booth";
    cube_ = loadCube(kSample / "calib" / "cube_marks.json");
    image_ = cv::imread((kSample / "images" / "cube_front.jpg").string());
  }
  std::string errorOf(const cv::Mat& image) {
    try {
      identifyMarks(detectMarks(image, MarkOptions{}, "front.jpg"), cube_, "front", "front.jpg");
    } catch (const CalibrationError& e) {
      return e.what();
    }
    return "";
  }
  Cube cube_;
  cv::Mat image_;
};

TEST_F(BadCalibrationInputTest, CoveredMarksAreCountedAndNamed) {
  cv::Mat covered = image_.clone();
  const nlohmann::json truth = sampleJson("cube_marks.json");
  for (int id : {0, 5, 13}) {
    const auto& p = truth["marks"][id]["projection"]["front"];
    cv::circle(
        covered,
        cv::Point(static_cast<int>(p[0].get<double>()), static_cast<int>(p[1].get<double>())), 9,
        cv::Scalar(225, 230, 228), cv::FILLED);
  }
  const std::string e = errorOf(covered);
  EXPECT_NE(e.find("front.jpg: found 21 marks, but the cube shows 24"), std::string::npos) << e;
}

TEST_F(BadCalibrationInputTest, NoCubeInTheImage) {
  const cv::Mat plate = cv::imread((kSample / "images" / "background_front.jpg").string());
  // The empty booth has bright, colourless patches, but none with marks.
  EXPECT_NE(errorOf(plate).find("front.jpg: found 0 marks"), std::string::npos) << errorOf(plate);
  EXPECT_THROW(detectMarks(cv::Mat(), MarkOptions{}, "x"), CalibrationError);
}

TEST_F(BadCalibrationInputTest, MalformedCubeFiles) {
  const fs::path dir = fs::temp_directory_path() / ("bodybooth-cube-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto write = [&](const std::string& text) {
    std::ofstream(dir / "cube.json") << text;
    try {
      loadCube(dir / "cube.json");
    } catch (const CalibrationError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(write("{").find("not valid JSON"), std::string::npos);
  EXPECT_NE(write("{\"marks\": [1e999]}").find("not valid JSON"), std::string::npos);
  EXPECT_NE(write("{\"marks\": 3}").find("marks: missing or not a list"), std::string::npos);
  EXPECT_NE(write("{\"marks\": [{\"id\": 1}]}").find("marks[0]: malformed mark"),
            std::string::npos);
  EXPECT_NE(write("{\"marks\": []}").find("calibration needs at least 6"), std::string::npos);
  EXPECT_THROW(loadCube(dir / "missing.json"), CalibrationError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace bodybooth::calib
