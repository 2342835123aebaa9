// The triangle corner detector (thesis §5.3, after Chetverikov's IPAN): at each curve point P
// inscribe a triangle (P⁻, P, P⁺) whose arms are at least T_arm long; reject it as a false
// triangle when a curve point between P and P⁻ (or P⁺) lies farther than T_d from that arm;
// the opening angle of the remaining triangles is the point's sharpness. Corners are the
// local minima of the angle below T_angle.
#pragma once

#include <opencv2/core/types.hpp>
#include <span>
#include <vector>

namespace bodybooth::vision {

struct CornerOptions {
  double t_arm = 20.0;         // shortest triangle arm (px)
  double t_d = 4.0;            // largest distance of the curve from a triangle arm (px)
  double t_angle_deg = 150.0;  // widest opening angle that is a corner (degrees)
  // Points within this arc length of a corner on either side must not be sharper (px);
  // 0 = t_arm.
  double suppression_px = 0.0;
  void check() const;
};

struct Corner {
  int index = 0;  // into the curve
  cv::Point2d point;
  double angle_deg = 180.0;  // opening angle of the inscribed triangle
  // Turning direction: +1 when the curve turns counter-clockwise on the screen at the corner
  // (a convex corner of a counter-clockwise boundary), −1 otherwise.
  int turn = 0;
  // Unit bisector of the triangle arms, pointing into the opening of the angle (for a
  // boundary: into the background at a concave corner, into the region at a convex one).
  cv::Point2d bisector;
  // Sub-pixel: where the parabola through the opening angles at the corner and its two
  // neighbours has its minimum, between those neighbours (`point` when there is no parabola);
  // within half a step and 0.75 px of `point`, also beside a gap the curve bridges.
  cv::Point2d vertex;
};

// Pass 1: the opening angle at every point, 180 where no triangle can be inscribed. A closed
// curve wraps around; an open one has no triangles near its ends.
std::vector<double> openingAngles(std::span<const cv::Point2d> curve, bool closed,
                                  const CornerOptions& options);
// Both passes.
std::vector<Corner> detectCorners(std::span<const cv::Point2d> curve, bool closed,
                                  const CornerOptions& options);

// Signed area of a closed polygon (positive when counter-clockwise on the screen, i.e.
// clockwise in the y-down image frame's algebra).
double signedAreaOnScreen(std::span<const cv::Point2d> polygon);

std::vector<cv::Point2d> toDouble(std::span<const cv::Point> points);

// A closed curve smoothed along its length by a Gaussian of `sigma_px` points (a pixel
// boundary's steps are one point apart): the staircase of the pixel grid comes out, so the
// opening angles follow the shape, not the grid. sigma_px = 0 returns the curve unchanged.
std::vector<cv::Point2d> smoothClosedCurve(std::span<const cv::Point2d> curve, double sigma_px);

// Distance of p from the segment ab (px).
double distanceToSegment(const cv::Point2d& p, const cv::Point2d& a, const cv::Point2d& b);

}  // namespace bodybooth::vision
