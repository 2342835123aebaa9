// The lower body in 2D (the whole body, beyond the thesis's half body): below the cut line
// each leg's outline in the front view, parted by the gap between the legs; the crotch; the
// hips from the pelvis and the legs' axes; knees and ankles; the floor contact line; and in
// the side view the lower body's front and back outline, the knees' and ankles' depth and
// the near foot's heel and toe.
//
// Heights come from anthropometric proportions (Drillis & Contini's segment table: hip joint
// at 0.530, knee at 0.285 and ankle at 0.039 of stature) and the silhouette itself (the top
// of the leg gap, the shank's narrowest row); columns from the legs' own outlines. Every
// length is a fraction of the silhouette height H, every bound named below. Left/right are
// the subject's: the subject's left leg is on the image right in the front camera.
#pragma once

#include "appliance/vision/joints.hpp"
#include "appliance/vision/silhouette.hpp"

namespace bodybooth::vision {

struct LegOptions {
  // The hip joints' centres this far below the head top (fraction of H): Drillis & Contini
  // put the hip joint at 0.530 of stature above the floor. The top of the head is at the
  // body's own distance from the camera, where the toes are nearer: measured from the top,
  // the feet's perspective does not enter.
  double hip_from_top = 0.470;
  // The knee divides hip → ankle at this fraction from the hip: (0.530 − 0.285) /
  // (0.530 − 0.039) in the same table. (The legs' width profiles were tried for it: the
  // narrowest row between thigh and calf lay 4–7 cm below the knee joint on the second
  // photoreal person and on the synthetic people, and nowhere in particular in straight
  // trousers.)
  double knee_ratio = 0.499;
  // The ankle: each leg's narrowest row from ankle_from to ankle_to above the floor
  // (fractions of H): a shank is narrowest just above the malleoli, which are at about 0.039
  // of stature, and it may stay as narrow up to a tenth of stature; below 0.04 a foot, or a
  // shoe's collar, can be narrower than the leg.
  double ankle_from = 0.04;
  double ankle_to = 0.10;
  // The thigh's axis is the line through each leg's middle from this far below the crotch to
  // this far above the knee (fraction of H): clear of the crotch's curve and of the knee.
  double axis_margin = 0.03;
  // A gap between the legs that starts lower than this above the floor is not the crotch: the
  // thighs touch, or a skirt covers them (fraction of H; the crotch is at 0.42–0.49 of stature
  // in surveys of adults).
  double min_crotch_height = 0.38;
  // The soles: the rows this close to the floor (fraction of H), where the side view's heel
  // and toe are taken.
  double sole_band = 0.012;
  void check() const;  // throws std::invalid_argument naming the option
};

// Front view (T-pose): adds `crotch`, `l_hip`, `r_hip`, `l_knee`, `r_knee`, `l_ankle` and
// `r_ankle` to analysis.joints, and the legs' outlines (the subject's right leg, on the image
// left, first) and the floor line; flags `leg_gap_below_crotch` when the gap starts too low
// for a crotch (the hips are then placed from the proportions, with no crotch point), and
// `legs_touching` or `lower_body_one_part` when the legs do not part for a tenth of their
// rows. Sets analysis.failure ("leg joints") when the legs cannot be followed below the cut
// line.
void locateLegJoints(const Silhouette& front, const LegOptions& options, ViewAnalysis& analysis);

// Side view (T-pose): adds the knees' and ankles' depth in this view (`l_knee`, `r_knee`,
// `l_ankle`, `r_ankle`) and the near (right) foot's `r_heel` and `r_toe`, the lower body's
// outline and the floor line. Sets analysis.failure ("leg joints") when the lower body
// cannot be followed.
void locateSideLegJoints(const Silhouette& side, const LegOptions& options, ViewAnalysis& analysis);

}  // namespace bodybooth::vision
