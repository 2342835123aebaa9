#include "host/recon/cross_section.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "host/recon/bspline.hpp"

namespace bodybooth::recon {
namespace {

// sgn(c) |c|^(2/n): the superellipse's parametric form.
double power(double c, double n) {
  return std::copysign(std::pow(std::abs(c), 2.0 / n), c);
}

// The unit superellipse's samples (s, t) around the ring, the first at θ = π: the same for
// every slice of one exponent, so they are computed once per thread for each exponent and
// count (a body asks for two exponents).
const std::vector<Eigen::Vector2d>& unitSuperellipse(double n, int points) {
  thread_local std::map<std::pair<double, int>, std::vector<Eigen::Vector2d>> cache;
  std::vector<Eigen::Vector2d>& samples = cache[{n, points}];
  if (samples.empty()) {
    samples.reserve(static_cast<size_t>(points));
    for (int i = 0; i < points; ++i) {
      const double theta = 2.0 * std::numbers::pi * i / points + std::numbers::pi;
      samples.emplace_back(power(std::cos(theta), n), power(std::sin(theta), n));
    }
  }
  return samples;
}

}  // namespace

void SectionOptions::check() const {
  auto range = [](double v, const char* name) {
    if (!(v >= 1.5 && v <= 6.0)) {
      throw std::invalid_argument(std::string("section options: ") + name + " = " +
                                  std::to_string(v) + " is outside [1.5, 6]");
    }
  };
  range(torso_exponent, "torso_exponent");
  range(limb_exponent, "limb_exponent");
  if (points_per_ring < 8 || points_per_ring % 4 != 0) {
    throw std::invalid_argument(
        "section options: points_per_ring = " + std::to_string(points_per_ring) +
        " must be a multiple of 4 and at least 8");
  }
}

std::vector<Vec3> crossSection(const std::array<Vec3, 4>& c, SectionModel model, double exponent,
                               int points) {
  std::vector<Vec3> ring;
  ring.reserve(static_cast<size_t>(points));
  if (model == SectionModel::ThesisBSpline) {
    const ClosedBSpline spline({c[0], c[1], c[2], c[3]});
    for (int i = 0; i < points; ++i)
      ring.push_back(spline.at(4.0 * i / points));
    return ring;
  }
  // Bilinear map of the square [−1, 1]² onto the quadrilateral: (−1,−1) → C₁, (1,−1) → C₂,
  // (1, 1) → C₃, (−1, 1) → C₄. The superellipse touches the square's sides at their middles,
  // so its image touches the quadrilateral's sides there too.
  for (const Eigen::Vector2d& st : unitSuperellipse(exponent, points)) {
    const double s = st.x();
    const double t = st.y();
    ring.push_back(0.25 * ((1 - s) * (1 - t) * c[0] + (1 + s) * (1 - t) * c[1] +
                           (1 + s) * (1 + t) * c[2] + (1 - s) * (1 + t) * c[3]));
  }
  return ring;
}

double superellipsePerimeter(double a, double b, double n) {
  constexpr int kSamples = 20000;
  double length = 0;
  Eigen::Vector2d prev(a, 0);
  for (int i = 1; i <= kSamples; ++i) {
    const double theta = 2.0 * std::numbers::pi * i / kSamples;
    const Eigen::Vector2d p(a * power(std::cos(theta), n), b * power(std::sin(theta), n));
    length += (p - prev).norm();
    prev = p;
  }
  return length;
}

}  // namespace bodybooth::recon
