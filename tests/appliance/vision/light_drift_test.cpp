#include "appliance/vision/light_drift.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "appliance/vision/segmentation.hpp"
#include "tests/support/options_check.hpp"

namespace bodybooth::vision {
namespace {

// A booth at the coarse scale: a blue curtain with folds above a grey floor, lit unevenly.
cv::Mat boothPlate(std::mt19937& rng) {
  std::normal_distribution<float> noise(0.f, 1.5f);
  cv::Mat plate(240, 320, CV_8UC3);
  for (int y = 0; y < plate.rows; ++y) {
    for (int x = 0; x < plate.cols; ++x) {
      const float light = 0.8f + 0.3f * x / plate.cols + 0.05f * std::sin(x * 0.7f);
      const cv::Vec3f colour = y < 180 ? cv::Vec3f(170, 95, 40) : cv::Vec3f(120, 118, 112);
      for (int c = 0; c < 3; ++c)
        plate.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<uint8_t>(light * colour[c] + noise(rng));
    }
  }
  return plate;
}

// The plate under another light (gain per channel, BGR), with a person and their shadow.
cv::Mat shot(const cv::Mat& plate, const cv::Vec3f& gain, std::mt19937& rng) {
  std::normal_distribution<float> noise(0.f, 1.5f);
  cv::Mat frame(plate.size(), CV_8UC3);
  for (int y = 0; y < plate.rows; ++y) {
    for (int x = 0; x < plate.cols; ++x) {
      const cv::Vec3b p = plate.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c)
        frame.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<uint8_t>(gain[c] * p[c] + noise(rng));
    }
  }
  // A person covering a fifth of the frame, in skin and clothing colours, and the shadow
  // they cast on the curtain beside them (darker, tinted towards the curtain).
  cv::rectangle(frame, cv::Rect(120, 20, 80, 200), cv::Scalar(90, 120, 200), cv::FILLED);
  cv::rectangle(frame, cv::Rect(130, 100, 60, 60), cv::Scalar(40, 40, 40), cv::FILLED);
  cv::Mat shadow = frame(cv::Rect(200, 30, 40, 150));
  shadow.convertTo(shadow, -1, 0.6);
  return frame;
}

TEST(LightDriftTest, MeasuresAWarmerLightOnTheBoothAloneAndTakesItOut) {
  std::mt19937 rng(3);
  const cv::Mat plate = boothPlate(rng);
  const cv::Vec3f warmer(0.95f, 1.0f, 1.04f);  // BGR: blue −5 %, red +4 %
  const cv::Mat frame = shot(plate, warmer, rng);
  const LightDrift d = estimateLightDrift(plate, frame, LightDriftOptions{});
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(d.gain[c], warmer[c], 0.004) << "channel " << c;
  // The person and the shadow beside them are about a quarter of the frame.
  EXPECT_GT(d.agreement, 0.65);
  EXPECT_LT(d.agreement, 0.85);
  EXPECT_TRUE(d.compensable);
  EXPECT_NEAR(d.largestChange(), 0.05, 0.004);
  // Taken out, the booth is the plate again.
  const cv::Mat fixed = compensateLightDrift(frame, d, LightDriftOptions{});
  const cv::Rect booth(0, 0, 110, 240);
  cv::Mat diff;
  cv::absdiff(fixed(booth), plate(booth), diff);
  const cv::Scalar mean = cv::mean(diff);
  for (int c = 0; c < 3; ++c)
    EXPECT_LT(mean[c], 2.0) << "channel " << c;
}

TEST(LightDriftTest, ARegionIsCompensatedAndTheRestLeftAsItWas) {
  std::mt19937 rng(4);
  const cv::Mat plate = boothPlate(rng);
  const cv::Mat frame = shot(plate, cv::Vec3f(0.95f, 1.0f, 1.04f), rng);
  const LightDrift d = estimateLightDrift(plate, frame, LightDriftOptions{});
  const cv::Rect region(100, 10, 120, 220);
  const cv::Mat part = compensateLightDrift(frame, d, LightDriftOptions{}, region);
  const cv::Mat whole = compensateLightDrift(frame, d, LightDriftOptions{});
  EXPECT_EQ(cv::norm(part(region), whole(region), cv::NORM_INF), 0.0);
  cv::Mat outside = cv::Mat::ones(frame.size(), CV_8UC1);
  outside(region).setTo(0);
  EXPECT_EQ(cv::norm(part, frame, cv::NORM_INF, outside), 0.0);
  // Each channel is divided by its gain: a red 208 under a 4 % warmer light is 200 again.
  cv::Mat red(1, 1, CV_8UC3, cv::Scalar(95, 100, 208));
  LightDrift warm;
  warm.gain = {0.95f, 1.0f, 1.04f};
  EXPECT_EQ(compensateLightDrift(red, warm, LightDriftOptions{}).at<cv::Vec3b>(0, 0),
            cv::Vec3b(100, 100, 200));
}

TEST(LightDriftTest, AnExposureChangeIsOneGainForEveryChannel) {
  std::mt19937 rng(5);
  const cv::Mat plate = boothPlate(rng);
  for (const float exposure : {0.94f, 1.06f}) {
    const LightDrift d =
        estimateLightDrift(plate, shot(plate, cv::Vec3f::all(exposure), rng), LightDriftOptions{});
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(d.gain[c], exposure, 0.004) << "exposure " << exposure << ", channel " << c;
    EXPECT_TRUE(d.compensable);
  }
}

TEST(LightDriftTest, TheSameLightLeavesTheFrameAsItIs) {
  std::mt19937 rng(7);
  const cv::Mat plate = boothPlate(rng);
  const cv::Mat frame = shot(plate, cv::Vec3f::all(1.f), rng);
  const LightDrift d = estimateLightDrift(plate, frame, LightDriftOptions{});
  EXPECT_LT(d.largestChange(), LightDriftOptions{}.ignore_below);
  EXPECT_EQ(compensateLightDrift(frame, d, LightDriftOptions{}).data, frame.data);
}

TEST(LightDriftTest, AChangedBoothIsNotALightDrift) {
  std::mt19937 rng(9);
  const cv::Mat plate = boothPlate(rng);
  // A lamp gone: a third less light in every channel.
  const LightDrift dark =
      estimateLightDrift(plate, shot(plate, cv::Vec3f::all(0.66f), rng), LightDriftOptions{});
  EXPECT_NEAR(dark.gain[0], 0.66, 0.01);
  EXPECT_FALSE(dark.compensable);
  // The camera moved: the booth seen 40 px further on matches the plate nowhere but by chance.
  cv::Mat moved;
  cv::warpAffine(plate, moved, cv::Mat_<double>({2, 3}, {1, 0, 40, 0, 1, 25}), plate.size(),
                 cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const LightDrift elsewhere = estimateLightDrift(plate, moved, LightDriftOptions{});
  EXPECT_LT(elsewhere.agreement, LightDriftOptions{}.min_agreement);
  EXPECT_FALSE(elsewhere.compensable);
  // A black frame (the lens covered) has nothing usable.
  const LightDrift black =
      estimateLightDrift(cv::Mat(plate.size(), CV_8UC3, cv::Scalar::all(0)),
                         cv::Mat(plate.size(), CV_8UC3, cv::Scalar::all(0)), LightDriftOptions{});
  EXPECT_EQ(black.samples, 0);
  EXPECT_FALSE(black.compensable);
}

TEST(LightDriftTest, RefusesMismatchedImagesAndBadOptions) {
  EXPECT_THROW(estimateLightDrift(cv::Mat(10, 10, CV_8UC3), cv::Mat(10, 11, CV_8UC3), {}),
               std::invalid_argument);
  EXPECT_THROW(estimateLightDrift(cv::Mat(10, 10, CV_8UC1), cv::Mat(10, 10, CV_8UC1), {}),
               std::invalid_argument);
  using testing_support::expectRefusedNaming;
  LightDriftOptions o;
  o.agreement_tolerance = 0;
  expectRefusedNaming(o, "agreement_tolerance");
  o = {};
  o.max_gain_change = 1.5f;
  expectRefusedNaming(o, "max_gain_change");
  o = {};
  o.min_agreement = 0;
  expectRefusedNaming(o, "min_agreement");
  o = {};
  o.ignore_below = 0.3f;
  expectRefusedNaming(o, "ignore_below");
  SegmentationOptions s;
  s.light_drift.min_agreement = 2;
  expectRefusedNaming(s, "light_drift.min_agreement");
}

}  // namespace
}  // namespace bodybooth::vision
