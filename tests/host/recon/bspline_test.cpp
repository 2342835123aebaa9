#include "host/recon/bspline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace bodybooth::recon {
namespace {

std::vector<Vec3> randomRing(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i)
    p.emplace_back(u(rng), u(rng), u(rng));
  return p;
}

TEST(BSplineTest, DeBoorMatchesTheRecursiveBasis) {
  std::mt19937 rng(12);
  for (int n : {3, 4, 7, 12}) {
    const ClosedBSpline s(randomRing(rng, n));
    const auto knots = s.knots();
    const auto q = s.unrolled();
    for (double u = 0.0; u < n; u += 0.137) {
      Vec3 sum = Vec3::Zero();
      double weight = 0.0;
      for (size_t j = 0; j < q.size(); ++j) {
        const double b = basis(static_cast<int>(j), 4, u, knots);
        sum += b * q[j];
        weight += b;
      }
      EXPECT_NEAR(weight, 1.0, 1e-12) << "partition of unity at " << u;
      EXPECT_LT((s.at(u) - sum).norm(), 1e-12) << "n " << n << " u " << u;
    }
  }
}

TEST(BSplineTest, ClosedAndTwiceContinuouslyDifferentiableWhereItCloses) {
  std::mt19937 rng(3);
  const ClosedBSpline s(randomRing(rng, 6));
  const double h = 1e-4;
  EXPECT_LT((s.at(0.0) - s.at(6.0)).norm(), 1e-12);
  for (double u : {0.0, 1.0, 3.0}) {  // knots, including the seam
    const Vec3 d1_left = (s.at(u) - s.at(u - h)) / h;
    const Vec3 d1_right = (s.at(u + h) - s.at(u)) / h;
    EXPECT_LT((d1_left - d1_right).norm(), 1e-3);
    const Vec3 d2_left = (s.at(u) - 2 * s.at(u - h) + s.at(u - 2 * h)) / (h * h);
    const Vec3 d2_right = (s.at(u + 2 * h) - 2 * s.at(u + h) + s.at(u)) / (h * h);
    EXPECT_LT((d2_left - d2_right).norm(), 1e-2 * (1.0 + d2_left.norm()));
  }
}

TEST(BSplineTest, KnownValuesOfAUniformCubic) {
  // At a knot the uniform cubic is (P_{i} + 4 P_{i+1} + P_{i+2}) / 6.
  const ClosedBSpline s({{0, 0, 0}, {6, 0, 0}, {6, 6, 0}, {0, 6, 0}});
  EXPECT_LT((s.at(0.0) - Vec3(5, 1, 0)).norm(), 1e-12);
  EXPECT_LT((s.at(1.0) - Vec3(5, 5, 0)).norm(), 1e-12);
  EXPECT_EQ(s.sample(8).size(), 32u);
  EXPECT_THROW(ClosedBSpline({{0, 0, 0}, {1, 0, 0}}), std::invalid_argument);
}

}  // namespace
}  // namespace bodybooth::recon
