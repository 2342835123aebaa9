// Joint localization (thesis §5.4–5.5, §7.2.1): armpits and shoulders, neck and head top from
// the front view; elbow and wrist corners on the arm skeletons of the joint view, giving the
// arm lengths L_up and L_low; elbows, wrists and fingertips in the front and arms-side views
// from those lengths, with the narrowest-slice wrist and the E'→B→C elbow refinements.
//
// Every length is a fraction of the silhouette height H, so one set of options serves every
// stature and image resolution. Left/right are the subject's: the subject's left arm is on
// the image right in the front camera. Joint names follow DESIGN.md.
#pragma once

#include <map>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "appliance/vision/corners.hpp"
#include "appliance/vision/silhouette.hpp"

namespace bodybooth::vision {

// How the joint view's elbow is placed from the skeleton corner E'.
enum class ElbowRefinement {
  kAxisIntersection,  // where the upper-arm and forearm skeleton axes meet (default)
  kThesisMidpoint,    // §5.5: C, the middle of E' and the boundary point B on the ray S→E'
};

struct JointOptions {
  double contour_t_arm = 0.035;        // boundary corners: T_arm (fraction of H)
  double contour_t_d = 0.008;          // boundary corners: T_d (fraction of H)
  double contour_t_angle_deg = 160.0;  // boundary corners: T_angle (degrees)
  // Boundary corners: the contour is smoothed along its length by a Gaussian of this many
  // points first (px), which takes out the pixel grid's staircase; 0 = not smoothed.
  double contour_smoothing_px = 1.0;
  double skeleton_t_arm = 0.03;         // arm skeleton corners: T_arm (fraction of H)
  double skeleton_t_d = 0.01;           // arm skeleton corners: T_d (fraction of H)
  double skeleton_t_angle_deg = 165.0;  // arm skeleton corners: T_angle (degrees)
  double skeleton_suppression = 0.5;  // skeleton corners: local-minimum window (fraction of T_arm)
  double skeleton_gap = 0.06;         // widest skeleton gap the chain bridges (fraction of H)
  // Armpits lie closer than this to the body's centre column (fraction of H); hands do not.
  double torso_half_width = 0.3;
  // Armpits lie at most this far below the head top (fraction of H; the axilla is at 0.72–
  // 0.75 of stature above the floor in surveys of adults). The notch under a belly that
  // overhangs slimmer thighs also opens downwards with the body above it, lower down.
  double max_armpit_depth = 0.36;
  double head_height = 0.13;  // the head's widest row is within this of the top (fraction of H)
  double neck_search = 0.2;   // side view: the neck lies within this below the top (fraction of H)
  ElbowRefinement elbow_refinement = ElbowRefinement::kAxisIntersection;
  double arm_axis_from = 0.08;  // the arm axis is fitted from this far outside the armpit…
  double arm_axis_to = 0.2;     // …to this far (fractions of H; beyond a T-shirt sleeve)
  // §5.5's wrist refinement: move the wrist to the narrowest slice (a waist of the limb) near
  // the length-based estimate. Off by default: on the synthetic booth it moved wrists by up
  // to 6 px towards hands seen edge-on (palms down), and the lengths alone were within 2 px.
  bool wrist_narrowest_slice = false;
  double wrist_window = 0.08;  // narrowest-slice search around the wrist (fraction of L_low)
  // Joint view: the wrist is where the limb is no wider than the forearm's middle by more than
  // this (fraction of that width); beyond, the palm has flared.
  double wrist_flare = 0.1;
  double max_arm_tilt_deg = 25.0;  // T-pose check: upper arm within this of horizontal
  // Joint view check: each elbow bent by at least this (the pose asks for 65°; the lengths
  // come from the bend, and a nearly straight arm's corners lie along it anywhere).
  double min_elbow_flexion_deg = 30.0;
  double min_skeleton_px = 2.0;  // skeleton pixels lie at least this deep inside (px)
  // The legs' band, the body's sideways reference for tracking: from this height above the
  // feet to this height (fractions of H). Below the knees (at about 0.28 H), which hanging
  // fingertips (at about 0.38 H) do not reach.
  double legs_band_from = 0.18;
  double legs_band_to = 0.26;
  void check() const;
};

using Joints2D = std::map<std::string, cv::Point2d>;

// Arm lengths measured in the joint view, pixels of the front camera.
struct ArmLengths {
  double upper_px = 0;  // L_up: shoulder to elbow
  double lower_px = 0;  // L_low: elbow to wrist
  double hand_px = 0;   // wrist to fingertip
  // Measured in the arms-side view (palms forward; 0 = not measured): how far the upper arm's
  // and the forearm's centre lines run above the bones at the elbow. The bones run along the
  // arm's back, the muscles bulge on its front.
  double upper_offset_px = 0;
  double fore_offset_px = 0;
};
struct BodyParameters {
  std::optional<ArmLengths> left;
  std::optional<ArmLengths> right;
};

// What a view's analysis found, including what its overlay shows.
struct ViewAnalysis {
  Joints2D joints;
  std::vector<cv::Point> contour;  // boundary above the cut line
  std::vector<Corner> corners;     // boundary corners
  cv::Mat skeleton;                // joint view: local maxima of the chamfer distance, CV_8U
  std::vector<std::vector<cv::Point>> arm_chains;    // joint view: modified chain codes
  std::vector<Corner> arm_corners;                   // joint view: corners on the arm chains
  std::vector<std::vector<cv::Point>> leg_outlines;  // below the cut line (legs.hpp)
  std::optional<int> floor_row;                      // the feet's lowest row (legs.hpp)
  std::vector<std::string> quality;                  // flags
  std::optional<StepFailure> failure;                // the first step that failed
};

// Front view and arms-side view (T-pose): armpits, shoulders, neck, head top.
ViewAnalysis analyseTPose(const Silhouette& silhouette, const JointOptions& options);
// Adds the elbows, wrists and fingertips of a T-pose view to its analysis (which must have
// the shoulders), from the arm lengths of the joint view; sets analysis.failure on failure.
void locateArmJoints(const Silhouette& silhouette, const BodyParameters& body,
                     const JointOptions& options, ViewAnalysis& analysis);
// Arms-side view: adds the elbows and wrists at `joints`' (the front view's, of the same
// pose) moved by `shift`, and the fingertips beyond them (reach: the arm lengths), to its
// analysis, and measures the arms' centre-line offsets into `body`; sets analysis.failure on
// failure.
void placeArmJointsAt(const Silhouette& silhouette, const Joints2D& joints, cv::Point2d shift,
                      BodyParameters& body, ViewAnalysis& analysis);
// Joint view: shoulders, elbows, wrists and fingertips; fills `body` with the arm lengths.
// `front_shoulders` (may be null) stands in when the joint view shows no armpit. Where `body`
// already holds an arm's centre-line offsets (placeArmJointsAt's), its elbow is placed on the
// bones under the skeleton's axes, and the offsets are kept.
ViewAnalysis analyseJointView(const Silhouette& silhouette, const Joints2D* front_shoulders,
                              const JointOptions& options, BodyParameters& body);
// Side view: head top and the neck (narrowest slice below the head).
ViewAnalysis analyseSideView(const Silhouette& silhouette, const JointOptions& options);

// The legs' band of a standing view (the front T-pose): legs_band_from…legs_band_to of the
// stature above the feet, and the silhouette's extent there. nullopt when it is cut off.
std::optional<RowBand> legsBandOf(const Silhouette& standing, const JointOptions& options);

// Wrist refinement (§5.5): the narrowest vertical slice near `wrist` (within ±window px,
// `dir` pointing from the body outwards) that is a waist — thicker on both sides; `wrist`
// itself when there is none. The outermost waist wins on ties.
cv::Point2d narrowestSlice(const cv::Mat& mask, cv::Point2d wrist, int dir, double window);

// Fingertip by hand segmentation (§7.2.1): the pixel farthest from the wrist of the hand,
// the piece of the silhouette beyond the line through the wrist orthogonal to elbow→wrist
// (within reach_px) where the forearm's axis crosses that line. The thesis verifies a hand
// pixel by the line to the wrist staying inside the silhouette; that line crosses the gaps
// between spread fingers and the notch of the thumb once the silhouette resolves them, so a
// hand pixel is one connected to the hand instead: another part of the body beyond the line,
// not touching the hand, is still left out. nullopt when no such pixel.
std::optional<cv::Point2d> findFingertip(const cv::Mat& mask, cv::Point2d elbow, cv::Point2d wrist,
                                         double reach_px);

}  // namespace bodybooth::vision
