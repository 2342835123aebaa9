// Points, lines and planes of thesis §2.1 and their intersections (2.1.12–2.1.17).
//
// Lines in 3D are kept in the implicit form L = (n, m) of (2.1.2)–(2.1.3): n the unit
// direction, m = P × n the moment. Planes are (n, d) with unit normal n and Hessian
// distance d, so a point P is on the plane iff n·P − d = 0 (2.1.6). All functions are
// pure and thread-safe; units are whatever the caller's points are in.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

namespace bodybooth::geom {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

// (x, y) → (x, y, 1) and (x, y, z) → (x, y, z, 1).
Eigen::Vector3d homogeneous(const Vec2& p);
Eigen::Vector4d homogeneous(const Vec3& p);
// Inverse of homogeneous(); nullopt for a point at infinity (|w| below 1e-12).
std::optional<Vec2> euclidean(const Eigen::Vector3d& h);
std::optional<Vec3> euclidean(const Eigen::Vector4d& h);

// A 3D line as direction and moment, L = (n, m).
struct Line3 {
  Vec3 n;  // unit direction
  Vec3 m;  // moment, P × n for any point P on the line

  // Line through two distinct points; nullopt when they coincide.
  static std::optional<Line3> through(const Vec3& p1, const Vec3& p2);
  // The point of the line closest to the origin, n × m.
  Vec3 pointNearestOrigin() const { return n.cross(m); }
  // Distance of p from the line, ‖p × n − m‖ (zero iff incident, 2.1.4).
  double distance(const Vec3& p) const { return (p.cross(n) - m).norm(); }
};

// A plane (n, d): n·P = d, ‖n‖ = 1.
struct Plane {
  Vec3 n;
  double d = 0.0;

  // Plane through three points; nullopt when they are collinear.
  static std::optional<Plane> through(const Vec3& p1, const Vec3& p2, const Vec3& p3);
  // Plane with the given normal (normalised here) through point p.
  static Plane fromPointNormal(const Vec3& p, const Vec3& normal);
  double signedDistance(const Vec3& p) const { return n.dot(p) - d; }
};

// Intersection of the 2D lines P1P2 and P3P4 (2.1.12–2.1.13).
struct LineIntersection2 {
  Vec2 point;
  double ua = 0.0;  // position on P1P2: point = P1 + ua (P2 − P1)
  double ub = 0.0;  // position on P3P4
};
// nullopt when the lines are parallel (or a pair of points coincides).
std::optional<LineIntersection2> intersectLines(const Vec2& p1, const Vec2& p2, const Vec2& p3,
                                                const Vec2& p4);

// Closest pair of points on the 3D lines P1P2 and P3P4 (2.1.14–2.1.15).
struct ClosestPoints {
  Vec3 onA;  // P1 + ua (P2 − P1)
  Vec3 onB;  // P3 + ub (P4 − P3)
  double ua = 0.0;
  double ub = 0.0;
  // The thesis's "intersection": the middle of the shortest segment.
  Vec3 midpoint() const { return 0.5 * (onA + onB); }
  double gap() const { return (onA - onB).norm(); }
};
// nullopt when the lines are parallel (the normal equations are singular).
std::optional<ClosestPoints> closestPoints(const Vec3& p1, const Vec3& p2, const Vec3& p3,
                                           const Vec3& p4);

// Intersection of the line through X1 and X2 with a plane (2.1.17). nullopt when the line is
// parallel to the plane (no point, or the line lies in it).
struct LinePlaneIntersection {
  Vec3 point;
  double u = 0.0;  // point = X1 + u (X2 − X1)
};
std::optional<LinePlaneIntersection> intersectLinePlane(const Plane& plane, const Vec3& x1,
                                                        const Vec3& x2);

}  // namespace bodybooth::geom
