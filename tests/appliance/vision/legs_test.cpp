// The lower body's 2D joints on the exact masks of the two bundled photoreal people (their
// rigs' hip, knee and ankle joints projected), and on the shapes that part the legs or do not.
#include "appliance/vision/legs.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/booth_truth.hpp"
#include "tests/support/options_check.hpp"

namespace bodybooth::vision {
namespace {

namespace fs = std::filesystem;
using testing_support::readJson;

Silhouette silhouetteOf(const cv::Mat& mask) {
  SilhouetteResult r = extractSilhouette(mask, SilhouetteOptions{});
  EXPECT_FALSE(r.failure) << r.failure->step << ": " << r.failure->reason;
  return *r.silhouette;
}

struct Person {
  const char* name;
  fs::path dir;
};

class PhotorealLegs : public ::testing::TestWithParam<Person> {};

TEST_P(PhotorealLegs, JointsLieNearTheRigsJointsInBothViews) {
  const fs::path dir = GetParam().dir;
  const auto gt = readJson(dir / "gt_tpose.json");
  LegOptions options;
  double worst_front = 0, worst_side = 0;
  for (const char* view : {"front", "side"}) {
    const cv::Mat mask = cv::imread(
        (dir / "masks" / ("tpose_" + std::string(view) + ".png")).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(mask.empty());
    Silhouette s = silhouetteOf(mask);
    const bool front = std::string(view) == "front";
    if (!front)
      s.cut_row.reset();  // as the pipeline does: the side camera sees no gap
    ViewAnalysis a;
    if (front)
      locateLegJoints(s, options, a);
    else
      locateSideLegJoints(s, options, a);
    ASSERT_FALSE(a.failure) << a.failure->reason;
    ASSERT_TRUE(a.floor_row);
    EXPECT_EQ(*a.floor_row, s.bbox.y + s.bbox.height - 1);
    for (const char* joint : {"hip", "knee", "ankle"}) {
      for (const char* side : {"l_", "r_"}) {
        const std::string ours = std::string(side) + joint;
        const std::string theirs = std::string(side[0] == 'l' ? "left_" : "right_") + joint;
        if (!front && std::string(joint) == "hip")
          continue;
        ASSERT_TRUE(a.joints.contains(ours)) << view << " " << ours;
        const auto& t = gt["joints_2d"][view][theirs];
        const cv::Point2d d = a.joints.at(ours) - cv::Point2d(t[0], t[1]);
        std::printf("%s %-5s %-8s dx %6.1f dy %6.1f px\n", GetParam().name, view, ours.c_str(), d.x,
                    d.y);
        // The side view: the column (depth) is its part; heights come from the front view.
        const double e = front ? std::hypot(d.x, d.y) : std::abs(d.x);
        (front ? worst_front : worst_side) = std::max(front ? worst_front : worst_side, e);
      }
    }
  }
  std::printf("%s worst front %.1f px, side depth %.1f px\n", GetParam().name, worst_front,
              worst_side);
  // What they reach today (1 px is about 3.3 mm here): the hips from the proportions 4–8 px
  // off, the knees and ankles up to 9 px (the sample's ankle is placed at its shoe's
  // collar, 8 px below the joint). The whole body's targets (knees and ankles within 20 mm,
  // about 6 px) are not met yet.
  EXPECT_LE(worst_front, 11.0);
  EXPECT_LE(worst_side, 8.0);
}

INSTANTIATE_TEST_SUITE_P(Bundled, PhotorealLegs,
                         ::testing::Values(Person{"s1", BODYBOOTH_SAMPLE_DIR},
                                           Person{"s5", BODYBOOTH_SECOND_PERSON_DIR}),
                         [](const auto& param) { return std::string(param.param.name); });

// A figure drawn by hand: a head, a torso and two legs from (hip_x, hip_y) to the feet at
// (foot_x, 900), 1280 × 960; the legs touch when their half-widths meet at the middle.
cv::Mat figure(int hip_half_gap, int foot_half_gap, int leg_half_width) {
  cv::Mat m = cv::Mat::zeros(960, 1280, CV_8U);
  cv::circle(m, {640, 380}, 40, 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(570, 420, 141, 220), 255, cv::FILLED);
  for (int side : {-1, 1}) {
    const int hx = 640 + side * hip_half_gap, fx = 640 + side * foot_half_gap;
    const std::vector<cv::Point> leg = {{hx - leg_half_width, 630},
                                        {hx + leg_half_width, 630},
                                        {fx + leg_half_width, 900},
                                        {fx - leg_half_width, 900}};
    cv::fillPoly(m, std::vector<std::vector<cv::Point>>{leg}, 255);
  }
  return m;
}

TEST(LegsTest, LegsApartArePartedAtTheirGap) {
  const Silhouette s = silhouetteOf(figure(40, 60, 30));
  ASSERT_EQ(s.cut, Silhouette::Cut::kLegGap);
  ViewAnalysis a;
  locateLegJoints(s, LegOptions{}, a);
  ASSERT_FALSE(a.failure) << a.failure->reason;
  ASSERT_TRUE(a.joints.contains("crotch"));
  EXPECT_NEAR(a.joints.at("crotch").x, 639.5, 1.0);
  // The subject's left leg is on the image right; the ankles on the legs' middles.
  EXPECT_GT(a.joints.at("l_ankle").x, 640);
  EXPECT_LT(a.joints.at("r_ankle").x, 640);
  const double ankle_y = a.joints.at("l_ankle").y;
  const double middle = 640 + 40 + 20.0 * (ankle_y - 630) / 270;
  EXPECT_NEAR(a.joints.at("l_ankle").x, middle, 1.5);
  EXPECT_EQ(a.leg_outlines.size(), 2u);
  EXPECT_EQ(a.floor_row, 900);
  EXPECT_LT(a.joints.at("l_hip").y, a.joints.at("l_knee").y);
  EXPECT_LT(a.joints.at("l_knee").y, a.joints.at("l_ankle").y);
}

TEST(LegsTest, LegsTogetherGiveOneLowerBodyPartedAtItsMiddle) {
  const Silhouette s = silhouetteOf(figure(30, 30, 30));
  ASSERT_EQ(s.cut, Silhouette::Cut::kStature);
  ViewAnalysis a;
  locateLegJoints(s, LegOptions{}, a);
  ASSERT_FALSE(a.failure) << a.failure->reason;
  EXPECT_FALSE(a.joints.contains("crotch"));
  EXPECT_NE(std::find(a.quality.begin(), a.quality.end(), "lower_body_one_part"), a.quality.end());
  EXPECT_NEAR(a.joints.at("l_knee").x, 640 + 29.5, 2.0);
  EXPECT_NEAR(a.joints.at("r_knee").x, 640 - 30.5, 2.0);
}

TEST(LegsTest, AGapThatOpensOnlyNearTheFeetIsNoCrotch) {
  // Legs that touch down to a fifth of the height above the feet, as under a skirt.
  cv::Mat m = figure(30, 30, 30);
  cv::rectangle(m, cv::Rect(636, 780, 8, 121), 0, cv::FILLED);
  const Silhouette s = silhouetteOf(m);
  ViewAnalysis a;
  locateLegJoints(s, LegOptions{}, a);
  ASSERT_FALSE(a.failure) << a.failure->reason;
  EXPECT_NE(std::find(a.quality.begin(), a.quality.end(), "leg_gap_below_crotch"), a.quality.end());
  EXPECT_FALSE(a.joints.contains("crotch"));
  EXPECT_TRUE(a.joints.contains("l_hip"));
}

TEST(LegsTest, TheSideViewFindsTheNearFootsHeelAndToe) {
  // A leg seen from the side with a foot reaching forward (image right) on the floor.
  cv::Mat m = figure(0, 0, 30);
  cv::rectangle(m, cv::Rect(600, 880, 130, 21), 255, cv::FILLED);
  Silhouette s = silhouetteOf(m);
  s.cut_row.reset();
  ViewAnalysis a;
  locateSideLegJoints(s, LegOptions{}, a);
  ASSERT_FALSE(a.failure) << a.failure->reason;
  EXPECT_EQ(a.joints.at("r_heel").x, 600);
  EXPECT_EQ(a.joints.at("r_toe").x, 729);
  EXPECT_NEAR(a.joints.at("l_knee").x, 639.5, 1.0);
  EXPECT_EQ(a.joints.at("l_knee"), a.joints.at("r_knee"));
}

TEST(LegsTest, OptionsAreChecked) {
  LegOptions o;
  EXPECT_NO_THROW(o.check());
  o.ankle_to = 0.01;
  testing_support::expectRefusedNaming(o, "ankle_from");
  o = {};
  o.hip_from_top = 0.9;
  testing_support::expectRefusedNaming(o, "hip_from_top");
  o = {};
  o.min_crotch_height = 0;
  testing_support::expectRefusedNaming(o, "min_crotch_height");
}

}  // namespace
}  // namespace bodybooth::vision
