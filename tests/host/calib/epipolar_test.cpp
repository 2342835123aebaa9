#include "host/calib/epipolar.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <random>

namespace bodybooth::calib {
namespace {

Mat34 camera(const Eigen::Matrix3d& k, const Eigen::Matrix3d& r, const Eigen::Vector3d& centre) {
  Mat34 p;
  p.leftCols<3>() = r;
  p.col(3) = -r * centre;
  return k * p;
}

Eigen::Vector2d project(const Mat34& p, const Eigen::Vector3d& x) {
  return (p * x.homogeneous()).hnormalized();
}

// The booth's two cameras, from the sample's calibration file.
std::pair<Mat34, Mat34> sampleCameras() {
  std::ifstream in(std::string(BODYBOOTH_SAMPLE_DIR) + "/calib/cameras.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  std::pair<Mat34, Mat34> out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      out.first(r, c) = j["cameras"]["front"]["P"][r][c];
      out.second(r, c) = j["cameras"]["side"]["P"][r][c];
    }
  }
  return out;
}

TEST(EpipolarTest, CorrespondingPointsSatisfyTheConstraint) {
  std::mt19937 rng(61);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3d k;
  k << 995.5, 0, 639.5, 0, 995.5, 479.5, 0, 0, 1;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d r1 =
        Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
            .toRotationMatrix();
    const Eigen::Matrix3d r2 =
        Eigen::AngleAxisd(1.57 + 0.2 * u(rng), Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Mat34 p1 = camera(k, r1, Eigen::Vector3d(u(rng), u(rng), -3.0 + u(rng)));
    const Mat34 p2 = camera(k, r2, Eigen::Vector3d(-3.0 + u(rng), u(rng), u(rng)));
    const Eigen::Matrix3d f = fundamentalMatrix(p1, p2);
    EXPECT_NEAR(f.norm(), 1.0, 1e-12);
    EXPECT_NEAR(f.determinant(), 0.0, 1e-9);
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d x(0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng));
      const Eigen::Vector2d x1 = project(p1, x), x2 = project(p2, x);
      EXPECT_LT(epipolarDistance(f, x1, x2), 1e-6) << trial;
    }
    // Every epipolar line passes through the epipole.
    const Eigen::Vector2d e2 = epipole(p1, p2);
    EXPECT_NEAR(epipolarLine(f, {100.0, 200.0}).dot(e2.homogeneous()), 0.0, 1e-6 * e2.norm());
  }
}

TEST(EpipolarTest, MatchesOpenCvsEightPointEstimateOnTheBoothCameras) {
  const auto [p1, p2] = sampleCameras();
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  std::vector<cv::Point2d> a, b;
  for (int i = 0; i < 60; ++i) {
    const Eigen::Vector3d x(u(rng), u(rng), 1.0 + 2.0 * u(rng));
    const Eigen::Vector2d x1 = project(p1, x), x2 = project(p2, x);
    a.emplace_back(x1.x(), x1.y());
    b.emplace_back(x2.x(), x2.y());
  }
  const cv::Mat cv_f = cv::findFundamentalMat(a, b, cv::FM_8POINT);
  ASSERT_EQ(cv_f.rows, 3);
  Eigen::Matrix3d theirs;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      theirs(r, c) = cv_f.at<double>(r, c);
  theirs /= theirs.norm();
  const Eigen::Matrix3d ours = fundamentalMatrix(p1, p2);
  // Equal up to sign.
  const double diff = std::min((ours - theirs).norm(), (ours + theirs).norm());
  EXPECT_LT(diff, 1e-6) << ours << "\n" << theirs;
}

TEST(EpipolarTest, OpticalCentreIsTheNullVector) {
  const auto [p1, p2] = sampleCameras();
  const Eigen::Vector4d o = opticalCentre(p1);
  EXPECT_LT((p1 * o).norm(), 1e-9);
  EXPECT_NEAR(o.y(), -3.30, 1e-6);  // the booth's front camera stands 3.3 m in front
  EXPECT_TRUE((p1 * pseudoInverse(p1)).isIdentity(1e-9));
}

}  // namespace
}  // namespace bodybooth::calib
