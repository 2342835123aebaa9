#include "host/recon/bspline.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace bodybooth::recon {

ClosedBSpline::ClosedBSpline(std::vector<Vec3> control) : control_(std::move(control)) {
  if (control_.size() < 3) {
    throw std::invalid_argument("a closed B-spline needs at least 3 control points, got " +
                                std::to_string(control_.size()));
  }
}

Vec3 ClosedBSpline::at(double u) const {
  const int n = static_cast<int>(control_.size());
  double t = std::fmod(u, static_cast<double>(n));
  if (t < 0)
    t += n;
  const int span = std::min(static_cast<int>(std::floor(t)), n - 1);
  // de Boor with uniform knots t_j = j − 3 on the unrolled ring: the span [span, span + 1)
  // uses unrolled points span … span + 3, i.e. control points span … span + 3 (mod n).
  Vec3 d[4];
  for (int r = 0; r < 4; ++r)
    d[r] = control_[static_cast<size_t>((span + r) % n)];
  const double x = t - span;  // position inside the span, 0 ≤ x < 1
  for (int r = 1; r <= 3; ++r) {
    for (int j = 3; j >= r; --j) {
      // α = (x − t_{j+k−3}) / (t_{j+1+k−r} − t_{j+k−3}) with knots counted from the span's
      // start: t_{j+k−3} = j − 3 and t_{j+1+k−r} = j + 1 − r.
      const double left = j - 3.0;
      const double right = j + 1.0 - r;
      const double alpha = (x - left) / (right - left);
      d[j] = (1.0 - alpha) * d[j - 1] + alpha * d[j];
    }
  }
  return d[3];
}

std::vector<Vec3> ClosedBSpline::sample(int per_span) const {
  std::vector<Vec3> out;
  const int n = static_cast<int>(control_.size());
  out.reserve(static_cast<size_t>(n * per_span));
  for (int i = 0; i < n * per_span; ++i)
    out.push_back(at(static_cast<double>(i) / per_span));
  return out;
}

std::vector<double> ClosedBSpline::knots() const {
  std::vector<double> t;
  const int count = static_cast<int>(control_.size()) + 3 + 4;  // points + order
  for (int j = 0; j < count; ++j)
    t.push_back(j - 3.0);
  return t;
}

std::vector<Vec3> ClosedBSpline::unrolled() const {
  std::vector<Vec3> q = control_;
  for (int j = 0; j < 3; ++j)
    q.push_back(control_[static_cast<size_t>(j) % control_.size()]);
  return q;
}

double basis(int i, int k, double t, const std::vector<double>& knots) {
  const auto ti = [&](int j) { return knots[static_cast<size_t>(j)]; };
  if (k == 1)
    return ti(i) <= t && t < ti(i + 1) ? 1.0 : 0.0;
  double value = 0.0;
  const double d1 = ti(i + k - 1) - ti(i);
  if (d1 > 0)
    value += (t - ti(i)) / d1 * basis(i, k - 1, t, knots);
  const double d2 = ti(i + k) - ti(i + 1);
  if (d2 > 0)
    value += (ti(i + k) - t) / d2 * basis(i + 1, k - 1, t, knots);
  return value;
}

}  // namespace bodybooth::recon
