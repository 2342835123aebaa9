// End to end on the bundled sample booth (tests/data/booth-s1): silhouettes against the exact
// masks and 2D joints against the projected ground truth. The figures are printed so that a
// run shows how close the product is, not only whether it passed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "appliance/pipeline/process_capture.hpp"
#include "appliance/vision/joints.hpp"
#include "appliance/vision/silhouette.hpp"
#include "common/scan/scan_dir.hpp"
#include "tests/support/booth_truth.hpp"

namespace bodybooth::pipeline {
namespace {
namespace fs = std::filesystem;
using scan::ViewId;

const fs::path kSample = BODYBOOTH_SAMPLE_DIR;

using testing_support::readJson;

class SampleBoothTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists(kSample / "images" / "tpose_front.jpg"))
      return;
    out_ = new fs::path(fs::temp_directory_path() /
                        ("bodybooth-sample-" + std::to_string(::getpid())));
    std::vector<scan::StepError> errors;
    const CaptureImages images = loadCapture(kSample, errors);
    manifest_ = new scan::Manifest(processCapture(images, *out_, PipelineOptions{}, errors));
  }
  static void TearDownTestSuite() {
    if (out_)
      fs::remove_all(*out_);
    delete out_;
    delete manifest_;
    out_ = nullptr;
    manifest_ = nullptr;
  }
  void SetUp() override {
    if (!manifest_)
      GTEST_SKIP() << "sample booth not found at " << kSample;
  }
  static fs::path* out_;
  static scan::Manifest* manifest_;
};
fs::path* SampleBoothTest::out_ = nullptr;
scan::Manifest* SampleBoothTest::manifest_ = nullptr;

TEST_F(SampleBoothTest, EveryStepSucceeds) {
  for (const auto& e : manifest_->errors)
    ADD_FAILURE() << e.step << ": " << e.reason;
  EXPECT_TRUE(manifest_->ok());
  const scan::Manifest back = scan::readManifest(*out_);
  EXPECT_EQ(back, *manifest_);
}

TEST_F(SampleBoothTest, SilhouettesMatchTheExactMasks) {
  for (const auto& [view, name] : testing_support::kTruthMasks) {
    const double iou = testing_support::viewIoU(kSample, *out_, *manifest_, view, name);
    std::printf("silhouette IoU %-9s %.4f\n", std::string(scan::viewName(view)).c_str(), iou);
    // The target; measured 0.9815–0.9834 — see docs/accuracy.md.
    EXPECT_GE(iou, 0.98) << scan::viewName(view);
    // One region without holes: no speck or pinhole from the boundary refinement.
    const cv::Mat ours = scan::readMask(*out_, view, manifest_->views.at(view));
    std::vector<std::vector<cv::Point>> contours;
    std::vector<cv::Vec4i> hierarchy;
    cv::findContours(ours, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_SIMPLE);
    EXPECT_EQ(contours.size(), 1u) << scan::viewName(view) << ": pieces and holes";
  }
}

TEST_F(SampleBoothTest, JointsLieNearTheProjectedGroundTruth) {
  const auto errors = testing_support::jointErrors(kSample, *manifest_, true);
  // The neck joint lies between the neck base and the skull base.
  for (const auto& [view, file] : {std::pair{ViewId::Front, "gt_tpose.json"},
                                   std::pair{ViewId::ArmsSide, "gt_armsside.json"}}) {
    const nlohmann::json gt = readJson(kSample / file);
    const double y = manifest_->views.at(view).joints.at("skullbase").y();
    EXPECT_GE(y, gt["joints_2d"]["front"]["neck_top"][1].get<double>());
    EXPECT_LE(y, gt["joints_2d"]["front"]["neck"][1].get<double>());
  }
  const auto [median, max] = testing_support::medianAndMax(errors);
  std::printf("joints: median %.1f px, max %.1f px over %zu joints\n", median, max, errors.size());
  // Targets (issue): every joint within 6 px, median ≤ 3 px. Measured: see docs/accuracy.md.
  EXPECT_LE(median, 3.0);
  EXPECT_LE(max, 6.0);
}

