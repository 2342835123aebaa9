#include "host/calib/epipolar.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace bodybooth::calib {

Eigen::Vector4d opticalCentre(const Mat34& p) {
  // For P = [M | p4] with M invertible (a finite camera), O = (−M⁻¹ p4, 1).
  const Eigen::Matrix3d m = p.leftCols<3>();
  Eigen::Vector4d o;
  o.head<3>() = -m.lu().solve(p.col(3));
  o.w() = 1.0;
  return o;
}

Eigen::Matrix<double, 4, 3> pseudoInverse(const Mat34& p) {
  return p.transpose() * (p * p.transpose()).inverse();
}

Eigen::Matrix3d fundamentalMatrix(const Mat34& p1, const Mat34& p2) {
  const Eigen::Vector3d e2 = p2 * opticalCentre(p1);
  Eigen::Matrix3d cross;
  cross << 0, -e2.z(), e2.y(), e2.z(), 0, -e2.x(), -e2.y(), e2.x(), 0;
  const Eigen::Matrix3d f = cross * p2 * pseudoInverse(p1);
  return f / f.norm();
}

Eigen::Vector2d epipole(const Mat34& p1, const Mat34& p2) {
  const Eigen::Vector3d e2 = p2 * opticalCentre(p1);
  return e2.head<2>() / e2.z();
}

Eigen::Vector3d epipolarLine(const Eigen::Matrix3d& f, const Eigen::Vector2d& x1) {
  const Eigen::Vector3d l = f * x1.homogeneous();
  return l / std::hypot(l.x(), l.y());
}

double epipolarDistance(const Eigen::Matrix3d& f, const Eigen::Vector2d& x1,
                        const Eigen::Vector2d& x2) {
  return std::abs(epipolarLine(f, x1).dot(x2.homogeneous()));
}

}  // namespace bodybooth::calib
