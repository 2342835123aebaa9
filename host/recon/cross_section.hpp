// The cross-section inside one slice's four control points (thesis §6.2–6.3).
//
// Two silhouettes bound a slice by four tangent rays only; the corners C₁…C₄ where the rays
// meet are the thesis's control points. What lies inside them is a model choice:
//  - Superellipse (default): |s|ⁿ + |t|ⁿ = 1 mapped bilinearly into the corner quadrilateral,
//    so that it touches each of the four tangent lines at the middle of its side — the
//    ellipse for n = 2, boxier for n > 2. The inscribed ellipse of the tangent rectangle is
//    the exact section of an elliptic cylinder, and measured on real trunks it reads short
//    of the tape-measure girth (the chest and back are flatter than an ellipse); the torso
//    default n = 2.2 leans that way without being fitted to any one subject, limbs stay
//    elliptical (n = 2).
//  - ThesisBSpline: the closed uniform cubic B-spline with the four corners as its control
//    points (§6.1.3). It lies well inside the tangent lines, so it reads girths short (on a
//    square it keeps 2/3 of the half-width at the corners' knots).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace bodybooth::recon {

using Vec3 = Eigen::Vector3d;

enum class SectionModel { Superellipse, ThesisBSpline };

struct SectionOptions {
  SectionModel model = SectionModel::Superellipse;
  double torso_exponent = 2.2;  // superellipse n for torso and head slices, in [1.5, 6]
  double limb_exponent = 2.0;   // superellipse n for arm and hand slices, in [1.5, 6]
  int points_per_ring = 48;     // samples around each slice, multiple of 4, ≥ 8
  // Throws std::invalid_argument naming the field that is out of range.
  void check() const;
};

// Corners in order around the slice (C₁, C₂, C₃, C₄ consecutive). Returns `points` samples,
// the first at the middle of side C₄C₁ … for the superellipse, at C₁'s knot point for the
// B-spline; in the corners' order of rotation.
std::vector<Vec3> crossSection(const std::array<Vec3, 4>& corners, SectionModel model,
                               double exponent, int points);

// Perimeter of a superellipse with semi-axes a, b and exponent n, by dense sampling (for
// reports and tests).
double superellipsePerimeter(double a, double b, double n);

}  // namespace bodybooth::recon
