// End to end on people the product has never seen: seeded random bodies in the synthetic
// booth (tests/support), processed like a real capture, checked against their exact masks and
// projected joints.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/core.hpp>

#include "appliance/pipeline/process_capture.hpp"
#include "common/scan/scan_dir.hpp"
#include "tests/support/synthetic_booth.hpp"

namespace bodybooth::pipeline {
namespace {
namespace fs = std::filesystem;
using scan::ViewId;

class SyntheticBoothTest : public ::testing::TestWithParam<unsigned> {
 protected:
  void SetUp() override {
    seed_ = GetParam();
    shape_ = synth::randomShape(seed_);
    root_ = fs::temp_directory_path() /
            ("bodybooth-synth-" + std::to_string(::getpid()) + "-" + std::to_string(seed_));
    fs::remove_all(root_);
    std::printf("seed %u: stature %.2f m, shoulders ±%.3f, upper %.3f, lower %.3f, hand %.3f\n",
                seed_, shape_.stature, shape_.shoulder_half_width, shape_.upper_arm,
                shape_.lower_arm, shape_.hand);
  }
  void TearDown() override {
    if (HasFailure()) {
      std::printf("  capture and scan kept in %s\n", root_.string().c_str());
    } else {
      fs::remove_all(root_);
    }
  }

  // The scan in root_/scan against the renders' exact masks and projected joints.
  void expectTheTruth(const scan::Manifest& m,
                      const std::map<std::string, synth::Rendered>& truth) {
    for (const auto& e : m.errors)
      ADD_FAILURE() << e.step << ": " << e.reason;
    ASSERT_TRUE(m.ok());
    const std::pair<ViewId, const char*> views[] = {{ViewId::Front, "front"},
                                                    {ViewId::Side, "side"},
                                                    {ViewId::Joint, "joint"},
                                                    {ViewId::ArmsSide, "arms_side"}};
    std::vector<double> joint_errors;
    for (const auto& [view, name] : views) {
      const synth::Rendered& r = truth.at(name);
      const cv::Mat ours = scan::readMask(root_ / "scan", view, m.views.at(view));
      const double iou = double(cv::countNonZero(ours & r.mask)) / cv::countNonZero(ours | r.mask);
      std::printf("  %-9s IoU %.4f", name, iou);
      EXPECT_GE(iou, 0.98) << name;
      if (view == ViewId::Side) {
        std::printf("\n");
        continue;
      }
      const auto& joints = m.views.at(view).joints;
      for (const char* j : {"l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist",
                            "l_fingertip", "r_fingertip"}) {
        ASSERT_TRUE(joints.contains(j)) << name << " has no " << j;
        const double e = (joints.at(j) - r.joints.at(j)).norm();
        std::printf(" %s %.1f", j, e);
        joint_errors.push_back(e);
      }
      if (view != ViewId::Joint) {
        const double head = std::abs(joints.at("head_top").y() - r.joints.at("head_top").y());
        std::printf(" head_top %.1f", head);
        joint_errors.push_back(head);
        const double y = joints.at("skullbase").y();
        EXPECT_GE(y, r.joints.at("skullbase").y() - 1.0) << name;
        EXPECT_LE(y, r.joints.at("neck_base").y() + 1.0) << name;
      }
      std::printf("\n");
    }
    std::sort(joint_errors.begin(), joint_errors.end());
    const double median = joint_errors[joint_errors.size() / 2];
    std::printf("  joints: median %.1f px, max %.1f px\n", median, joint_errors.back());
    // The bounds: every joint within 6 px, median at most 3 px.
    EXPECT_LE(median, 3.0);
    EXPECT_LE(joint_errors.back(), 6.0);
  }

  unsigned seed_ = 0;
  synth::BodyShape shape_;
  fs::path root_;
};

// A capture directory of JPEG files, colour at 4:2:0: the boundaries are refined by the
// linear mix.
TEST_P(SyntheticBoothTest, JointsAndSilhouettesOfAnUnseenPerson) {
  const auto truth = synth::writeCapture(shape_, root_ / "capture", {1280, 960}, seed_);
  std::vector<scan::StepError> errors;
  const CaptureImages images = loadCapture(root_ / "capture", errors);
  EXPECT_EQ(images.chroma_subsampled.size(), 4u) << "OpenCV writes JPEG colour at 4:2:0";
  const scan::Manifest m = processCapture(images, root_ / "scan", PipelineOptions{}, errors);
  for (const auto& [view, record] : m.views)
    EXPECT_THAT(record.quality, ::testing::Contains("chroma_subsampled")) << scan::viewName(view);
  expectTheTruth(m, truth);
}

// The same person as a camera's frames, at full colour resolution: the boundaries are
// refined by the mix that leaves the subject's shade at its edge free.
TEST_P(SyntheticBoothTest, JointsAndSilhouettesFromFullColourFrames) {
  synth::Capture c = synth::renderCapture(shape_, {1280, 960}, seed_);
  CaptureImages images{c.plate_front, c.plate_side, {}, {}};
  images.views[ViewId::Front] = c.views.at("front").image;
  images.views[ViewId::Side] = c.views.at("side").image;
  images.views[ViewId::Joint] = c.views.at("joint").image;
  images.views[ViewId::ArmsSide] = c.views.at("arms_side").image;
  const scan::Manifest m = processCapture(images, root_ / "scan", PipelineOptions{});
  for (const auto& [view, record] : m.views)
    EXPECT_THAT(record.quality, ::testing::Not(::testing::Contains("chroma_subsampled")));
  expectTheTruth(m, c.views);
}

INSTANTIATE_TEST_SUITE_P(Seeds, SyntheticBoothTest, ::testing::Range(1u, 13u));

}  // namespace
}  // namespace bodybooth::pipeline
