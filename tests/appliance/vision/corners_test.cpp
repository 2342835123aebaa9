#include "appliance/vision/corners.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <opencv2/imgproc.hpp>

namespace bodybooth::vision {
namespace {

// Points every 1 px along a closed polygon.
std::vector<cv::Point2d> densePolygon(const std::vector<cv::Point2d>& vertices) {
  std::vector<cv::Point2d> out;
  for (size_t i = 0; i < vertices.size(); ++i) {
    const cv::Point2d a = vertices[i];
    const cv::Point2d b = vertices[(i + 1) % vertices.size()];
    const int n = static_cast<int>(std::ceil(cv::norm(b - a)));
    for (int k = 0; k < n; ++k)
      out.push_back(a + (b - a) * (double(k) / n));
  }
  return out;
}

TEST(CornersTest, SquareHasFourRightAngles) {
  const auto curve = densePolygon({{0, 0}, {100, 0}, {100, 100}, {0, 100}});
  CornerOptions o;
  o.t_arm = 15;
  o.t_d = 2;
  o.t_angle_deg = 120;
  const auto corners = detectCorners(curve, true, o);
  ASSERT_EQ(corners.size(), 4u);
  for (const Corner& c : corners) {
    EXPECT_NEAR(c.angle_deg, 90.0, 0.5);
    EXPECT_TRUE((c.point.x == 0 || c.point.x == 100) && (c.point.y == 0 || c.point.y == 100))
        << c.point.x << "," << c.point.y;
  }
}

// A V sampled at whole x, y = 0.8 |x − apex|: its corner point is the nearest sample, its
// vertex lies on the polyline between the samples, within 0.15 px of the apex's x.
TEST(CornersTest, TheVertexLiesBetweenTheSamples) {
  CornerOptions o;
  o.t_arm = 15;
  o.t_d = 2;
  o.t_angle_deg = 150;
  for (const double apex : {50.0, 50.2, 50.4, 49.7}) {
    std::vector<cv::Point2d> curve;
    for (int x = 0; x <= 100; ++x)
      curve.emplace_back(x, 0.8 * std::abs(x - apex));
    const auto corners = detectCorners(curve, false, o);
    ASSERT_EQ(corners.size(), 1u) << apex;
    const Corner& c = corners.front();
    EXPECT_EQ(c.point.x, std::round(apex));
    EXPECT_LE(std::abs(c.vertex.x - apex), std::abs(c.point.x - apex)) << apex;
    EXPECT_LT(std::abs(c.vertex.x - apex), 0.15) << apex << ": vertex " << c.vertex.x;
    // On the polyline: between the two samples around it.
    const double x0 = std::floor(c.vertex.x);
    const double y0 = 0.8 * std::abs(x0 - apex);
    const double y1 = 0.8 * std::abs(x0 + 1 - apex);
    EXPECT_NEAR(c.vertex.y, y0 + (c.vertex.x - x0) * (y1 - y0), 1e-9) << apex;
  }
}

// The vertex refines the corner's point within the pixel grid: it stays within half a pixel's
// diagonal of it. A skeleton chain bridges its gaps with one long step, and a bend can fall in
// a gap (here the V's apex, mid-gap); the parabola's half-step would then carry the vertex
// half the gap along the bridge, where another corner may lie beyond.
TEST(CornersTest, TheVertexStaysWithinAPixelOfItsPointBesideAGap) {
  CornerOptions o;
  o.t_arm = 15;
  o.t_d = 2;
  o.t_angle_deg = 150;
  for (const int gap : {4, 12, 14}) {
    std::vector<cv::Point2d> curve;
    for (int x = 0; x <= 100; ++x) {
      if (x <= 50 || x >= 50 + gap)
        curve.emplace_back(x, 0.8 * std::abs(x - (50 + 0.5 * gap)));
    }
    const auto corners = detectCorners(curve, false, o);
    ASSERT_EQ(corners.size(), 1u) << gap;
    const Corner& c = corners.front();
    EXPECT_LE(cv::norm(c.vertex - c.point), 0.75)
        << "gap " << gap << ": vertex " << c.vertex.x << " beside point " << c.point.x;
  }
}

// The boundary of a digitised disc of radius r, as pixel centres (8-connected, traced).
std::vector<cv::Point2d> digitisedCircle(double r, cv::Point2d c) {
  cv::Mat m = cv::Mat::zeros(static_cast<int>(2 * c.y), static_cast<int>(2 * c.x), CV_8UC1);
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < m.cols; ++x)
      m.at<uint8_t>(y, x) = std::hypot(x - c.x, y - c.y) <= r ? 255 : 0;
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  return toDouble(contours.at(0));
}

// On a circle of radius R an inscribed triangle with arms t opens 180° − 2 asin(t / 2R). The
// arms end exactly t_arm from the point, not at the next pixel beyond, so the angle follows
// t_arm smoothly (no step of a pixel's worth) and the closed form within the grid's noise.
TEST(CornersTest, TheOpeningAngleFollowsTArmSmoothly) {
  const double r = 60.0;
  const auto curve = smoothClosedCurve(digitisedCircle(r, {80.3, 80.6}), 1.0);
  CornerOptions o;
  o.t_d = 3;
  double previous = 180.0;
  for (double t = 15.0; t <= 25.0; t += 0.25) {
    o.t_arm = t;
    const std::vector<double> angles = openingAngles(curve, true, o);
    double mean = 0.0;
    for (double a : angles)
      mean += a / static_cast<double>(angles.size());
    const double exact = 180.0 - 2.0 * std::asin(t / (2.0 * r)) * 180.0 / std::numbers::pi;
    EXPECT_NEAR(mean, exact, 0.3) << "t_arm " << t;
    EXPECT_LT(mean, previous) << "t_arm " << t;
    if (t > 15.0) {
      EXPECT_LT(previous - mean, 0.5) << "t_arm " << t << ": a step";
    }
    previous = mean;
  }
}

// Smoothing takes the staircase out of a pixel boundary: the digitised circle's points come
// nearer the circle (a Gaussian of σ = 1 shrinks a curve of radius R by only σ² / 2R =
// 0.01 px here), and the opening angles along it scatter less.
TEST(CornersTest, SmoothingTakesOutThePixelStaircase) {
  const double r = 50.0;
  const cv::Point2d c(70.4, 70.7);
  const auto raw = digitisedCircle(r, c);
  EXPECT_EQ(smoothClosedCurve(raw, 0.0), raw);
  const auto smooth = smoothClosedCurve(raw, 1.0);
  ASSERT_EQ(smooth.size(), raw.size());
  auto radial_rms = [&](const std::vector<cv::Point2d>& pts, double radius) {
    double sum = 0.0;
    for (const auto& p : pts)
      sum += std::pow(cv::norm(p - c) - radius, 2);
    return std::sqrt(sum / static_cast<double>(pts.size()));
  };
  // Pixel centres inside the disc lie up to a pixel inside it: about half a pixel in.
  EXPECT_LT(radial_rms(smooth, r - 0.5), radial_rms(raw, r - 0.5));
  CornerOptions o;
  o.t_arm = 15;
  o.t_d = 3;
  auto scatter = [&](const std::vector<cv::Point2d>& pts) {  // standard deviation
    const std::vector<double> a = openingAngles(pts, true, o);
    const double n = static_cast<double>(a.size());
    const double mean = std::accumulate(a.begin(), a.end(), 0.0) / n;
    double sum = 0.0;
    for (double v : a)
      sum += (v - mean) * (v - mean);
    return std::sqrt(sum / n);
  };
  std::printf("opening angles' scatter: %.2f° raw, %.2f° smoothed\n", scatter(raw),
              scatter(smooth));
  EXPECT_LT(scatter(smooth), 0.6 * scatter(raw));
}

TEST(CornersTest, TriangleAnglesAndConcavity) {
  // An arrow-head: convex tip of 2·atan(40/100) and a concave notch.
  const std::vector<cv::Point2d> v = {{0, 0}, {100, 40}, {0, 80}, {40, 40}};
  const auto curve = densePolygon(v);
  CornerOptions o;
  o.t_arm = 15;
  o.t_d = 2;
  o.t_angle_deg = 170;
  const auto corners = detectCorners(curve, true, o);
  const int orientation = signedAreaOnScreen(curve) > 0 ? 1 : -1;
  bool tip = false, notch = false;
  for (const Corner& c : corners) {
    if (cv::norm(c.point - cv::Point2d(100, 40)) < 1.5) {
      tip = true;
      EXPECT_NEAR(c.angle_deg, 2 * std::atan(40.0 / 100.0) * 180 / std::numbers::pi, 1.0);
      EXPECT_EQ(c.turn, orientation);
      EXPECT_LT(c.bisector.x, -0.9);  // into the region, back along the arrow
    }
    if (cv::norm(c.point - cv::Point2d(40, 40)) < 1.5) {
      notch = true;
      EXPECT_NE(c.turn, orientation);
      EXPECT_LT(c.bisector.x, -0.9);  // into the background
    }
  }
  EXPECT_TRUE(tip);
  EXPECT_TRUE(notch);
}

TEST(CornersTest, FalseTriangleRuleRejectsABump) {
  // A straight line with a narrow spike: with long arms the triangle at the base would be
  // sharp, but the spike lies farther than T_d from the arms.
  std::vector<cv::Point2d> curve;
  for (int x = 0; x <= 200; ++x)
    curve.emplace_back(x, 0);
  std::vector<cv::Point2d> spiked = curve;
  for (int y = 1; y <= 10; ++y)
    spiked.insert(spiked.begin() + 101, cv::Point2d(100, y));
  CornerOptions o;
  o.t_arm = 30;
  o.t_d = 3;
  o.t_angle_deg = 175;
  EXPECT_TRUE(detectCorners(curve, false, o).empty());
  const auto angles = openingAngles(spiked, false, o);
  EXPECT_EQ(angles[95], 180.0);  // the spike is inside the arm: no triangle
}

TEST(CornersTest, OpenCurveHasNoTrianglesAtItsEnds) {
  std::vector<cv::Point2d> curve;
  for (int x = 0; x <= 50; ++x)
    curve.emplace_back(x, 0);
  for (int y = 1; y <= 50; ++y)
    curve.emplace_back(50, y);
  CornerOptions o;
  o.t_arm = 10;
  o.t_angle_deg = 120;
  const auto angles = openingAngles(curve, false, o);
  EXPECT_EQ(angles.front(), 180.0);
  EXPECT_EQ(angles.back(), 180.0);
  const auto corners = detectCorners(curve, false, o);
  ASSERT_EQ(corners.size(), 1u);
  EXPECT_EQ(corners[0].point, cv::Point2d(50, 0));
}

}  // namespace
}  // namespace bodybooth::vision
