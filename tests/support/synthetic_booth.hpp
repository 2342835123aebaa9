// A synthetic booth for end-to-end tests: a parametric body of capsules and ellipsoids in the
// booth's world frame (metres, Z up, +X the subject's left, +Y the subject's back), seen by
// two pinhole cameras placed like the real booth's, rendered into a capture directory with
// exact masks and projected 2D joints. Seeded: one seed, one person.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

namespace bodybooth::synth {

using Vec3 = Eigen::Vector3d;

struct PinholeCamera {
  Eigen::Matrix3d k;
  Eigen::Matrix3d k_inv;
  Eigen::Matrix3d r;  // camera_from_world rotation
  Vec3 t;             // camera_from_world translation
  cv::Size size;
  Eigen::Vector2d project(const Vec3& world) const;
  Vec3 centre() const { return -r.transpose() * t; }
  // Unit ray direction in world coordinates through pixel (u, v).
  Vec3 ray(double u, double v) const;
};

// The booth's two cameras (as in shared/data/booth-s1) at the given image size.
PinholeCamera frontCamera(cv::Size size);
PinholeCamera sideCamera(cv::Size size);

// Both arms posed alike in the frontal plane, with the angles of the angle files: upper-arm
// elevation above the horizontal, elbow flexion (0 = straight), wrist bend (positive = hand
// turned down). The booth's poses: the T-pose (arms horizontal, palms down), the joint view
// (upper arms 20° below horizontal, forearms 45° above, hands horizontal, palms forward) and
// arms-side (the T-pose with palms forward). The head and neck may lean sideways about the
// neck's base (positive: the head's top towards the subject's left), and the whole person
// may stand beside the booth's spot (positive: a step to the subject's left).
struct Pose {
  double upper_elevation_deg = 0;
  double elbow_flexion_deg = 0;
  double wrist_bend_deg = 0;
  bool palms_forward = false;
  double head_tilt_deg = 0;
  double sideways_m = 0;
  static const Pose TPose, JointView, ArmsSide;
};

// Body proportions, metres.
struct BodyShape {
  double stature = 1.72;
  double shoulder_half_width = 0.18;  // joint to mid-line
  double shoulder_height = 1.42;      // shoulder joints above the floor
  double upper_arm = 0.25;
  double lower_arm = 0.255;
  double hand = 0.19;
  double arm_radius = 0.045;
  double forearm_radius = 0.035;
  // The elbow's axis this far inside the extensor (back) skin, or 0: the bones run along the
  // arm's centre lines. In people the bones run along the arm's back and the muscles bulge on
  // its front: the arm capsules' axes then leave the bone line towards the flexor side, to
  // radius − depth at the elbow. Seen when the palms face forward (the elbow then bends in the
  // image plane). On the sample's mesh the centre lines run 10 mm (forearm) and 20 mm (upper
  // arm) above the bones at the elbow, palms forward.
  double elbow_depth = 0;
  double torso_half_depth = 0.12;
  double hip_height = 0.90;  // the hip joints above the floor
  bool feet_apart = true;    // false: the legs stand together, no gap between them
  // The build, beyond the proportions (each default is the basic body's). Joints never move
  // with them: the shoulder joints stay at ±shoulder_half_width whatever the chest's width.
  double chest_half_width = 0;  // the torso's half-width (0: 0.95 × shoulder_half_width)
  double hip_half_width = 0;    // the pelvis's half-width (0: 0.9 × shoulder_half_width)
  double shoulder_drop = 0;     // sloped shoulders: the line from the neck to a joint falls this
  double bust = 0;              // how far a bust stands forward of the chest (0: none)
  double belly = 0;             // how far a belly stands forward and sideways (0: none)
  double leg_scale = 1;         // the legs' girth against the basic body's
  double knee_height = 0;       // the knee joints above the floor (0: 0.285 × stature)
  double ankle_height = 0;      // the ankle joints above the floor (0: 0.039 × stature)
  double hair = 0;              // the hair's thickness over the skull (stature includes it)
  enum class Top { Sleeveless, ShortSleeves, LongSleeves } top = Top::Sleeveless;
  bool loose_shirt = false;        // the shirt stands 2.5 cm off the torso, down over the hips
  bool skirt = false;              // a skirt from the hips to the knees, over the legs
  cv::Vec3b shirt{220, 220, 225};  // BGR
  cv::Vec3b skin{140, 165, 205};
  cv::Vec3b trousers{70, 100, 130};
  cv::Vec3b hair_colour{40, 45, 50};
};

// A random adult: stature 1.50–1.95 m, proportions within anthropometric ranges, random
// non-blue clothing.
BodyShape randomShape(unsigned seed);
// A person of the booth's varied population: statures 1.45–2.00 m, narrow to broad chests
// (apart from where the shoulder joints are), square to sloped shoulders, busts, bellies,
// narrow to wide hips, thin to heavy limbs, short to long necks, hair, and clothing that
// changes the outline (sleeves, a loose shirt, a skirt: each in turn, every 20 seeds hold
// them all).
BodyShape populationShape(unsigned seed);
// One line that says what build `shape` is, for reports ("1.62 m, broad chest, belly, …").
std::string describeBuild(const BodyShape& shape);

struct Rendered {
  cv::Mat image;  // 8-bit BGR, edges anti-aliased by 3×3 supersampling
  cv::Mat mask;   // 255 where the ray through the pixel centre hits the body
  std::map<std::string, Eigen::Vector2d> joints;  // projected, names as in the scan package
};

// The empty booth: a blue curtain with soft shading and sensor noise.
cv::Mat renderPlate(const PinholeCamera& camera, unsigned noise_seed);
Rendered render(const BodyShape& shape, Pose pose, const PinholeCamera& camera,
                const cv::Mat& plate, unsigned noise_seed);

// How far in `camera`'s image a step of `metres` to the subject's left (Pose::sideways_m)
// moves the body (px; the body stands at the booth's spot, in a plane parallel to the image).
double sidewaysShiftPx(const PinholeCamera& camera, double metres);

// How far the upper arm's and the forearm's centre lines run on the flexor side of the bones
// at the elbow with the palms forward (BodyShape::elbow_depth), in `camera`'s image (px).
struct ElbowOffsets {
  double upper_px = 0;
  double fore_px = 0;
};
ElbowOffsets elbowOffsetsPx(const BodyShape& shape, const PinholeCamera& camera);

// The 3D joints of a pose (shoulders, elbows, wrists, fingertips, head_top, skullbase; hips,
// knees, ankles, and the feet's rear and front ends, heel and toe).
std::map<std::string, Vec3> joints3d(const BodyShape& shape, Pose pose);

// Ground truth of the T-pose's tape measures, from the body's own primitives (exact to well
// under a millimetre): the convex perimeter of the horizontal cut at height z of the body's
// part with x in [x_min, x_max] (the cut there counted to the bound where it crosses it),
// metres; 0 when the plane misses the body there.
double tapeGirth(const BodyShape& shape, double z, double x_min, double x_max);
// The crotch: the lowest height at which the body meets the mid-plane x = 0 (metres, to
// 1 mm; the floor when the legs touch all the way down).
double crotchHeight(const BodyShape& shape);

// The two background plates and the four views of one person, by view name ("front",
// "side", "joint", "arms_side").
struct Capture {
  cv::Mat plate_front;
  cv::Mat plate_side;
  std::map<std::string, Rendered> views;
};
Capture renderCapture(const BodyShape& shape, cv::Size size, unsigned seed);

// Writes renderCapture's images as a capture directory (images/background_*.jpg, tpose_*,
// joint_front, armsside_front: JPEG, quality 95, colour at 4:2:0 as OpenCV writes it) and
// returns the renders by view name.
std::map<std::string, Rendered> writeCapture(const BodyShape& shape,
                                             const std::filesystem::path& dir, cv::Size size,
                                             unsigned seed);

}  // namespace bodybooth::synth
