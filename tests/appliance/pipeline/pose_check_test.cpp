// Pose checks on the sample's own capture, changed as the booth would see a person who does
// not do as asked: a second person in view, the subject off the marked spot. Each view that
// fails names the check and what to do, and keeps its silhouette.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "appliance/pipeline/process_capture.hpp"

namespace bodybooth::pipeline {
namespace {
namespace fs = std::filesystem;
using scan::ViewId;

const fs::path kSample = BODYBOOTH_SAMPLE_DIR;

class PoseCheckTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kSample / "images" / "tpose_front.jpg"))
      GTEST_SKIP() << "sample booth not found at " << kSample;
    std::vector<scan::StepError> errors;
    capture_ = loadCapture(kSample, errors);
    ASSERT_TRUE(errors.empty());
    front_ = capture_.views.at(ViewId::Front).clone();
    mask_ = cv::imread((kSample / "masks" / "tpose_front.png").string(), cv::IMREAD_GRAYSCALE);
    out_ = fs::temp_directory_path() / ("bodybooth-pose-" + std::to_string(::getpid()));
  }
  void TearDown() override { fs::remove_all(out_); }
  // The sample's front-view person, scaled by `scale` about their feet and moved by `shift`
  // px, over `onto` (by the exact mask).
  void paste(cv::Mat& onto, double scale, cv::Point2d shift) const {
    const cv::Rect box = cv::boundingRect(mask_);
    const cv::Point2d feet(box.x + 0.5 * box.width, box.y + box.height - 1);
    const cv::Mat warp = (cv::Mat_<double>(2, 3) << scale, 0, feet.x * (1 - scale) + shift.x, 0,
                          scale, feet.y * (1 - scale) + shift.y);
    cv::Mat person, where;
    cv::warpAffine(front_, person, warp, front_.size(), cv::INTER_AREA);
    cv::warpAffine(mask_, where, warp, mask_.size(), cv::INTER_LINEAR);
    person.copyTo(onto, where > 127);
  }
  scan::Manifest run() const { return processCapture(capture_, out_, PipelineOptions{}, {}); }

  CaptureImages capture_;
  cv::Mat front_;  // the sample's front view as it was taken
  cv::Mat mask_;
  fs::path out_;
};

TEST_F(PoseCheckTest, ASecondPersonInViewIsNamed) {
  // A second, smaller person (further back) beside the subject, clear of their hands.
  cv::Mat& front = capture_.views.at(ViewId::Front);
  paste(front, 0.6, {-440, -40});
  const scan::Manifest m = run();
  const scan::View& v = m.views.at(ViewId::Front);
  ASSERT_TRUE(v.error) << scan::toJson(m);
  EXPECT_EQ(v.error->step, "front view: pose check");
  EXPECT_NE(v.error->reason.find("a second person is in view"), std::string::npos)
      << v.error->reason;
  EXPECT_FALSE(v.mask.empty()) << "the subject's silhouette is kept";
  // The other views are the subject alone.
  EXPECT_FALSE(m.views.at(ViewId::Side).error);
}

TEST_F(PoseCheckTest, SomeoneOffTheSpotIsToldWhichWayToStep) {
  // The subject a fifth of their height to their left (the image right), then as far to
  // their right; a step of 3 % of their height stays within the check.
  const cv::Rect box = cv::boundingRect(mask_);
  for (const auto& [fraction, says] : {std::pair{0.2, "step to your right"},
                                       std::pair{-0.2, "step to your left"}, std::pair{0.03, ""}}) {
    cv::Mat& front = capture_.views.at(ViewId::Front);
    front = capture_.background_front.clone();
    paste(front, 1.0, {fraction * box.height, 0});
    const scan::Manifest m = run();
    const scan::View& v = m.views.at(ViewId::Front);
    if (*says == '\0') {
      EXPECT_FALSE(v.error) << v.error->step << ": " << v.error->reason;
      continue;
    }
    ASSERT_TRUE(v.error) << fraction;
    EXPECT_EQ(v.error->step, "front view: pose check");
    EXPECT_NE(v.error->reason.find("off the marked spot"), std::string::npos) << v.error->reason;
    EXPECT_NE(v.error->reason.find(says), std::string::npos) << v.error->reason;
    EXPECT_FALSE(v.mask.empty());
  }
}

}  // namespace
}  // namespace bodybooth::pipeline
