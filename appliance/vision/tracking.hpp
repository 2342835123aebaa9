// Joint tracking in one frame (thesis §7.2.1, §7.2.3): with the shoulders and the arm
// lengths L_up, L_low and the hand length known from the scan, each arm's elbow lies at L_up
// from the shoulder (first on the skeleton, E', then on the forearm's axis, since the skeleton
// cuts the inner side of a bend; near 90° of flexion where the forearm's and the upper arm's
// axes cross), the wrist at L_low from the elbow on the forearm's axis, and the fingertip at
// the skeleton's end. BodyTracker moves the scan's shoulders sideways in each frame with the
// legs' band, so that a person who stands a step beside the scan's spot keeps their own.
// The skeleton is the path from the shoulder to the arm's end that keeps to the ridge of the
// distance transform (a minimal path with cost 1 / (distance to the boundary + 1)), i.e. the
// medial axis of the arm. The arm's end is the farthest end of the silhouette outwards of the
// shoulder within the arm's reach, so that a flank under the shoulder, and the legs below it,
// are not taken for the arm; a hand that touches something on its way is not taken for a
// fingertip.
//
// Angles (degrees) are those of the frontal plane: upper-arm elevation above the horizontal
// (hanging = −90), elbow flexion = forearm − upper-arm elevation (0 = straight), wrist
// bend = forearm − hand elevation (positive = hand turned down); measured outwards for
// either arm. A joint the frame does not show is "lost", never guessed.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "appliance/vision/segmentation.hpp"
#include "appliance/vision/silhouette.hpp"

