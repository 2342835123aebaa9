#include "appliance/vision/joints.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>

#include "appliance/vision/silhouette.hpp"
#include "tests/support/options_check.hpp"
#include "tests/support/synthetic_booth.hpp"

namespace bodybooth::vision {
namespace {

// A horizontal arm pointing right: a forearm 20 px thick narrowing to a 12 px wrist at
// x = 150, then a hand 30 px tall.
cv::Mat armWithWaist(int hand_height) {
  cv::Mat m = cv::Mat::zeros(120, 240, CV_8UC1);
  for (int x = 40; x < 200; ++x) {
    int half = 10;
    if (x >= 135 && x <= 165)
      half = 6 + std::abs(x - 150) * 4 / 15;  // the waist
    if (x > 165)
      half = hand_height / 2;
    cv::line(m, {x, 60 - half}, {x, 60 + half}, 255);
  }
  return m;
}

TEST(JointsTest, NarrowestSliceFindsTheWaist) {
  const cv::Mat m = armWithWaist(30);
  const cv::Point2d w = narrowestSlice(m, {144.0, 60.0}, +1, 12.0);
  EXPECT_NEAR(w.x, 150.0, 1.0);
  EXPECT_NEAR(w.y, 60.0, 0.5);
}

TEST(JointsTest, NarrowestSliceKeepsTheEstimateWithoutAWaist) {
  // A hand seen edge-on is thinner than the wrist: no waist, so no move into the hand.
  cv::Mat m = cv::Mat::zeros(120, 240, CV_8UC1);
  cv::rectangle(m, cv::Rect(40, 50, 110, 21), 255, cv::FILLED);  // forearm, 21 px
  cv::rectangle(m, cv::Rect(150, 55, 50, 11), 255, cv::FILLED);  // edge-on hand, 11 px
  const cv::Point2d w = narrowestSlice(m, {147.0, 60.0}, +1, 10.0);
  EXPECT_EQ(w, cv::Point2d(147.0, 60.0));
}

TEST(JointsTest, FingertipIsTheFarthestPixelOfTheHand) {
  cv::Mat m = cv::Mat::zeros(120, 240, CV_8UC1);
  cv::rectangle(m, cv::Rect(40, 50, 120, 20), 255, cv::FILLED);  // forearm
  cv::rectangle(m, cv::Rect(160, 52, 40, 16), 255, cv::FILLED);  // hand, tip at x = 199
  // A blob above the hand, attached only behind the wrist: not part of the hand.
  cv::rectangle(m, cv::Rect(100, 10, 110, 8), 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(100, 10, 8, 45), 255, cv::FILLED);
  const auto tip = findFingertip(m, {100.0, 60.0}, {160.0, 60.0}, 80.0);
  ASSERT_TRUE(tip.has_value());
  EXPECT_EQ(tip->x, 199.0);
  EXPECT_GE(tip->y, 52.0);
  EXPECT_LE(tip->y, 67.0);
}

TEST(JointsTest, TheFingertipsLineToTheWristMayCrossTheThumbsNotch) {
  cv::Mat m = cv::Mat::zeros(120, 240, CV_8UC1);
  cv::rectangle(m, cv::Rect(40, 50, 120, 20), 255, cv::FILLED);  // forearm
  cv::rectangle(m, cv::Rect(160, 52, 30, 17), 255, cv::FILLED);  // palm
  cv::rectangle(m, cv::Rect(178, 62, 12, 7), 0, cv::FILLED);     // the thumb's notch, open below
  cv::rectangle(m, cv::Rect(190, 60, 25, 7), 255, cv::FILLED);   // a finger, tip at (214, 66)
  // The straight line from the tip to the wrist runs through the notch (at x = 185, y ≈ 63).
  ASSERT_EQ(m.at<uint8_t>(63, 185), 0);
  const auto tip = findFingertip(m, {100.0, 60.0}, {160.0, 60.0}, 80.0);
  ASSERT_TRUE(tip.has_value());
  EXPECT_EQ(*tip, cv::Point2d(214.0, 66.0));
}

// The corner thresholds are fractions of the body's height, and the armpit corner is the
// minimum of sampled opening angles. A few rows more or less at the feet (a shadow kept or
// not) must not move the shoulders by the pixel a discrete corner jumps.
TEST(JointsTest, TheShouldersDoNotJumpWithTheBodysHeight) {
  const synth::PinholeCamera camera = synth::frontCamera({1280, 960});
  for (const unsigned seed : {3u, 8u}) {
    const synth::Rendered r = synth::render(synth::randomShape(seed), synth::Pose::TPose, camera,
                                            synth::renderPlate(camera, 1), 2);
    const cv::Rect box = cv::boundingRect(r.mask);
    double lo[2] = {1e9, 1e9};
    double hi[2] = {-1e9, -1e9};
    for (int extra = 0; extra <= 8; ++extra) {
      cv::Mat m = r.mask.clone();
      // The feet's lowest row, repeated `extra` rows further down.
      for (int k = 1; k <= extra; ++k)
        m.row(box.y + box.height - 1).copyTo(m.row(box.y + box.height - 1 + k));
      const SilhouetteResult s = extractSilhouette(m, SilhouetteOptions{});
      ASSERT_TRUE(s.silhouette) << s.failure->reason;
      const ViewAnalysis a = analyseTPose(*s.silhouette, JointOptions{});
      ASSERT_FALSE(a.failure) << a.failure->step << ": " << a.failure->reason;
      for (int i = 0; i < 2; ++i) {
        const double x = a.joints.at(i ? "r_shoulder" : "l_shoulder").x;
        lo[i] = std::min(lo[i], x);
        hi[i] = std::max(hi[i], x);
      }
    }
    EXPECT_LT(hi[0] - lo[0], 0.75) << "seed " << seed << " l_shoulder";
    EXPECT_LT(hi[1] - lo[1], 0.75) << "seed " << seed << " r_shoulder";
  }
}

// The head's top is where the hair's edge is, and the refinement decides that edge pixel
// by pixel: a lone pixel above it, or a top row that kept only a few of its pixels, must not
// move the head top by more than that row.
TEST(JointsTest, TheHeadTopIsTheCrownNotAStrayPixelOfTheHairsEdge) {
  const synth::PinholeCamera camera = synth::frontCamera({1280, 960});
  for (const unsigned seed : {3u, 8u}) {
    const synth::Rendered r = synth::render(synth::randomShape(seed), synth::Pose::TPose, camera,
                                            synth::renderPlate(camera, 1), 2);
    auto headTop = [](const cv::Mat& m) {
      const SilhouetteResult s = extractSilhouette(m, SilhouetteOptions{});
      EXPECT_TRUE(s.silhouette);
      const ViewAnalysis a = analyseTPose(*s.silhouette, JointOptions{});
      EXPECT_FALSE(a.failure);
      return a.joints.at("head_top");
    };
    const cv::Point2d top = headTop(r.mask);
    const int row = static_cast<int>(top.y);
    std::vector<int> columns;
    for (int x = 0; x < r.mask.cols; ++x) {
      if (r.mask.at<uint8_t>(row, x))
        columns.push_back(x);
    }
    ASSERT_GE(columns.size(), 4u) << "seed " << seed;
    cv::Mat stray = r.mask.clone();
    stray.at<uint8_t>(row - 1, columns.back()) = 255;
    EXPECT_EQ(headTop(stray), top) << "seed " << seed;
    // Only the row's last two pixels kept: the crown's middle stays within a pixel.
    cv::Mat thinned = r.mask.clone();
    for (size_t i = 0; i + 2 < columns.size(); ++i)
      thinned.at<uint8_t>(row, columns[i]) = 0;
    const cv::Point2d moved = headTop(thinned);
    EXPECT_EQ(moved.y, top.y) << "seed " << seed;
    EXPECT_NEAR(moved.x, top.x, 1.0) << "seed " << seed << ", top row " << columns.size() << " px";
  }
}

// The joint view as people hold it: the upper arms anywhere from nearly horizontal to well
// below, the forearms 45° above horizontal, on people the other tests have not seen.
TEST(JointsTest, TheJointViewFindsTheElbowsOfFlatOrLowUpperArms) {
  const synth::PinholeCamera camera = synth::frontCamera({1280, 960});
  const cv::Mat plate = synth::renderPlate(camera, 1);
  for (const unsigned seed : {2u, 5u, 9u}) {
    const synth::BodyShape shape = synth::randomShape(seed);
    const synth::Rendered tpose = synth::render(shape, synth::Pose::TPose, camera, plate, 2);
    const SilhouetteResult front = extractSilhouette(tpose.mask, SilhouetteOptions{});
    ASSERT_TRUE(front.silhouette) << front.failure->reason;
    const ViewAnalysis shoulders = analyseTPose(*front.silhouette, JointOptions{});
    ASSERT_FALSE(shoulders.failure) << shoulders.failure->reason;
    for (const double upper : {-6.0, -10.0, -15.0, -20.0, -30.0}) {
      synth::Pose pose = synth::Pose::JointView;
      pose.upper_elevation_deg = upper;
      pose.elbow_flexion_deg = 45.0 - upper;
      const synth::Rendered r = synth::render(shape, pose, camera, plate, 3);
      const SilhouetteResult s = extractSilhouette(r.mask, SilhouetteOptions{});
      ASSERT_TRUE(s.silhouette) << s.failure->reason;
      BodyParameters body;
      const ViewAnalysis a =
          analyseJointView(*s.silhouette, &shoulders.joints, JointOptions{}, body);
      ASSERT_FALSE(a.failure) << "seed " << seed << ", upper arms " << upper
                              << "°: " << a.failure->step << ": " << a.failure->reason;
      for (const char* joint : {"l_elbow", "r_elbow", "l_wrist", "r_wrist"}) {
        const cv::Point2d found = a.joints.at(joint);
        const Eigen::Vector2d truth = r.joints.at(joint);
        EXPECT_LT(std::hypot(found.x - truth.x(), found.y - truth.y()), 5.0)
            << "seed " << seed << ", upper arms " << upper << "°: " << joint;
      }
    }
  }
}

// Elbows bent too little for the joint view (the pose asks for 65°): the arms are found, and
// the view fails its pose check naming the elbow and what to do, rather than measuring arm
// lengths from a bend the corners cannot place.
TEST(JointsTest, TheJointViewAsksForMoreBentElbows) {
  const synth::PinholeCamera camera = synth::frontCamera({1280, 960});
  const cv::Mat plate = synth::renderPlate(camera, 1);
  const synth::BodyShape shape = synth::randomShape(5);
  const synth::Rendered tpose = synth::render(shape, synth::Pose::TPose, camera, plate, 2);
  const SilhouetteResult front = extractSilhouette(tpose.mask, SilhouetteOptions{});
  ASSERT_TRUE(front.silhouette) << front.failure->reason;
  const ViewAnalysis shoulders = analyseTPose(*front.silhouette, JointOptions{});
  ASSERT_FALSE(shoulders.failure) << shoulders.failure->reason;
  synth::Pose pose = synth::Pose::JointView;
  pose.upper_elevation_deg = -5.0;
  pose.elbow_flexion_deg = 24.0;  // the forearms 19° above horizontal
  const synth::Rendered r = synth::render(shape, pose, camera, plate, 3);
  const SilhouetteResult s = extractSilhouette(r.mask, SilhouetteOptions{});
  ASSERT_TRUE(s.silhouette) << s.failure->reason;
  BodyParameters body;
  const ViewAnalysis a = analyseJointView(*s.silhouette, &shoulders.joints, JointOptions{}, body);
  ASSERT_TRUE(a.failure);
  EXPECT_EQ(a.failure->step, "pose check") << a.failure->reason;
  EXPECT_NE(a.failure->reason.find("elbow is bent"), std::string::npos) << a.failure->reason;
  EXPECT_NE(a.failure->reason.find("bend both elbows more"), std::string::npos);
  // The same pose passes when the check allows it.
  JointOptions lenient;
  lenient.min_elbow_flexion_deg = 10.0;
  BodyParameters measured;
  const ViewAnalysis b = analyseJointView(*s.silhouette, &shoulders.joints, lenient, measured);
  EXPECT_FALSE(b.failure) << b.failure->step << ": " << b.failure->reason;
}

// Palms forward, the arm's centre lines run above its bones (the muscles bulge on the arm's
// front): the arms-side view takes the bones from the front view and measures those offsets,
// on people with centred and with eccentric arms. A front view's arm that is not in this
// view (the arms moved between the shots) is refused, naming the arm.
TEST(JointsTest, TheArmsSideViewMeasuresHowFarTheArmsRunAboveTheirBones) {
  const synth::PinholeCamera camera = synth::frontCamera({1280, 960});
  const cv::Mat plate = synth::renderPlate(camera, 1);
  for (const unsigned seed : {3u, 6u}) {
    for (const bool eccentric : {false, true}) {
      synth::BodyShape shape = synth::randomShape(seed);
      shape.elbow_depth = eccentric ? 0.02 * shape.stature / 1.72 : 0.0;
      const synth::Rendered r = synth::render(shape, synth::Pose::ArmsSide, camera, plate, 2);
      const SilhouetteResult s = extractSilhouette(r.mask, SilhouetteOptions{});
      ASSERT_TRUE(s.silhouette) << s.failure->reason;
      Joints2D bones;
      for (const char* joint :
           {"l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist"}) {
        bones[joint] = {r.joints.at(joint).x(), r.joints.at(joint).y()};
      }
      BodyParameters body;
      for (auto* arm : {&body.left, &body.right}) {
        *arm = ArmLengths{};
        (*arm)->lower_px = (r.joints.at("l_wrist") - r.joints.at("l_elbow")).norm();
      }
      ViewAnalysis a;
      placeArmJointsAt(*s.silhouette, bones, {0.0, 0.0}, body, a);
      ASSERT_FALSE(a.failure) << a.failure->step << ": " << a.failure->reason;
      const synth::ElbowOffsets truth = synth::elbowOffsetsPx(shape, camera);
      for (const auto& arm : {body.left, body.right}) {
        std::printf("seed %u%s: upper arm %.2f px (truth %.2f), forearm %.2f px (truth %.2f)\n",
                    seed, eccentric ? " eccentric" : "", arm->upper_offset_px, truth.upper_px,
                    arm->fore_offset_px, truth.fore_px);
        EXPECT_NEAR(arm->upper_offset_px, truth.upper_px, 1.0) << "seed " << seed;
        EXPECT_NEAR(arm->fore_offset_px, truth.fore_px, 0.5) << "seed " << seed;
      }
      EXPECT_EQ(a.joints.at("l_elbow"), bones.at("l_elbow"));
      EXPECT_TRUE(a.joints.contains("l_fingertip") && a.joints.contains("r_fingertip"));
      ViewAnalysis moved;
      placeArmJointsAt(*s.silhouette, bones, {0.0, -60.0}, body, moved);
      ASSERT_TRUE(moved.failure);
      EXPECT_NE(moved.failure->reason.find("left arm"), std::string::npos) << moved.failure->reason;
    }
  }
}

// In the joint view the arms are palms forward and bent in the image: on people whose bones
// run along the arm's back, the skeleton's axes cross on the bend's inner side. Given the
// arms-side view's offsets, the elbows are on the bones, and the lengths follow.
TEST(JointsTest, TheJointViewPlacesTheElbowsOnTheBonesGivenTheOffsets) {
  const synth::PinholeCamera camera = synth::frontCamera({1280, 960});
  const cv::Mat plate = synth::renderPlate(camera, 1);
  for (const unsigned seed : {4u, 8u}) {
    synth::BodyShape shape = synth::randomShape(seed);
    shape.elbow_depth = 0.02 * shape.stature / 1.72;
    const synth::Rendered tpose = synth::render(shape, synth::Pose::TPose, camera, plate, 2);
    const SilhouetteResult front = extractSilhouette(tpose.mask, SilhouetteOptions{});
    ASSERT_TRUE(front.silhouette) << front.failure->reason;
    const ViewAnalysis shoulders = analyseTPose(*front.silhouette, JointOptions{});
    ASSERT_FALSE(shoulders.failure) << shoulders.failure->reason;
    const synth::Rendered r = synth::render(shape, synth::Pose::JointView, camera, plate, 3);
    const SilhouetteResult s = extractSilhouette(r.mask, SilhouetteOptions{});
    ASSERT_TRUE(s.silhouette) << s.failure->reason;
    BodyParameters centred;
    const ViewAnalysis c =
        analyseJointView(*s.silhouette, &shoulders.joints, JointOptions{}, centred);
    ASSERT_FALSE(c.failure) << c.failure->reason;
    const synth::ElbowOffsets offsets = synth::elbowOffsetsPx(shape, camera);
    BodyParameters body;
    body.left = body.right = ArmLengths{};
    for (auto* arm : {&body.left, &body.right}) {
      (*arm)->upper_offset_px = offsets.upper_px;
      (*arm)->fore_offset_px = offsets.fore_px;
    }
    const ViewAnalysis a = analyseJointView(*s.silhouette, &shoulders.joints, JointOptions{}, body);
    ASSERT_FALSE(a.failure) << a.failure->reason;
    for (const char* joint : {"l_elbow", "r_elbow"}) {
      const Eigen::Vector2d truth = r.joints.at(joint);
      const auto off = [&](const ViewAnalysis& v) {
        const cv::Point2d p = v.joints.at(joint);
        return std::hypot(p.x - truth.x(), p.y - truth.y());
      };
      std::printf("seed %u %s: %.2f px on the bones, %.2f px taken as centred\n", seed, joint,
                  off(a), off(c));
      EXPECT_LT(off(a), 2.0) << "seed " << seed << " " << joint;
      EXPECT_GT(off(c), off(a) + 2.0) << "seed " << seed << " " << joint;
    }
    const double truth_upper = (r.joints.at("l_elbow") - r.joints.at("l_shoulder")).norm();
    EXPECT_NEAR(body.left->upper_px, truth_upper, 3.0) << "seed " << seed;
    EXPECT_DOUBLE_EQ(body.left->fore_offset_px, offsets.fore_px);  // kept
  }
}

// Options out of range are refused, naming the field.
TEST(JointsTest, OptionsOutOfRangeNameTheField) {
  JointOptions{}.check();
  JointOptions o;
  o.contour_t_arm = 0.0;
  testing_support::expectRefusedNaming(o, "contour_t_arm");
  o = {};
  o.wrist_flare = 1.5;
  testing_support::expectRefusedNaming(o, "wrist_flare");
  o = {};
  o.legs_band_to = 0.1;
  testing_support::expectRefusedNaming(o, "legs_band_from and legs_band_to");
}

}  // namespace
}  // namespace bodybooth::vision
