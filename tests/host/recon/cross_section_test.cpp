// Cross-section models: the superellipse touches the four tangent lines at their middles and
// its perimeter matches independent formulas; the thesis B-spline stays inside.
#include "host/recon/cross_section.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/support/reference_shapes.hpp"

namespace bodybooth::recon {
namespace {

double perimeter(const std::vector<Vec3>& ring) {
  double len = 0;
  for (size_t i = 0; i < ring.size(); ++i)
    len += (ring[i] - ring[(i + 1) % ring.size()]).norm();
  return len;
}

const std::array<Vec3, 4> kRect = {Vec3(-0.16, -0.12, 1), Vec3(0.16, -0.12, 1), Vec3(0.16, 0.12, 1),
                                   Vec3(-0.16, 0.12, 1)};

TEST(CrossSectionTest, EllipseInTheTangentRectangle) {
  const auto ring = crossSection(kRect, SectionModel::Superellipse, 2.0, 4000);
  EXPECT_NEAR(perimeter(ring), testing::ellipsePerimeter(0.16, 0.12), 1e-6);
  EXPECT_NEAR(superellipsePerimeter(0.16, 0.12, 2.0), testing::ellipsePerimeter(0.16, 0.12), 1e-6);
  for (const Vec3& p : ring)
    EXPECT_NEAR(std::pow(p.x() / 0.16, 2) + std::pow(p.y() / 0.12, 2), 1.0, 1e-9);
  // It touches each side at its middle: the first sample is the middle of C4C1.
  EXPECT_NEAR((ring[0] - Vec3(-0.16, 0, 1)).norm(), 0, 1e-12);
  EXPECT_NEAR((ring[1000] - Vec3(0, -0.12, 1)).norm(), 0, 1e-12);
}

TEST(CrossSectionTest, SuperellipseGrowsTowardsTheRectangle) {
  double last = 0;
  for (double n : {2.0, 2.2, 3.0, 6.0}) {
    const double p = perimeter(crossSection(kRect, SectionModel::Superellipse, n, 4000));
    EXPECT_GT(p, last);
    EXPECT_LT(p, 2 * (0.32 + 0.24));
    EXPECT_NEAR(p, superellipsePerimeter(0.16, 0.12, n), 1e-5);
    last = p;
  }
  // The points satisfy |x/a|ⁿ + |y/b|ⁿ = 1.
  for (const Vec3& p : crossSection(kRect, SectionModel::Superellipse, 2.5, 64))
    EXPECT_NEAR(std::pow(std::abs(p.x()) / 0.16, 2.5) + std::pow(std::abs(p.y()) / 0.12, 2.5), 1,
                1e-9);
}

TEST(CrossSectionTest, ThesisBSplineLiesInsideTheEllipse) {
  const auto spline = crossSection(kRect, SectionModel::ThesisBSpline, 2.0, 400);
  EXPECT_LT(perimeter(spline), testing::ellipsePerimeter(0.16, 0.12));
  // At the knot u = 1 the curve is at (C₂ + 4 C₃ + C₄) / 6: 2/3 of each half-width.
  EXPECT_NEAR((spline[100] - (kRect[1] + 4 * kRect[2] + kRect[3]) / 6).norm(), 0, 1e-12);
  EXPECT_NEAR((spline[100] - Vec3(0.16 * 2 / 3, 0.12 * 2 / 3, 1)).norm(), 0, 1e-12);
}

TEST(CrossSectionTest, OptionsAreChecked) {
  SectionOptions o;
  EXPECT_NO_THROW(o.check());
  o.torso_exponent = 1.0;
  EXPECT_THROW(o.check(), std::invalid_argument);
  o = {};
  o.points_per_ring = 30;
  EXPECT_THROW(o.check(), std::invalid_argument);
}

}  // namespace
}  // namespace bodybooth::recon
