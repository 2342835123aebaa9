#include "appliance/vision/corners.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

namespace bodybooth::vision {
namespace {

class Curve {
 public:
  Curve(std::span<const cv::Point2d> points, bool closed) : points_(points), closed_(closed) {}
  int size() const { return static_cast<int>(points_.size()); }
  // Index i + step, wrapped for a closed curve; nullopt past the ends of an open one.
  std::optional<int> offset(int i, int step) const {
    const int j = i + step;
    if (closed_)
      return ((j % size()) + size()) % size();
    if (j < 0 || j >= size())
      return std::nullopt;
    return j;
  }
  const cv::Point2d& operator[](int i) const { return points_[static_cast<size_t>(i)]; }

 private:
  std::span<const cv::Point2d> points_;
  bool closed_;
};

// The first point in direction `dir` at least t_arm from point i whose arm keeps the curve
// within t_d; nullopt when there is none or the arm is a false triangle.
std::optional<int> armEnd(const Curve& c, int i, int dir, const CornerOptions& o) {
  const double t2 = o.t_arm * o.t_arm;
  const int max_steps = c.size() / 2;
  for (int k = 1; k <= max_steps; ++k) {
    const auto j = c.offset(i, dir * k);
    if (!j)
      return std::nullopt;
    const cv::Point2d d = c[*j] - c[i];
    if (d.dot(d) < t2)
      continue;
    for (int m = 1; m < k; ++m) {
      if (distanceToSegment(c[*c.offset(i, dir * m)], c[i], c[*j]) > o.t_d) {
        return std::nullopt;
      }
    }
    return j;
  }
  return std::nullopt;
}

// The point exactly t_arm from point i on the curve, on the step that ends at the arm's end
// `end` (from armEnd): the arm's length does not jump with the pixel grid, so neither does
// the opening angle.
cv::Point2d armPoint(const Curve& c, int i, int end, int dir, double t_arm) {
  const cv::Point2d& p = c[i];
  const cv::Point2d& b = c[end];
  const cv::Point2d& a = c[*c.offset(end, -dir)];
  // |a + s (b − a) − p| = t_arm for s in [0, 1]; |a − p| < t_arm ≤ |b − p|.
  const cv::Point2d ab = b - a;
  const cv::Point2d pa = a - p;
  const double qa = ab.dot(ab);
  const double qb = 2.0 * pa.dot(ab);
  const double qc = pa.dot(pa) - t_arm * t_arm;
  if (qa <= 0.0)
    return b;
  const double s = (-qb + std::sqrt(std::max(qb * qb - 4.0 * qa * qc, 0.0))) / (2.0 * qa);
  return a + std::clamp(s, 0.0, 1.0) * ab;
}

double angleDeg(const cv::Point2d& a, const cv::Point2d& b) {
  const double cross = a.x * b.y - a.y * b.x;
  return std::atan2(std::abs(cross), a.dot(b)) * 180.0 / std::numbers::pi;
}

constexpr double kMaxVertexShift = 0.75;  // px: half a pixel's diagonal and a little

// The minimum of the parabola through the opening angles at i − 1, i and i + 1, as a point
// on the curve between the neighbours (c[i] when a neighbour is missing or has no angle). It
// moves c[i] by at most half a step, and by at most kMaxVertexShift: across a gap the curve
// bridges (a skeleton chain's long step) half a step would carry it half the gap along.
cv::Point2d vertexNear(const Curve& c, const std::vector<double>& angles, int i) {
  const auto before = c.offset(i, -1);
  const auto after = c.offset(i, +1);
  if (!before || !after)
    return c[i];
  const double am = angles[static_cast<size_t>(*before)];
  const double a0 = angles[static_cast<size_t>(i)];
  const double ap = angles[static_cast<size_t>(*after)];
  const double curvature = am - 2.0 * a0 + ap;
  if (am >= 180.0 || ap >= 180.0 || !(curvature > 0.0))
    return c[i];
  const double t = 0.5 * (am - ap) / curvature;
  const cv::Point2d step = (t >= 0.0 ? c[*after] : c[*before]) - c[i];
  const double length = std::hypot(step.x, step.y);
  const double limit = length > 0.0 ? std::min(0.5, kMaxVertexShift / length) : 0.0;
  return c[i] + std::min(std::abs(t), limit) * step;
}

}  // namespace

void CornerOptions::check() const {
  if (!(t_arm >= 2.0))
    throw std::invalid_argument("corner options: t_arm must be ≥ 2 px");
  if (!(t_d > 0.0))
    throw std::invalid_argument("corner options: t_d must be > 0 px");
  if (!(t_angle_deg > 0.0 && t_angle_deg < 180.0)) {
    throw std::invalid_argument("corner options: t_angle_deg must be in (0, 180)");
  }
  if (suppression_px < 0.0) {
    throw std::invalid_argument("corner options: suppression_px must not be negative");
  }
}

double distanceToSegment(const cv::Point2d& p, const cv::Point2d& a, const cv::Point2d& b) {
  const cv::Point2d ab = b - a;
  const double len2 = ab.dot(ab);
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const cv::Point2d d = p - (a + t * ab);
  return std::sqrt(d.dot(d));
}

std::vector<cv::Point2d> toDouble(std::span<const cv::Point> points) {
  std::vector<cv::Point2d> out;
  out.reserve(points.size());
  for (const cv::Point& p : points)
    out.emplace_back(p.x, p.y);
  return out;
}

std::vector<cv::Point2d> smoothClosedCurve(std::span<const cv::Point2d> curve, double sigma_px) {
  const int n = static_cast<int>(curve.size());
  if (!(sigma_px > 0.0) || n < 3)
    return {curve.begin(), curve.end()};
  const int reach = std::min(static_cast<int>(std::ceil(3.0 * sigma_px)), (n - 1) / 2);
  std::vector<double> weights;
  double total = 0.0;
  for (int d = -reach; d <= reach; ++d) {
    weights.push_back(std::exp(-0.5 * d * d / (sigma_px * sigma_px)));
    total += weights.back();
  }
  std::vector<cv::Point2d> out(curve.size());
  for (int i = 0; i < n; ++i) {
    cv::Point2d sum(0.0, 0.0);
    for (int d = -reach; d <= reach; ++d) {
      sum += weights[static_cast<size_t>(d + reach)] * curve[static_cast<size_t>((i + d + n) % n)];
    }
    out[static_cast<size_t>(i)] = sum / total;
  }
  return out;
}

double signedAreaOnScreen(std::span<const cv::Point2d> polygon) {
  double area = 0.0;
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const cv::Point2d& a = polygon[i];
    const cv::Point2d& b = polygon[(i + 1) % n];
    area += a.x * b.y - b.x * a.y;
  }
  // y grows downwards, so the algebraic sign is flipped on the screen.
  return -0.5 * area;
}

