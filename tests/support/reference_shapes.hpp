// Independent references the tests compare against: Ramanujan's second approximation of an
// ellipse's perimeter (relative error ~1e-10 for torso-like ellipses), and the synthetic
// booth's pinhole cameras as the product's camera model.
#pragma once

#include <cmath>
#include <numbers>
#include <string>

#include "common/camera/camera.hpp"
#include "tests/support/synthetic_booth.hpp"

namespace bodybooth::testing {

inline double ellipsePerimeter(double a, double b) {
  const double h = std::pow(a - b, 2) / std::pow(a + b, 2);
  return std::numbers::pi * (a + b) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h)));
}

inline camera::Camera toCamera(const synth::PinholeCamera& p, const std::string& name) {
  camera::Camera c;
  c.name = name;
  c.width = p.size.width;
  c.height = p.size.height;
  c.k = p.k;
  c.r = p.r;
  c.t = p.t;
  return c;
}

}  // namespace bodybooth::testing
