#include "appliance/vision/silhouette.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace bodybooth::vision {
namespace {

// A stick figure: torso, two legs with a gap starting at row 140, a hole, and noise.
cv::Mat figure() {
  cv::Mat m = cv::Mat::zeros(240, 200, CV_8UC1);
  cv::rectangle(m, cv::Rect(80, 40, 40, 100), 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(80, 140, 15, 80), 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(105, 140, 15, 80), 255, cv::FILLED);
  m.at<uint8_t>(10, 10) = 255;                              // noise
  cv::rectangle(m, cv::Rect(95, 70, 6, 6), 0, cv::FILLED);  // hole
  return m;
}

TEST(SilhouetteTest, CleansFillsAndFindsTheLegGap) {
  SilhouetteOptions o;
  const SilhouetteResult r = extractSilhouette(cleanMask(figure(), o), o);
  ASSERT_FALSE(r.failure) << r.failure->reason;
  ASSERT_TRUE(r.silhouette);
  EXPECT_EQ(r.silhouette->mask.at<uint8_t>(10, 10), 0);
  EXPECT_EQ(r.silhouette->mask.at<uint8_t>(72, 97), 255);
  ASSERT_TRUE(r.silhouette->cut_row);
  EXPECT_EQ(*r.silhouette->cut_row, 140);
  EXPECT_EQ(r.silhouette->bbox, cv::Rect(80, 40, 40, 180));
}

TEST(SilhouetteTest, FixedCutLineWins) {
  SilhouetteOptions o;
  o.fixed_cut_row = 150;
  const SilhouetteResult r = extractSilhouette(cleanMask(figure(), o), o);
  EXPECT_EQ(*r.silhouette->cut_row, 150);
  EXPECT_TRUE(r.silhouette->cut_fixed);
}

TEST(SilhouetteTest, EmptyBoothAndCutOffSubject) {
  SilhouetteOptions o;
  const SilhouetteResult empty = extractSilhouette(cleanMask(cv::Mat::zeros(240, 200, CV_8UC1), o), o);
  ASSERT_TRUE(empty.failure);
  EXPECT_NE(empty.failure->reason.find("empty booth"), std::string::npos);
  cv::Mat m = figure();
  cv::rectangle(m, cv::Rect(0, 60, 90, 10), 255, cv::FILLED);  // an arm out of the frame
  const SilhouetteResult cut = extractSilhouette(cleanMask(m, o), o);
  ASSERT_TRUE(cut.failure);
  EXPECT_NE(cut.failure->reason.find("cut off by the frame at the left edge"), std::string::npos);
}

TEST(SilhouetteTest, LegsTogetherHaveNoGap) {
  cv::Mat m = cv::Mat::zeros(240, 200, CV_8UC1);
  cv::rectangle(m, cv::Rect(80, 40, 40, 180), 255, cv::FILLED);
  EXPECT_FALSE(findLegGapTop(m, cv::Rect(80, 40, 40, 180)).has_value());
}

}  // namespace
}  // namespace bodybooth::vision