namespace bodybooth::vision {

using Vec2 = Eigen::Vector2d;

struct ArmModel {
  Vec2 shoulder;        // px, in the frame's resolution
  double upper_px = 0;  // L_up
  double lower_px = 0;  // L_low
  double hand_px = 0;   // wrist to fingertip
  int outward = 1;      // +1: the arm points to image right (the subject's left), −1: left
  // How far the upper arm's and the forearm's centre lines run on the flexor side of the
  // bones at the elbow (the scan's arms-side view; palms forward the flexor side is up, the
  // side the forearm bends to). 0: the bones run along the centre lines.
  double upper_offset_px = 0;
  double fore_offset_px = 0;
};

struct TrackOptions {
  // Pixels up to this far inwards of the shoulder column still count as the arm.
  double shoulder_margin_px = 2.0;
  // A hand shorter than this fraction of its scan length is not seen: the wrist is lost.
  double min_hand_fraction = 0.5;
  // An arm's end farther than this from the wrist (in hand lengths) is not its fingertip:
  // the hand touches the body or the legs, and the wrist is lost.
  double max_hand_fraction = 1.4;
  // The arm's end lies at most this far from the shoulder along the arm, in arm lengths
  // (L_up + L_low + hand, from the scan).
  double max_reach_fraction = 1.3;
  // Where the skeleton turns back at a sharp elbow before it is L_up from the shoulder, its
  // farthest point is the first elbow estimate if at least this fraction of L_up away; a
  // shorter upper arm is foreshortened or hidden, and lost.
  double min_upper_fraction = 0.85;
  // The elbow is where the forearm's axis meets the circle of L_up about the shoulder unless
  // the axis crosses the circle's radius more steeply than this (|cos| below it: flexion
  // within 60°–120° at 0.5), where the forearm's and the upper arm's axes cross instead.
  double max_elbow_cross_cos = 0.5;
  // Without a forearm axis (too little forearm in view), a skeleton that turns by more than
  // this at E' leaves the elbow unplaced: the arm's joints are lost.
  double max_unrefined_turn_deg = 45.0;
  // The forearm's axis is fitted to its skeleton from this far from the first elbow estimate
  // (on the skeleton at L_up from the shoulder) to this far, in fractions of L_low: the
  // straight part between the elbow's bend and the wrist's (a bent hand's flesh begins
  // before the wrist).
  double forearm_axis_from = 0.3;
  double forearm_axis_to = 0.8;
  // …and no closer than this (fraction of L_low) to the farthest point of a skeleton that
  // ends early, where the arm's piece is cut off (an arm over the head) or hidden.
  double forearm_end_margin = 0.15;
  // Move the scan's shoulders, neck and head top sideways with the legs' band (when the scan
  // has one): a person who stands a step beside the scan's spot is measured about their own
  // shoulders, not the scan's.
  bool follow_body = true;
  // A band whose width differs from the scan's by more than this fraction is not the legs
  // alone (a hand or a bag beside them, another stance, a leg out of the frame): that frame's
  // shift is not measured, and the last measured one stands. Where one side alone changed,
  // the band's middle is off by half the change: at 0.1, 3.5 % of the legs' width.
  double max_legs_width_change = 0.1;
  void check() const;  // throws std::invalid_argument naming the field
};

enum class JointState { Tracked, Lost };

struct TrackedJoint {
  JointState state = JointState::Lost;
  double angle_deg = 0;   // valid when tracked
  double confidence = 0;  // 0 … 1
  std::string reason;     // why it is lost
};

// The joints' names in angle files, in the order of ArmTrack::joint(j).
inline constexpr std::array<const char*, 3> kJointNames = {"shoulder", "elbow", "wrist"};

struct ArmTrack {
  Vec2 shoulder;
  std::optional<Vec2> elbow, wrist, fingertip;
  TrackedJoint shoulder_joint, elbow_joint, wrist_joint;  // θS, θE, θW
  std::vector<cv::Point> skeleton;                        // shoulder → fingertip
  // j = 0, 1, 2: θS, θE, θW.
  const TrackedJoint& joint(size_t j) const {
    return j == 0 ? shoulder_joint : j == 1 ? elbow_joint : wrist_joint;
  }
  TrackedJoint& joint(size_t j) {
    return j == 0 ? shoulder_joint : j == 1 ? elbow_joint : wrist_joint;
  }
};

// `silhouette`: CV_8U, 255 = subject, in the frame's resolution.
ArmTrack trackArm(const cv::Mat& silhouette, const ArmModel& arm, const TrackOptions& options);

// Elevation of a → b above the horizontal, degrees, measured towards `outward`.
double elevationDeg(const Vec2& a, const Vec2& b, int outward);

// What tracking needs of a person's scan: both arms (the subject's left, right), the neck
// joint, the head top and the legs' band (the body's sideways reference; absent in scans
// made before it was measured), in the pixels of a front-camera image of `width` columns.
struct TrackingModel {
  std::array<ArmModel, 2> arms;
  Vec2 neck, head_top;
  std::optional<RowBand> legs;
  int width = 0, height = 0;
  TrackingModel scaledTo(int frame_width) const;  // the same at another resolution
  TrackingModel shiftedBy(double dx) const;       // the body moved dx px sideways
  // The neck's base: the neck joint's column at the shoulders' height. The head leans
  // sideways about it, as the cervical spine bends, not about the skull base.
  Vec2 neckBase() const;
};

// One frame's tracking: both arms and the head's sideways lean (the head top's direction
// from the neck's base against the scan's; nullopt when the head is not found); `silhouette`
// is empty and every joint lost (with the reason) when the frame shows no subject.
//
// The legs' sideways shift since the scan, when this frame measured it, moves the model's
// shoulders (ArmTrack::shoulder); a frame that does not measure it keeps the last shift.
struct BodyTrack {
  std::array<ArmTrack, 2> arms;  // left, right
  std::optional<double> head_tilt_deg;
  std::optional<double> legs_shift_px;
  cv::Mat silhouette;
};

// Tracks frames of one camera against its empty-booth plate (§7.2.1). The plate and the
// model may be at another resolution of the same camera than the frames: both are scaled to
// the first frame. Frames of another shape throw std::invalid_argument naming both sizes.
class BodyTracker {
 public:
  BodyTracker(cv::Mat plate_bgr, TrackingModel model, TrackOptions options = {},
              SegmentationOptions segmentation = {}, SilhouetteOptions silhouette = {});
  BodyTrack track(const cv::Mat& frame_bgr);

 private:
  void prepare(const cv::Mat& frame);
  cv::Mat plate_;
  TrackingModel scan_model_, model_;
  TrackOptions options_;
  SegmentationOptions segmentation_;
  SilhouetteOptions silhouette_;
  std::optional<BackgroundModel> background_;
  double scan_tilt_ = 0;
  double legs_shift_px_ = 0;  // the last measured
};

}  // namespace bodybooth::vision