TEST_F(SampleBoothTest, ArmLengthsFromTheJointViewMatchTheGroundTruth) {
  const nlohmann::json gt = readJson(kSample / "gt_tpose.json");
  const auto& j = gt["joints_2d"]["front"];
  auto px = [&](const char* a, const char* b) {
    return std::hypot(j[a][0].get<double>() - j[b][0].get<double>(),
                      j[a][1].get<double>() - j[b][1].get<double>());
  };
  const double upper = px("left_shoulder", "left_elbow");
  const double lower = px("left_elbow", "left_wrist");
  for (const char* side : {"l_", "r_"}) {
    const double u = manifest_->body.at(std::string(side) + "upper_arm_px");
    const double l = manifest_->body.at(std::string(side) + "lower_arm_px");
    std::printf("%supper_arm %.1f px (truth %.1f), %slower_arm %.1f px (truth %.1f)\n", side, u,
                upper, side, l, lower);
    EXPECT_NEAR(u, upper, 0.08 * upper);
    EXPECT_NEAR(l, lower, 0.08 * lower);
  }
}

// The arm's axis is fitted to the middles of the arm's columns outside the armpit, starting
// from a row inside the arm. The armpit curves up to the arm's underside: in the sample's
// exact arms-side mask, the row halfway between the armpit and the shoulder's top lies under
// the arm 0.08 H out, and the right shoulder fell back to that row (476 instead of 462) for
// bodies 5 or more rows taller.
TEST(SampleMaskTest, TheShouldersStayOnTheArmsAxisAsTheBodyGrows) {
  const cv::Mat mask =
      cv::imread((kSample / "masks" / "armsside_front.png").string(), cv::IMREAD_GRAYSCALE);
  if (mask.empty())
    GTEST_SKIP() << "sample booth not found at " << kSample;
  const auto truth = readJson(kSample / "gt_armsside.json")["joints_2d"]["front"];
  const cv::Rect box = cv::boundingRect(mask);
  for (int extra = 0; extra <= 8; ++extra) {
    cv::Mat m = mask.clone();
    for (int k = 1; k <= extra; ++k)
      m.row(box.y + box.height - 1).copyTo(m.row(box.y + box.height - 1 + k));
    const vision::SilhouetteResult s = vision::extractSilhouette(m, vision::SilhouetteOptions{});
    ASSERT_TRUE(s.silhouette) << s.failure->reason;
    const vision::ViewAnalysis a = vision::analyseTPose(*s.silhouette, vision::JointOptions{});
    ASSERT_FALSE(a.failure) << a.failure->step << ": " << a.failure->reason;
    for (const auto& [ours, name] :
         {std::pair{"l_shoulder", "left_shoulder"}, std::pair{"r_shoulder", "right_shoulder"}}) {
      EXPECT_NEAR(a.joints.at(ours).y, truth[name][1].get<double>(), 3.0)
          << ours << ", " << extra << " rows more";
    }
  }
}

// Another build in the same booth: the sample's exact masks stretched about the feet, wider
// (10 % across), squatter (8 % shorter) or narrower (10 % across). The joints found must be
// the stretched joints of the unstretched masks.
// - Wider or squatter, the joint view's upper arms run flatter and the elbow's bend becomes
//   a flat-bottomed curve whose lowest corner in the image lay beside its apex: the joint
//   view had failed as "no elbow corner" (the unstretched exact mask too).
// - Narrower, the wrist's bend shows as two corners and the hand's was taken: the wrists
//   were 13 px out.
TEST(SampleMaskTest, TheJointViewOfAWiderSquatterOrNarrowerPersonFindsTheSameJoints) {
  const auto load = [](const char* name) {
    return cv::imread((kSample / "masks" / name).string(), cv::IMREAD_GRAYSCALE);
  };
  const cv::Mat front = load("tpose_front.png");
  const cv::Mat joint = load("joint_front.png");
  if (front.empty() || joint.empty())
    GTEST_SKIP() << "sample booth not found at " << kSample;
  const cv::Rect feet = cv::boundingRect(front);
  const cv::Point2d anchor(feet.x + 0.5 * feet.width, feet.y + feet.height - 1);
  const auto analyse = [&](double sx, double sy, vision::Joints2D& joints) {
    const cv::Mat warp =
        (cv::Mat_<double>(2, 3) << sx, 0, anchor.x * (1 - sx), 0, sy, anchor.y * (1 - sy));
    const auto stretched = [&](const cv::Mat& m) {
      cv::Mat out;
      cv::warpAffine(m, out, warp, m.size(), cv::INTER_LINEAR);
      return cv::Mat(out > 127);
    };
    const vision::SilhouetteResult f =
        vision::extractSilhouette(stretched(front), vision::SilhouetteOptions{});
    const vision::SilhouetteResult j =
        vision::extractSilhouette(stretched(joint), vision::SilhouetteOptions{});
    ASSERT_TRUE(f.silhouette && j.silhouette);
    const vision::ViewAnalysis shoulders =
        vision::analyseTPose(*f.silhouette, vision::JointOptions{});
    ASSERT_FALSE(shoulders.failure) << shoulders.failure->reason;
    vision::BodyParameters body;
    const vision::ViewAnalysis a =
        vision::analyseJointView(*j.silhouette, &shoulders.joints, vision::JointOptions{}, body);
    ASSERT_FALSE(a.failure) << sx << " × " << sy << ": " << a.failure->step << ": "
                            << a.failure->reason;
    joints = a.joints;
  };
  vision::Joints2D base;
  ASSERT_NO_FATAL_FAILURE(analyse(1.0, 1.0, base));
  for (const auto& [sx, sy] : {std::pair{1.1, 1.0}, std::pair{1.0, 0.92}, std::pair{0.9, 1.0}}) {
    vision::Joints2D found;
    ASSERT_NO_FATAL_FAILURE(analyse(sx, sy, found));
    for (const char* name : {"l_elbow", "r_elbow", "l_wrist", "r_wrist"}) {
      const cv::Point2d expected(anchor.x + sx * (base.at(name).x - anchor.x),
                                 anchor.y + sy * (base.at(name).y - anchor.y));
      std::printf("%.2f × %.2f %s off the stretched joint by %.1f px\n", sx, sy, name,
                  cv::norm(found.at(name) - expected));
      EXPECT_LT(cv::norm(found.at(name) - expected), 3.0) << sx << " × " << sy << ": " << name;
    }
  }
}

