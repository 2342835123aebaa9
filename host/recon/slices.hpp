// Slice reconstruction (thesis §6.2, §6.3): the four control points of every slice of a
// body part from two silhouettes, and its cross-section.
//
//  - Torso and head: horizontal slices (front-view rows). The left and right edges of a row
//    give two front rays; the epipolar search along each ray's image in the side view finds
//    where it meets the side silhouette; the control points are the closest points
//    (§2.1, 2.1.15) of each front ray and the side ray through its correspondence. With the
//    correction function (§6.2.2) only the always-visible corner (the front edge nearer the
//    side camera) is found by the silhouette crossing; the other three take the side-view
//    columns of the two tangents through it and the horizontal scan behind it.
//  - Arms and hands: vertical slices (front-view columns) of the T-pose, the arms-side view
//    aligned at the fingertip (6.3.1–6.3.2), depth offsets from the arms-side silhouette
//    projected on the mid-plane, control points on the offset planes (§6.3.3).
//  - Legs and feet: horizontal slices in world planes (the whole body; not in the thesis),
//    bounded in the planes through the leg's axis, as the arms are bounded on the mid-plane.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/camera/camera.hpp"
#include "common/geometry/lines.hpp"
#include "host/recon/cross_section.hpp"

namespace bodybooth::recon {

using Vec2 = Eigen::Vector2d;

// A slice that cannot be reconstructed, or too many of them; names the part, the slice
// (row or column) and the reason.
class SliceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Slice {
  // Front-view row (torso and head), front-view column (arms), or height above the floor in
  // millimetres (legs).
  double image_coord = 0;
  // Control points in order around the slice. Horizontal: right-front, left-front,
  // left-back, right-back (subject's sides). Vertical: top-front, top-back, bottom-back,
  // bottom-front.
  std::array<Vec3, 4> corners;
  std::vector<Vec3> ring;  // the cross-section, SectionOptions::points_per_ring points
};

struct HorizontalSlicing {
  const camera::Camera* front = nullptr;
  const camera::Camera* side = nullptr;
  const cv::Mat* front_mask = nullptr;  // CV_8U, 255 = subject
  const cv::Mat* side_mask = nullptr;
  double first_row = 0;  // front-view rows, first < last, sliced every `step_px`
  double last_row = 0;
  double step_px = 1.0;
  double centre_column = 0;  // a front-view column inside the part on every row
  // Torso at the armpits: rows above an armpit are cut at its column on that side of the
  // image, so that the T-pose arms are not taken for the chest. Front-view pixels.
  struct Clip {
    double column = 0;
    double until_row = 0;
  };
  std::optional<Clip> clip_left;   // the image-left side
  std::optional<Clip> clip_right;  // the image-right side
  bool correction = true;          // the correction function of §6.2.2
  Vec3 axis_point;                 // a world point on the body axis (the standing spot)
  double search_m = 0.7;           // epipolar search: this far before and behind the axis point
  double max_gap_px = 12;          // failed slices may leave gaps up to this (front px), no more
};

// Throws SliceError when more than a few slices fail or a gap is wider than max_gap_px.
std::vector<Slice> sliceHorizontally(const HorizontalSlicing& in, const SectionOptions& section,
                                     double exponent, const std::string& part);

struct VerticalSlicing {
  const camera::Camera* camera = nullptr;  // the front camera takes both views
  const cv::Mat* front_mask = nullptr;     // T-pose front view
  const cv::Mat* side_mask = nullptr;      // arms-side view
  // The arm's axis in each view, from the shoulder joint to the fingertip (pixels); the
  // fingertips align the two views (6.3.1–6.3.2).
  Vec2 front_root, front_tip;
  Vec2 side_root, side_tip;
  double first_column = 0;  // front-view columns of this segment, either order
  double last_column = 0;
  double step_px = 1.0;
  geom::Plane mid_plane;  // §6.3.2, normal towards the camera
  double max_gap_px = 8;
};

std::vector<Slice> sliceVertically(const VerticalSlicing& in, const SectionOptions& section,
                                   double exponent, const std::string& part);

// A leg cut by the world's horizontal planes z = const (the floor is z = 0), from `top_z` down
// to `bottom_z` every `step_m`. A leg hangs nearly upright and is thin beside its distance to
// the cameras (their rays across it are parallel to within 2°), so each cut is bounded by
// four straight tangent lines: the front view's rays through the leg's edges in that camera's
// row of the leg's axis point, met with the vertical plane through the axis that faces the
// front camera, and the side view's rays through the lower body's front and back edges, met
// with the plane through the axis that faces the side camera. The side camera sees the two
// legs one behind the other, so each leg takes the depth of their joint outline at its
// height: a person standing on both feet, side by side across that camera's view, has the
// same front and back at both legs to within the outline's resolution, and a foot set
// forwards widens both legs' cuts by what it adds to the outline. In the front view the legs
// are parted halfway between the two legs' axes, so touching legs each keep their own side.
struct LegSlicing {
  const camera::Camera* front = nullptr;
  const camera::Camera* side = nullptr;
  const cv::Mat* front_mask = nullptr;  // T-pose, CV_8U, 255 = subject
  const cv::Mat* side_mask = nullptr;
  // This leg's axis and the other leg's, top to bottom in world metres (hip, knee, ankle): the
  // axis point of a height is interpolated between them, and above the first or below the last
  // point it keeps that end's horizontal position.
  std::vector<Vec3> axis;
  std::vector<Vec3> other_axis;
  double top_z = 0;  // metres above the floor, top_z > bottom_z ≥ 0
  double bottom_z = 0;
  double step_m = 0.004;
  double max_gap_m = 0.03;  // failed slices may leave gaps up to this, no more
};

// Slices ordered from the top down; throws SliceError as sliceHorizontally does.
std::vector<Slice> sliceLeg(const LegSlicing& in, const SectionOptions& section, double exponent,
                            const std::string& part);

// Averages each slice's control points with its neighbours' (up to `radius` slices either
// side, triangular weights; a gap in the image coordinates ends the neighbourhood), then
// recomputes the cross-sections. Binary masks put silhouette edges on half-pixels; this
// takes out the ±0.5 px steps between neighbouring slices.
void smoothSlices(std::vector<Slice>& slices, int radius, const SectionOptions& section,
                  double exponent);

// The run of subject pixels in a mask row (or column) that contains `at`, or the nearest
// one within `reach` pixels; its two sub-pixel edges (pixel centres ± 0.5). nullopt if none.
std::optional<std::pair<double, double>> runEdges(const cv::Mat& mask, int line, double at,
                                                  bool column, double reach = 6);

}  // namespace bodybooth::recon
