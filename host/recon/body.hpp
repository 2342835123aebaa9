// One body from one scan (thesis §6.2–6.4): torso and head by horizontal slices, arms and
// hands by vertical slices on the mid-plane, the 3D joints, and the local frame of §6.4.
#pragma once

#include <Eigen/Core>
#include <map>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/camera/camera.hpp"
#include "common/geometry/lines.hpp"
#include "host/recon/cross_section.hpp"
#include "host/recon/slices.hpp"

namespace bodybooth::recon {

// A failed reconstruction step: what() is "<step>: <reason>".
class ReconError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ViewInput {
  cv::Mat mask;  // CV_8U, 255 = subject
  std::map<std::string, Vec2> joints;
  std::optional<double> cut_row;  // px; rows below are not modelled
};

struct BodyInput {
  ViewInput front;      // T-pose, front camera
  ViewInput side;       // T-pose, side camera
  ViewInput arms_side;  // arms turned 90°, front camera
};

struct ReconOptions {
  SectionOptions section;
  double row_step_px = 1.0;     // torso and head slice spacing (front rows), in (0, 20]
  double column_step_px = 1.0;  // arm slice spacing (front columns), in (0, 20]
  bool correction = true;       // the correction function of §6.2.2
  // Control points are averaged over this many slices either side ([1 2 … r+1 … 2 1]
  // weights): binary masks put each silhouette edge on a half-pixel, and the smoothing
  // takes out the resulting ±0.5 px steps between neighbouring slices. 0 = off, ≤ 10.
  int smooth_radius = 2;
  void check() const;  // throws std::invalid_argument naming the field
};

// A surface patch: consecutive slices of one H-Anim segment.
struct Part {
  // H-Anim segment name: skull, l5, pelvis, l_upperarm, l_forearm, l_hand, l_thigh, l_calf,
  // l_hindfoot, …
  std::string segment;
  std::string joint;  // the joint the segment hangs from: skullbase, vl5, l_shoulder, l_hip, …
  std::vector<Slice> slices;
};

struct Body {
  // World metres: head_top, skullbase, vl5, HumanoidRoot, l_/r_shoulder, _elbow, _wrist,
  // _fingertip, and where the scan has the legs crotch, l_/r_hip, _knee, _ankle.
  std::map<std::string, Vec3> joints;
  geom::Plane mid_plane;  // §6.3.2, normal towards the front camera
  // Columns: u (towards the subject's left), v (up), w (forwards): the local frame of §6.4,
  // which is also H-Anim's humanoid frame (x left, y up, z forwards).
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();
  std::vector<Part> parts;
  std::vector<Slice> torso;  // every torso slice, neck to crotch, for the girths
  // Every slice of each leg ("l", "r"), crotch to sole, for the girths; empty when the scan
  // has no leg joints (a manifest from before the whole body).
  std::map<std::string, std::vector<Slice>> legs;
  // Height (world z, metres) of the torso at the lower armpit: above it the torso slices are
  // clipped at the armpits' columns (the silhouettes cannot part the arms from the chest).
  double armpit_height_m = 0;
};

Body reconstructBody(const BodyInput& input, const camera::Camera& front,
                     const camera::Camera& side, const ReconOptions& options);

}  // namespace bodybooth::recon