// The arms-side shot is the front camera's, of the same person in the same place, with the arms
// turned about their own axes: its shoulders, elbows and wrists are the front view's, moved
// with the legs. Its silhouette measures how far the arms' centre lines run above the bones
// (the sample's mesh: 10 mm for the forearm, 20 mm for the upper arm, palms forward). Here
// the subject of the arms-side shot stands 12 px to the image right (composited over the
// plate by its exact mask), and its joints must follow by that much.
TEST(SampleStepTest, TheArmsSideJointsAreTheFrontOnesMovedWithTheLegs) {
  std::vector<scan::StepError> errors;
  CaptureImages images = loadCapture(kSample, errors);
  const cv::Mat mask =
      cv::imread((kSample / "masks" / "armsside_front.png").string(), cv::IMREAD_GRAYSCALE);
  if (!errors.empty() || mask.empty())
    GTEST_SKIP() << "sample booth not found at " << kSample;
  constexpr int kStep = 12;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, kStep, 0, 1, 0);
  cv::Mat moved, moved_mask;
  cv::Mat& arms_side = images.views.at(scan::ViewId::ArmsSide);
  cv::warpAffine(arms_side, moved, shift, arms_side.size());
  cv::warpAffine(mask, moved_mask, shift, mask.size());
  arms_side = images.background_front.clone();
  moved.copyTo(arms_side, moved_mask);
  const fs::path out = fs::temp_directory_path() / ("bodybooth-step-" + std::to_string(::getpid()));
  const scan::Manifest m = processCapture(images, out, PipelineOptions{}, errors);
  fs::remove_all(out);
  ASSERT_TRUE(m.ok());
  const scan::View& front = m.views.at(scan::ViewId::Front);
  const scan::View& moved_view = m.views.at(scan::ViewId::ArmsSide);
  for (const char* joint :
       {"l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist"}) {
    const Eigen::Vector2d d = moved_view.joints.at(joint) - front.joints.at(joint);
    EXPECT_NEAR(d.x(), kStep, 0.5) << joint;
    EXPECT_EQ(d.y(), 0.0) << joint;
  }
  for (const char* flag : {"shoulders_from_front_view", "elbows_and_wrists_from_front_view"}) {
    EXPECT_NE(std::find(moved_view.quality.begin(), moved_view.quality.end(), flag),
              moved_view.quality.end())
        << flag;
  }
  // 1 px is 3.3 mm at the subject.
  for (const char* side : {"l_", "r_"}) {
    const double fore = m.body.at(std::string(side) + "forearm_offset_px");
    const double upper = m.body.at(std::string(side) + "upper_arm_offset_px");
    std::printf(
        "%s centre lines above the bones at the elbow: forearm %.1f px, upper arm %.1f px\n", side,
        fore, upper);
    EXPECT_GT(fore, 1.5) << side;
    EXPECT_LT(fore, 5.0) << side;
    EXPECT_GT(upper, 4.0) << side;
    EXPECT_LT(upper, 9.0) << side;
  }
}

}  // namespace
}  // namespace bodybooth::pipeline
