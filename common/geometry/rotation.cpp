#include "common/geometry/rotation.hpp"

#include <cassert>
#include <cmath>

namespace bodybooth::geom {

Eigen::Matrix3d rotX(double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, c, -s, 0, s, c;
  return r;
}

Eigen::Matrix3d rotY(double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  Eigen::Matrix3d r;
  r << c, 0, s, 0, 1, 0, -s, 0, c;
  return r;
}

Eigen::Matrix3d rotZ(double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

Eigen::Matrix3d eulerZYX(double alpha, double beta, double gamma) {
  return rotZ(alpha) * rotY(beta) * rotX(gamma);
}

Eigen::Matrix3d skew(const Vec3& w) {
  Eigen::Matrix3d s;
  s << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return s;
}

Eigen::Matrix3d rodrigues(const Vec3& axis, double theta) {
  assert(axis.norm() > 0.0 && "rotation axis must not be zero");
  const Eigen::Matrix3d w = skew(axis.normalized());
  return Eigen::Matrix3d::Identity() + w * std::sin(theta) + w * w * (1.0 - std::cos(theta));
}

Twist Twist::revolute(const Vec3& axis, const Vec3& q) {
  const Vec3 w = axis.normalized();
  return Twist{-w.cross(q), w};
}

Eigen::Matrix4d Twist::hat() const {
  Eigen::Matrix4d h = Eigen::Matrix4d::Zero();
  h.topLeftCorner<3, 3>() = skew(w);
  h.topRightCorner<3, 1>() = v;
  return h;
}

Eigen::Matrix4d twistExp(const Twist& xi, double theta) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (xi.w.squaredNorm() == 0.0) {
    m.topRightCorner<3, 1>() = xi.v * theta;
    return m;
  }
  const Vec3& w = xi.w;
  const Eigen::Matrix3d r = rodrigues(w, theta);
  m.topLeftCorner<3, 3>() = r;
  m.topRightCorner<3, 1>() =
      (Eigen::Matrix3d::Identity() - r) * w.cross(xi.v) + w * w.dot(xi.v) * theta;
  return m;
}

Eigen::Matrix4d rotationAboutLine(const Line3& line, double theta) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.topRightCorner<3, 1>() = line.pointNearestOrigin();
  Eigen::Matrix4d r = Eigen::Matrix4d::Identity();
  r.topLeftCorner<3, 3>() = rodrigues(line.n, theta);
  Eigen::Matrix4d t_inv = Eigen::Matrix4d::Identity();
  t_inv.topRightCorner<3, 1>() = -line.pointNearestOrigin();
  return t * r * t_inv;
}

Vec3 transformPoint(const Eigen::Matrix4d& m, const Vec3& p) {
  return m.topLeftCorner<3, 3>() * p + m.topRightCorner<3, 1>();
}

}  // namespace bodybooth::geom
