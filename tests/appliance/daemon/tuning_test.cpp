// The tuning preview on the booth's side: the sample's capture processed again with a
// threshold changed gives each view's overlay, different where the value matters; nothing
// is left behind; without a capture it says to take a scan first.
#include "appliance/daemon/tuning.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

namespace bodybooth::daemon {
namespace {
namespace fs = std::filesystem;

const fs::path kSample = BODYBOOTH_SAMPLE_DIR;

class TuningTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::vector<scan::StepError> errors;
    capture_ = pipeline::loadCapture(kSample, errors);
    ASSERT_TRUE(errors.empty());
  }
  fs::path work_ = fs::temp_directory_path() / ("bodybooth-tuning-" + std::to_string(::getpid()));
  static inline pipeline::CaptureImages capture_;
};

TEST_F(TuningTest, EachViewsOverlayComesBackSmallAndTheWorkIsRemoved) {
  const wire::v1::Preview p = previewCapture(capture_, {}, work_);
  ASSERT_EQ(p.views_size(), 4);
  for (const auto& v : p.views()) {
    EXPECT_EQ(v.error(), "") << v.view();
    const std::vector<uchar> bytes(v.overlay_jpeg().begin(), v.overlay_jpeg().end());
    const cv::Mat img = cv::imdecode(bytes, cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << v.view();
    EXPECT_EQ(img.cols, kPreviewWidth) << v.view();
  }
  const auto m = nlohmann::json::parse(p.manifest_json());
  EXPECT_TRUE(m["views"]["front"]["joints"].contains("l_shoulder"));
  EXPECT_FALSE(fs::exists(work_));
}

TEST_F(TuningTest, AThresholdThatMattersChangesThePreview) {
  pipeline::PipelineOptions loose;  // nothing but the curtain's own colour reads as curtain
  loose.segmentation.chroma_threshold = 400.f;
  loose.segmentation.alpha_low = 0.02f;
  loose.segmentation.alpha_high = 50.f;
  const wire::v1::Preview normal = previewCapture(capture_, {}, work_);
  const wire::v1::Preview changed = previewCapture(capture_, loose, work_);
  ASSERT_EQ(changed.views_size(), 4);
  EXPECT_NE(changed.views(0).overlay_jpeg(), normal.views(0).overlay_jpeg());
  bool failed = false;
  for (const auto& v : changed.views())
    failed = failed || !v.error().empty();
  EXPECT_TRUE(failed) << "thresholds this loose should lose the person in some view";
}

TEST_F(TuningTest, WithoutACaptureItSaysToScanFirst) {
  try {
    previewCapture({}, {}, work_);
    ADD_FAILURE() << "previewed nothing";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("take a scan first"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bodybooth::daemon