std::vector<double> openingAngles(std::span<const cv::Point2d> curve, bool closed,
                                  const CornerOptions& options) {
  const Curve c(curve, closed);
  std::vector<double> angles(curve.size(), 180.0);
  for (int i = 0; i < c.size(); ++i) {
    const auto minus = armEnd(c, i, -1, options);
    if (!minus)
      continue;
    const auto plus = armEnd(c, i, +1, options);
    if (!plus)
      continue;
    angles[static_cast<size_t>(i)] = angleDeg(armPoint(c, i, *minus, -1, options.t_arm) - c[i],
                                              armPoint(c, i, *plus, +1, options.t_arm) - c[i]);
  }
  return angles;
}

std::vector<Corner> detectCorners(std::span<const cv::Point2d> curve, bool closed,
                                  const CornerOptions& options) {
  const Curve c(curve, closed);
  const std::vector<double> angles = openingAngles(curve, closed, options);
  const double window = options.suppression_px > 0.0 ? options.suppression_px : options.t_arm;
  std::vector<Corner> corners;
  for (int i = 0; i < c.size(); ++i) {
    const double a = angles[static_cast<size_t>(i)];
    if (a >= options.t_angle_deg)
      continue;
    bool minimum = true;
    for (int dir : {-1, +1}) {
      double arc = 0.0;
      int prev = i;
      for (int k = 1; minimum && k < c.size(); ++k) {
        const auto j = c.offset(i, dir * k);
        if (!j)
          break;
        const cv::Point2d d = c[*j] - c[prev];
        arc += std::sqrt(d.dot(d));
        if (arc > window)
          break;
        prev = *j;
        const double aj = angles[static_cast<size_t>(*j)];
        // Strictly sharper neighbours win; on a plateau the first point (in curve order) wins.
        if (aj < a || (aj == a && dir < 0))
          minimum = false;
      }
    }
    if (!minimum)
      continue;
    const auto minus = armEnd(c, i, -1, options);
    const auto plus = armEnd(c, i, +1, options);
    const cv::Point2d in = c[i] - c[*minus];
    const cv::Point2d out = c[*plus] - c[i];
    const double cross = in.x * out.y - in.y * out.x;
    const cv::Point2d u =
        (c[*minus] - c[i]) / std::hypot(c[*minus].x - c[i].x, c[*minus].y - c[i].y);
    const cv::Point2d v = (c[*plus] - c[i]) / std::hypot(c[*plus].x - c[i].x, c[*plus].y - c[i].y);
    cv::Point2d bisector = u + v;
    const double len = std::hypot(bisector.x, bisector.y);
    bisector = len > 1e-12 ? bisector / len : cv::Point2d(-u.y, u.x);
    corners.push_back({i, c[i], a, cross < 0.0 ? +1 : -1, bisector, vertexNear(c, angles, i)});
  }
  return corners;
}

}  // namespace bodybooth::vision
