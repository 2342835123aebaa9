// Rotations and rigid motions of thesis §2.2–2.4: Euler ZYX angles, Rodrigues' formula,
// twists and their exponential, and the general rotation about an arbitrary line.
//
// Angles in radians. A rigid motion is a 4×4 homogeneous matrix M = [R T; 0 1] that maps
// x_in_b = R x_in_a + T. Pure functions, thread-safe.
#pragma once

#include <Eigen/Core>

#include "common/geometry/lines.hpp"

namespace bodybooth::geom {

// Elementary rotations about the x, y and z axes.
Eigen::Matrix3d rotX(double angle);
Eigen::Matrix3d rotY(double angle);
Eigen::Matrix3d rotZ(double angle);

// R = Rz(alpha) Ry(beta) Rx(gamma) (2.2.1): rotate about z, then the new y, then the new x.
Eigen::Matrix3d eulerZYX(double alpha, double beta, double gamma);

// The skew-symmetric matrix ω̂ with ω̂ v = ω × v (2.3.2).
Eigen::Matrix3d skew(const Vec3& w);

// exp(ω̂ θ) = I + ω̂ sin θ + ω̂² (1 − cos θ) (2.3.3); the axis is normalised here and must not
// be zero.
Eigen::Matrix3d rodrigues(const Vec3& axis, double theta);

// A twist ξ = (v, ω) ∈ se(3) (2.3.5–2.3.6).
struct Twist {
  Vec3 v = Vec3::Zero();
  Vec3 w = Vec3::Zero();

  // The zero-pitch twist of a revolute joint: rotation about the unit axis through point q,
  // v = −ω × q.
  static Twist revolute(const Vec3& axis, const Vec3& q);
  // The 4×4 matrix form ξ̂ = [ω̂ v; 0 0].
  Eigen::Matrix4d hat() const;
};

// exp(ξ̂ θ) (2.3.7), for a twist with unit ω. For ω = 0 (a pure translation) the result is
// the translation v θ.
Eigen::Matrix4d twistExp(const Twist& xi, double theta);

// The general rotation M = T R T⁻¹ about an arbitrary line (2.4.1).
Eigen::Matrix4d rotationAboutLine(const Line3& line, double theta);

// Applies a 4×4 rigid motion to a 3D point.
Vec3 transformPoint(const Eigen::Matrix4d& m, const Vec3& p);

}  // namespace bodybooth::geom
