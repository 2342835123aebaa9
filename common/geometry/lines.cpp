#include "common/geometry/lines.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace bodybooth::geom {
namespace {
constexpr double kTiny = 1e-12;
}

Eigen::Vector3d homogeneous(const Vec2& p) {
  return {p.x(), p.y(), 1.0};
}
Eigen::Vector4d homogeneous(const Vec3& p) {
  return {p.x(), p.y(), p.z(), 1.0};
}

std::optional<Vec2> euclidean(const Eigen::Vector3d& h) {
  if (std::abs(h.z()) < kTiny) {
    return std::nullopt;
  }
  return Vec2(h.x() / h.z(), h.y() / h.z());
}

std::optional<Vec3> euclidean(const Eigen::Vector4d& h) {
  if (std::abs(h.w()) < kTiny) {
    return std::nullopt;
  }
  return Vec3(h.head<3>() / h.w());
}

std::optional<Line3> Line3::through(const Vec3& p1, const Vec3& p2) {
  const Vec3 delta = p2 - p1;
  const double length = delta.norm();
  if (length < kTiny) {
    return std::nullopt;
  }
  const Vec3 n = delta / length;  // (2.1.2)
  return Line3{n, p1.cross(n)};   // (2.1.3)
}

std::optional<Plane> Plane::through(const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  const Vec3 normal = (p2 - p1).cross(p3 - p1);
  const double length = normal.norm();
  if (length < kTiny) {
    return std::nullopt;
  }
  const Vec3 n = normal / length;
  return Plane{n, n.dot(p1)};
}

Plane Plane::fromPointNormal(const Vec3& p, const Vec3& normal) {
  const Vec3 n = normal.normalized();
  return Plane{n, n.dot(p)};
}

std::optional<LineIntersection2> intersectLines(const Vec2& p1, const Vec2& p2, const Vec2& p3,
                                                const Vec2& p4) {
  const double denom =
      (p4.y() - p3.y()) * (p2.x() - p1.x()) - (p4.x() - p3.x()) * (p2.y() - p1.y());
  const double scale = (p2 - p1).norm() * (p4 - p3).norm();
  if (scale < kTiny || std::abs(denom) < kTiny * scale) {
    return std::nullopt;
  }
  const double ua =
      ((p4.x() - p3.x()) * (p1.y() - p3.y()) - (p4.y() - p3.y()) * (p1.x() - p3.x())) / denom;
  const double ub =
      ((p2.x() - p1.x()) * (p1.y() - p3.y()) - (p2.y() - p1.y()) * (p1.x() - p3.x())) / denom;
  return LineIntersection2{p1 + ua * (p2 - p1), ua, ub};
}

std::optional<ClosestPoints> closestPoints(const Vec3& p1, const Vec3& p2, const Vec3& p3,
                                           const Vec3& p4) {
  // Minimise ‖P1 + ua Δ12 − P3 − ub Δ34‖² (2.1.14). Setting both partial derivatives to
  // zero gives the 2×2 normal equations of (2.1.15), with the sign of ub folded into the
  // off-diagonal terms so that ub positions the point on P3P4 itself.
  const Vec3 d12 = p2 - p1;
  const Vec3 d34 = p4 - p3;
  const Vec3 d31 = p1 - p3;
  Eigen::Matrix2d a;
  a << d12.dot(d12), -d12.dot(d34), -d12.dot(d34), d34.dot(d34);
  const Eigen::Vector2d b(-d31.dot(d12), d31.dot(d34));
  const double det = a.determinant();
  if (std::abs(det) < kTiny * a(0, 0) * a(1, 1) || a(0, 0) < kTiny || a(1, 1) < kTiny) {
    return std::nullopt;
  }
  const Eigen::Vector2d u = a.inverse() * b;
  return ClosestPoints{p1 + u(0) * d12, p3 + u(1) * d34, u(0), u(1)};
}

std::optional<LinePlaneIntersection> intersectLinePlane(const Plane& plane, const Vec3& x1,
                                                        const Vec3& x2) {
  // (2.1.17) with the plane as ax + by + cz + d' = 0, d' = −d.
  const double denom = plane.n.dot(x1 - x2);
  if (std::abs(denom) < kTiny * std::max(1.0, (x1 - x2).norm())) {
    return std::nullopt;
  }
  const double u = (plane.n.dot(x1) - plane.d) / denom;
  return LinePlaneIntersection{x1 + u * (x2 - x1), u};
}

}  // namespace bodybooth::geom
