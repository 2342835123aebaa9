#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "common/geometry/lines.hpp"
#include "common/geometry/rotation.hpp"

namespace bodybooth::geom {
namespace {

class GeometryTest : public ::testing::Test {
 protected:
  std::mt19937 rng_{20050401};
  std::uniform_real_distribution<double> uniform_{-5.0, 5.0};
  Vec3 randomVec3() { return {uniform_(rng_), uniform_(rng_), uniform_(rng_)}; }
  Vec2 randomVec2() { return {uniform_(rng_), uniform_(rng_)}; }
};

TEST_F(GeometryTest, HomogeneousRoundTrip) {
  const Vec3 p(1.5, -2.0, 3.25);
  EXPECT_TRUE(euclidean(Eigen::Vector4d(2.0 * homogeneous(p)))->isApprox(p));
  EXPECT_FALSE(euclidean(Eigen::Vector3d(1.0, 2.0, 0.0)).has_value());
}

TEST_F(GeometryTest, LineMomentIsIndependentOfThePoint) {
  for (int i = 0; i < 100; ++i) {
    const Vec3 a = randomVec3();
    const Vec3 b = randomVec3();
    const Line3 l = *Line3::through(a, b);
    const Vec3 c = a + 0.37 * (b - a);
    EXPECT_LT((c.cross(l.n) - l.m).norm(), 1e-12);  // (2.1.4)
    EXPECT_LT(l.distance(c), 1e-12);
    EXPECT_LT(l.distance(l.pointNearestOrigin()), 1e-12);
    EXPECT_NEAR(l.pointNearestOrigin().dot(l.n), 0.0, 1e-12);
  }
  EXPECT_FALSE(Line3::through(Vec3::Ones(), Vec3::Ones()).has_value());
}

TEST_F(GeometryTest, LineIntersection2MatchesHomogeneousCrossProduct) {
  for (int i = 0; i < 200; ++i) {
    const Vec2 p1 = randomVec2(), p2 = randomVec2(), p3 = randomVec2(), p4 = randomVec2();
    const auto x = intersectLines(p1, p2, p3, p4);
    // Independent: the homogeneous intersection l1 × l2 with l = P × Q.
    const Eigen::Vector3d l1 = homogeneous(p1).cross(homogeneous(p2));
    const Eigen::Vector3d l2 = homogeneous(p3).cross(homogeneous(p4));
    const auto h = euclidean(Eigen::Vector3d(l1.cross(l2)));
    ASSERT_TRUE(x.has_value());
    ASSERT_TRUE(h.has_value());
    EXPECT_LT((x->point - *h).norm(), 1e-8 * (1.0 + h->norm()));
    EXPECT_LT((p3 + x->ub * (p4 - p3) - x->point).norm(), 1e-8 * (1.0 + h->norm()));
  }
}

TEST_F(GeometryTest, ParallelLinesHaveNoIntersection) {
  EXPECT_FALSE(intersectLines({0, 0}, {1, 1}, {0, 1}, {2, 3}).has_value());
  EXPECT_FALSE(closestPoints({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {3, 1, 0}).has_value());
  const Plane xy{{0, 0, 1}, 0.0};
  EXPECT_FALSE(intersectLinePlane(xy, {0, 0, 1}, {1, 0, 1}).has_value());
  EXPECT_FALSE(intersectLinePlane(xy, {0, 0, 0}, {1, 0, 0}).has_value());  // in the plane
}

TEST_F(GeometryTest, ClosestPointsAgreeWithBruteForce) {
  for (int i = 0; i < 50; ++i) {
    const Vec3 p1 = randomVec3(), p2 = randomVec3(), p3 = randomVec3(), p4 = randomVec3();
    const auto cp = closestPoints(p1, p2, p3, p4);
    ASSERT_TRUE(cp.has_value());
    // The connecting segment is perpendicular to both lines.
    EXPECT_NEAR((cp->onA - cp->onB).dot(p2 - p1), 0.0, 1e-9);
    EXPECT_NEAR((cp->onA - cp->onB).dot(p4 - p3), 0.0, 1e-9);
    // No sampled pair of points is closer.
    double best = 1e18;
    for (double ua = -3; ua <= 4; ua += 0.01) {
      const Vec3 a = p1 + ua * (p2 - p1);
      // For a fixed a the nearest point on line B is its projection.
      const Vec3 d = (p4 - p3).normalized();
      const Vec3 b = p3 + d * (a - p3).dot(d);
      best = std::min(best, (a - b).norm());
    }
    EXPECT_LE(cp->gap(), best + 1e-9);
    EXPECT_NEAR(cp->gap(), best, 0.05);
  }
}

TEST_F(GeometryTest, IntersectingLinesMeetAtTheirMidpoint) {
  const auto cp = closestPoints({0, 0, 0}, {2, 2, 2}, {0, 2, 0}, {2, 0, 2});
  ASSERT_TRUE(cp.has_value());
  EXPECT_TRUE(cp->midpoint().isApprox(Vec3(1, 1, 1)));
  EXPECT_NEAR(cp->gap(), 0.0, 1e-12);
}

TEST_F(GeometryTest, LinePlaneIntersectionLiesOnBoth) {
  for (int i = 0; i < 100; ++i) {
    const auto plane = Plane::through(randomVec3(), randomVec3(), randomVec3());
    ASSERT_TRUE(plane.has_value());
    const Vec3 x1 = randomVec3(), x2 = randomVec3();
    const auto x = intersectLinePlane(*plane, x1, x2);
    ASSERT_TRUE(x.has_value());
    EXPECT_NEAR(plane->signedDistance(x->point), 0.0, 1e-8);
    EXPECT_LT(Line3::through(x1, x2)->distance(x->point), 1e-8 * (1 + x->point.norm()));
  }
  EXPECT_FALSE(Plane::through({0, 0, 0}, {1, 1, 1}, {2, 2, 2}).has_value());
}

TEST_F(GeometryTest, EulerZYXMatchesEigenAngleAxisComposition) {
  for (int i = 0; i < 50; ++i) {
    const double a = uniform_(rng_), b = uniform_(rng_), g = uniform_(rng_);
    const Eigen::Matrix3d expected = (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(g, Eigen::Vector3d::UnitX()))
                                         .toRotationMatrix();
    EXPECT_TRUE(eulerZYX(a, b, g).isApprox(expected, 1e-12));
  }
}

TEST_F(GeometryTest, RodriguesMatchesAngleAxisAndIsARotation) {
  for (int i = 0; i < 100; ++i) {
    const Vec3 axis = randomVec3();
    const double theta = uniform_(rng_);
    const Eigen::Matrix3d r = rodrigues(axis, theta);
    EXPECT_TRUE(r.isApprox(Eigen::AngleAxisd(theta, axis.normalized()).toRotationMatrix(), 1e-12));
    EXPECT_TRUE((r * r.transpose()).isIdentity(1e-12));
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  }
  EXPECT_TRUE(rodrigues({0, 0, 1}, 0.0).isIdentity());
}

TEST_F(GeometryTest, TwistExponentialMatchesMatrixExponential) {
  for (int i = 0; i < 50; ++i) {
    Twist xi{randomVec3(), randomVec3().normalized()};
    const double theta = uniform_(rng_);
    const Eigen::Matrix4d expected = (xi.hat() * theta).exp();
    EXPECT_TRUE(twistExp(xi, theta).isApprox(expected, 1e-9)) << twistExp(xi, theta) << "\n"
                                                              << expected;
  }
  const Twist translation{{1, 2, 3}, Vec3::Zero()};
  const Vec3 moved = twistExp(translation, 2.0).topRightCorner<3, 1>();
  EXPECT_TRUE(moved.isApprox(Vec3(2, 4, 6)));
}

TEST_F(GeometryTest, RotationAboutLineMatchesRevoluteTwistAndDirectFormula) {
  for (int i = 0; i < 50; ++i) {
    const Vec3 q = randomVec3();
    const Vec3 axis = randomVec3().normalized();
    const double theta = uniform_(rng_);
    const Line3 line = *Line3::through(q, q + axis);
    const Eigen::Matrix4d m = rotationAboutLine(line, theta);
    EXPECT_TRUE(m.isApprox(twistExp(Twist::revolute(axis, q), theta), 1e-9));
    const Vec3 p = randomVec3();
    const Vec3 expected = q + Eigen::AngleAxisd(theta, axis).toRotationMatrix() * (p - q);
    EXPECT_TRUE(transformPoint(m, p).isApprox(expected, 1e-9));
    EXPECT_TRUE(transformPoint(m, q).isApprox(q, 1e-9));  // points on the axis stay
  }
}

}  // namespace
}  // namespace bodybooth::geom
