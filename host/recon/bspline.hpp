// Closed cubic B-splines (thesis §6.1.3): the curve through a closed ring of control points
// with uniform knots, evaluated by de Boor's corner cutting, and the recursive basis of
// (6.1.11)–(6.1.12) it is tested against. C² continuous everywhere, also where it closes.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace bodybooth::recon {

using Vec3 = Eigen::Vector3d;

class ClosedBSpline {
 public:
  // At least 3 control points, in order around the ring (the last joins the first).
  // Throws std::invalid_argument for fewer.
  explicit ClosedBSpline(std::vector<Vec3> control);

  size_t size() const { return control_.size(); }
  const std::vector<Vec3>& control() const { return control_; }

  // The point at parameter u; the curve is periodic with period size(): each span [i, i+1)
  // is shaped by control points i … i+3 (mod size()).
  Vec3 at(double u) const;
  // `per_span` points for each span, starting at u = 0 (the closing point is not repeated).
  std::vector<Vec3> sample(int per_span) const;

  // The uniform knots t_j = j − 3 of the ring unrolled into size() + 3 control points
  // (P_0 … P_{n−1}, P_0, P_1, P_2), and those points, so that
  // at(u) = Σ_j unrolled()[j] · basis(j, 4, u, knots()).
  std::vector<double> knots() const;
  std::vector<Vec3> unrolled() const;

 private:
  std::vector<Vec3> control_;
};

// N_{i,k}(t) by the recursion (6.1.11)–(6.1.12), with 0/0 taken as 0 and the half-open
// interval t_i ≤ t < t_{i+1} for order 1. For tests and for reference; slow.
double basis(int i, int k, double t, const std::vector<double>& knots);

}  // namespace bodybooth::recon
