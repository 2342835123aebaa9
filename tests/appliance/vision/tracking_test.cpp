// One arm tracked in a synthetic person's exact silhouette (tests/support/synthetic_booth.hpp),
// with the arm model taken from the projected joints: the angles of a clean pose, a flank that
// runs from under the shoulder to the floor, and a hand that rests on something. Then the
// whole tracker on a rendered frame of a person who stands a step beside the scan's spot.
#include "appliance/vision/tracking.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "appliance/vision/joints.hpp"
#include "tests/support/options_check.hpp"
#include "tests/support/synthetic_booth.hpp"

namespace bodybooth::vision {
namespace {

// The front camera at 640×480 and its empty booth.
const synth::PinholeCamera& camera() {
  static const synth::PinholeCamera c = synth::frontCamera({640, 480});
  return c;
}
const cv::Mat& plate() {
  static const cv::Mat p = synth::renderPlate(camera(), 1);
  return p;
}

// A synthetic person in `pose`, filmed by the front camera.
synth::Rendered film(unsigned seed, const synth::Pose& pose) {
  return synth::render(synth::randomShape(seed), pose, camera(), plate(), 2);
}

// An arm as a scan gives it, from the projected joints of person `seed`: the subject's left
// (image right, prefix "l_") or right ("r_").
ArmModel armOf(const synth::Rendered& r, const std::string& side, unsigned seed) {
  auto at = [&](const char* joint) { return r.joints.at(side + joint); };
  const synth::ElbowOffsets offsets = synth::elbowOffsetsPx(synth::randomShape(seed), camera());
  ArmModel arm;
  arm.upper_offset_px = offsets.upper_px;
  arm.fore_offset_px = offsets.fore_px;
  arm.shoulder = at("shoulder");
  arm.upper_px = (at("elbow") - at("shoulder")).norm();
  arm.lower_px = (at("wrist") - at("elbow")).norm();
  arm.hand_px = (at("fingertip") - at("wrist")).norm();
  arm.outward = side == "l_" ? 1 : -1;
  return arm;
}
ArmModel leftArm(const synth::Rendered& r, unsigned seed) {
  return armOf(r, "l_", seed);
}

class TrackArmTest : public ::testing::Test {
 protected:
  void SetUp() override { pose(-40, 30, 10); }
  void pose(double upper_deg, double elbow_deg, double wrist_deg) {
    pose_.upper_elevation_deg = upper_deg;
    pose_.elbow_flexion_deg = elbow_deg;
    pose_.wrist_bend_deg = wrist_deg;
    pose_.palms_forward = true;
    rendered_ = film(7, pose_);
    arm_ = leftArm(rendered_, 7);
  }
  Eigen::Vector2d joint(const char* name) const { return rendered_.joints.at(name); }
  static cv::Point pixel(const Eigen::Vector2d& p) {
    return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
  }
  void expectTheArmsAngles(const ArmTrack& t, bool wrist) const {
    ASSERT_EQ(t.shoulder_joint.state, JointState::Tracked) << t.shoulder_joint.reason;
    ASSERT_EQ(t.elbow_joint.state, JointState::Tracked) << t.elbow_joint.reason;
    EXPECT_NEAR(t.shoulder_joint.angle_deg, pose_.upper_elevation_deg, 3.0);
    EXPECT_NEAR(t.elbow_joint.angle_deg, pose_.elbow_flexion_deg, 5.0);
    if (wrist) {
      ASSERT_EQ(t.wrist_joint.state, JointState::Tracked) << t.wrist_joint.reason;
      EXPECT_NEAR(t.wrist_joint.angle_deg, pose_.wrist_bend_deg, 8.0);
    }
  }
  synth::Pose pose_;
  synth::Rendered rendered_;
  ArmModel arm_;
};

TEST_F(TrackArmTest, ACleanPoseGivesItsAngles) {
  expectTheArmsAngles(trackArm(rendered_.mask, arm_, {}), true);
}

// The skeleton cuts the inner side of a bent elbow: its point at L_up from the shoulder lies
// off both limbs' axes. The elbow is found on the forearm's axis, at L_up from the shoulder.
TEST_F(TrackArmTest, ABentElbowIsOnTheForearmsAxisNotOnTheSkeletonsInnerCut) {
  pose(-20, 60, 0);
  const ArmTrack t = trackArm(rendered_.mask, arm_, {});
  expectTheArmsAngles(t, true);
  ASSERT_TRUE(t.elbow && t.wrist);
  std::vector<Eigen::Vector2d> on_skeleton;
  for (const cv::Point& p : t.skeleton) {
    if ((Eigen::Vector2d(p.x, p.y) - arm_.shoulder).norm() >= arm_.upper_px) {
      on_skeleton.emplace_back(p.x, p.y);
      break;
    }
  }
  ASSERT_EQ(on_skeleton.size(), 1u);
  const double skeleton_error = (on_skeleton[0] - joint("l_elbow")).norm();
  const double elbow_error = (*t.elbow - joint("l_elbow")).norm();
  std::printf("elbow %.2f px from the truth; the skeleton at L_up %.2f px\n", elbow_error,
              skeleton_error);
  EXPECT_LT(elbow_error, 1.5);
  EXPECT_GT(skeleton_error, 2.0 * elbow_error);
  EXPECT_LT((*t.wrist - joint("l_wrist")).norm(), 2.0);
}

// A flank straight under the shoulder, running down to the floor: far longer than the arm,
// and not the arm.
TEST_F(TrackArmTest, AFlankUnderTheShoulderIsNotTheArm) {
  cv::Mat mask = rendered_.mask.clone();
  const cv::Point s = pixel(joint("l_shoulder"));
  cv::rectangle(mask, {s.x - 6, s.y}, {s.x + 1, mask.rows - 1}, cv::Scalar(255), cv::FILLED);
  const ArmTrack t = trackArm(mask, arm_, {});
  expectTheArmsAngles(t, true);
  ASSERT_TRUE(t.fingertip.has_value());
  EXPECT_LT((*t.fingertip - joint("l_fingertip")).norm(), 3.0);
}

// The hand on something that reaches the floor (a prop, a shadow the plate does not have):
// the shoulder and the elbow are still seen, the wrist is lost, not guessed.
TEST_F(TrackArmTest, AHandOnSomethingLosesTheWrist) {
  cv::Mat mask = rendered_.mask.clone();
  const cv::Point f = pixel(joint("l_fingertip"));
  cv::rectangle(mask, {f.x - 4, f.y - 2}, {f.x + 4, mask.rows - 1}, cv::Scalar(255), cv::FILLED);
  const ArmTrack t = trackArm(mask, arm_, {});
  expectTheArmsAngles(t, false);
  EXPECT_EQ(t.wrist_joint.state, JointState::Lost);
  EXPECT_FALSE(t.wrist_joint.reason.empty());
  EXPECT_FALSE(t.fingertip.has_value());
}

// People whose bones run along the arm's back (synth::BodyShape::elbow_depth), as people's do:
// palms forward, the limbs' centre lines run above the bones, most at the elbow. With the
// scan's offsets the elbow is placed on the bones; taken as centred, it reads the angles of
// the centre lines.
TEST(TrackArmBonesTest, TheElbowIsOnTheBonesUnderTheArmsCentreLines) {
  for (const unsigned seed : {3u, 7u}) {
    synth::BodyShape shape = synth::randomShape(seed);
    shape.elbow_depth = 0.02 * shape.stature / 1.72;
    const synth::ElbowOffsets offsets = synth::elbowOffsetsPx(shape, camera());
    for (const auto& [upper, elbow] : {std::pair{-40.0, 30.0}, std::pair{-20.0, 60.0},
                                       std::pair{0.0, 45.0}, std::pair{20.0, 20.0}}) {
      synth::Pose pose;
      pose.upper_elevation_deg = upper;
      pose.elbow_flexion_deg = elbow;
      pose.palms_forward = true;
      const synth::Rendered r = synth::render(shape, pose, camera(), plate(), 2);
      ArmModel arm = leftArm(r, seed);
      arm.upper_offset_px = offsets.upper_px;
      arm.fore_offset_px = offsets.fore_px;
      const ArmTrack t = trackArm(r.mask, arm, {});
      ArmModel centred = arm;
      centred.upper_offset_px = centred.fore_offset_px = 0.0;
      const ArmTrack c = trackArm(r.mask, centred, {});
      const std::string where = "seed " + std::to_string(seed) + ", pose " + std::to_string(upper) +
                                " / " + std::to_string(elbow);
      ASSERT_EQ(t.elbow_joint.state, JointState::Tracked) << where << ": " << t.elbow_joint.reason;
      ASSERT_EQ(c.elbow_joint.state, JointState::Tracked) << where << ": " << c.elbow_joint.reason;
      const Eigen::Vector2d truth = r.joints.at("l_elbow");
      const double on_bones = (*t.elbow - truth).norm(), on_centre = (*c.elbow - truth).norm();
      std::printf(
          "%s: elbow %.2f px from the truth (%.2f taken as centred), shoulder %.1f° "
          "elbow %.1f°\n",
          where.c_str(), on_bones, on_centre, t.shoulder_joint.angle_deg, t.elbow_joint.angle_deg);
      EXPECT_LT(on_bones, 1.0) << where;
      EXPECT_GT(on_centre, on_bones + 0.5) << where;
      EXPECT_NEAR(t.shoulder_joint.angle_deg, upper, 2.0) << where;
      EXPECT_NEAR(t.elbow_joint.angle_deg, elbow, 3.0) << where;
    }
  }
}

// Two people, the upper arm from 60° below to 20° above the horizontal, the elbow straight to
// bent 120° (past the circle construction's ill-conditioned 90°), the hand bent down or up:
// every shoulder and elbow is tracked within 3° and 5°, every wrist within 8° or lost with a
// reason (a hand that reaches inwards of the shoulder is cut off by the arm's piece).
TEST(TrackArmSweepTest, EveryReadingIsRightOrLostAcrossElbowFlexions) {
  int wrists = 0;
  for (const unsigned seed : {1u, 4u}) {
    for (const double upper : {-60.0, -20.0, 20.0}) {
      for (const double elbow : {0.0, 45.0, 90.0, 120.0}) {
        for (const double wrist : {-15.0, 20.0}) {
          synth::Pose pose;
          pose.upper_elevation_deg = upper;
          pose.elbow_flexion_deg = elbow;
          pose.wrist_bend_deg = wrist;
          pose.palms_forward = true;
          const synth::Rendered r = film(seed, pose);
          const ArmTrack t = trackArm(r.mask, leftArm(r, seed), {});
          const std::string where = "seed " + std::to_string(seed) + ", pose " +
                                    std::to_string(upper) + " / " + std::to_string(elbow) + " / " +
                                    std::to_string(wrist);
          ASSERT_EQ(t.shoulder_joint.state, JointState::Tracked) << where;
          ASSERT_EQ(t.elbow_joint.state, JointState::Tracked) << where;
          EXPECT_NEAR(t.shoulder_joint.angle_deg, upper, 3.0) << where;
          EXPECT_NEAR(t.elbow_joint.angle_deg, elbow, 5.0) << where;
          if (t.wrist_joint.state == JointState::Tracked) {
            EXPECT_NEAR(t.wrist_joint.angle_deg, wrist, 8.0) << where;
            ++wrists;
          } else {
            EXPECT_FALSE(t.wrist_joint.reason.empty()) << where;
          }
        }
      }
    }
  }
  EXPECT_GE(wrists, 40);  // of 48
}

// An arm raised 60° with the forearm bent over the head: the arm's piece of the silhouette ends
// at the shoulder's column, so the skeleton stops short of the wrist. Where the forearm's axis
// was fitted up to that cut end, the shoulder read 9–19° off; now every reading is right or
// lost.
TEST(TrackArmOverHeadTest, AForearmOverTheHeadIsRightOrLost) {
  int shoulders = 0;
  for (const unsigned seed : {1u, 4u, 7u}) {
    for (const double elbow : {75.0, 90.0}) {
      synth::Pose pose;
      pose.upper_elevation_deg = 60.0;
      pose.elbow_flexion_deg = elbow;
      pose.palms_forward = true;
      const synth::Rendered r = film(seed, pose);
      const ArmTrack t = trackArm(r.mask, leftArm(r, seed), {});
      const std::string where = "seed " + std::to_string(seed) + ", elbow " + std::to_string(elbow);
      shoulders += t.shoulder_joint.state == JointState::Tracked;
      for (const auto& [joint, truth, tolerance] :
           {std::tuple{&t.shoulder_joint, 60.0, 3.0}, std::tuple{&t.elbow_joint, elbow, 5.0}}) {
        if (joint->state == JointState::Tracked) {
          EXPECT_NEAR(joint->angle_deg, truth, tolerance) << where;
        } else {
          EXPECT_FALSE(joint->reason.empty()) << where;
        }
      }
    }
  }
  // Losing every reading is no answer: the three arms whose cut-off forearm still shows
  // enough of its axis keep their shoulders.
  std::printf("%d of 6 shoulders tracked\n", shoulders);
  EXPECT_GE(shoulders, 3);
}

// Options out of range are refused, naming the field.
TEST(TrackOptionsTest, OutOfRangeNamesTheField) {
  TrackOptions o;
  EXPECT_NO_THROW(o.check());
  o.forearm_axis_from = 0.9;
  testing_support::expectRefusedNaming(o, "forearm_axis_from");
  o = {};
  o.forearm_axis_to = 1.5;
  testing_support::expectRefusedNaming(o, "forearm_axis_to");
  o = {};
  o.min_upper_fraction = 0;
  testing_support::expectRefusedNaming(o, "min_upper_fraction");
  o = {};
  o.max_elbow_cross_cos = 2;
  testing_support::expectRefusedNaming(o, "max_elbow_cross_cos");
  o = {};
  o.max_unrefined_turn_deg = -1;
  testing_support::expectRefusedNaming(o, "max_unrefined_turn_deg");
  o = {};
  o.forearm_end_margin = 0.6;
  testing_support::expectRefusedNaming(o, "forearm_end_margin");
  o = {};
  o.max_reach_fraction = 0.5;
  testing_support::expectRefusedNaming(o, "max_reach_fraction");
  o = {};
  o.shoulder_margin_px = -1;
  testing_support::expectRefusedNaming(o, "shoulder_margin_px");
  o = {};
  o.max_legs_width_change = 0;
  testing_support::expectRefusedNaming(o, "max_legs_width_change");
}

// A person scanned at the booth's spot, then filmed 3 cm to their left of it: the tracker
// moves the scan's shoulders with the legs' band and reads the angles about them.
TEST(BodyTrackerTest, TheShouldersFollowTheLegs) {
  const synth::Rendered scan = film(4, synth::Pose::TPose);
  TrackingModel model;
  model.arms = {armOf(scan, "l_", 4), armOf(scan, "r_", 4)};
  model.neck = scan.joints.at("skullbase");
  model.head_top = scan.joints.at("head_top");
  model.width = 640;
  model.height = 480;
  Silhouette standing;
  standing.mask = scan.mask;
  standing.bbox = cv::boundingRect(scan.mask);
  model.legs = legsBandOf(standing, {});
  ASSERT_TRUE(model.legs);

  synth::Pose pose;
  pose.upper_elevation_deg = -60;
  pose.elbow_flexion_deg = 20;
  pose.palms_forward = true;
  pose.sideways_m = 0.03;
  const double step = synth::sidewaysShiftPx(camera(), pose.sideways_m);
  const synth::Rendered aside = film(4, pose);

  BodyTracker follows(plate(), model);
  const BodyTrack t = follows.track(aside.image);
  ASSERT_TRUE(t.legs_shift_px);
  EXPECT_NEAR(*t.legs_shift_px, step, 0.5);
  for (const ArmTrack& arm : t.arms) {
    ASSERT_EQ(arm.shoulder_joint.state, JointState::Tracked) << arm.shoulder_joint.reason;
    EXPECT_NEAR(arm.shoulder_joint.angle_deg, -60, 1.5);
    EXPECT_NEAR(arm.elbow_joint.angle_deg, 20, 2.0);
  }
  ASSERT_TRUE(t.head_tilt_deg);
  EXPECT_NEAR(*t.head_tilt_deg, 0, 1.0);
  EXPECT_DOUBLE_EQ(t.arms[0].shoulder.x(), model.arms[0].shoulder.x() + *t.legs_shift_px);

  // A bag beside the legs widens the band: that frame measures no shift, and the last one
  // stands.
  cv::Mat bag = aside.image.clone();
  const cv::Rect legs =
      cv::boundingRect(aside.mask.rowRange(model.legs->top_row, model.legs->bottom_row + 1));
  cv::rectangle(bag, cv::Rect(legs.x + legs.width, model.legs->top_row - 10, legs.width / 2, 60),
                cv::Scalar(40, 40, 160), cv::FILLED);
  const BodyTrack with_bag = follows.track(bag);
  EXPECT_FALSE(with_bag.legs_shift_px);
  EXPECT_DOUBLE_EQ(with_bag.arms[0].shoulder.x(), t.arms[0].shoulder.x());

  // Without following, the scan's shoulders stay put and the step shows in the angles.
  TrackOptions fixed;
  fixed.follow_body = false;
  BodyTracker stays(plate(), model, fixed);
  const BodyTrack s = stays.track(aside.image);
  EXPECT_FALSE(s.legs_shift_px);
  EXPECT_DOUBLE_EQ(s.arms[0].shoulder.x(), model.arms[0].shoulder.x());
  for (size_t a = 0; a < 2; ++a)
    std::printf(
        "3 cm step (%.2f px), %s arm: shoulder %.2f°, elbow %.2f° following the legs; "
        "%.2f°, %.2f° fixed (truth -60°, 20°)\n",
        step, a == 0 ? "left" : "right", t.arms[a].shoulder_joint.angle_deg,
        t.arms[a].elbow_joint.angle_deg, s.arms[a].shoulder_joint.angle_deg,
        s.arms[a].elbow_joint.angle_deg);
  std::printf("head tilt %.2f° following the legs, %.2f° fixed (truth 0°)\n", *t.head_tilt_deg,
              s.head_tilt_deg.value_or(NAN));
}

}  // namespace
}  // namespace bodybooth::vision
