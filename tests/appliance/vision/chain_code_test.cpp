#include "appliance/vision/chain_code.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace bodybooth::vision {
namespace {

TEST(ChainCodeTest, StepsAndCodesAreInverse) {
  for (uint8_t c = 0; c < 8; ++c)
    EXPECT_EQ(chainCodeOf(chainStep(c)), c);
  EXPECT_EQ(chainStep(0), cv::Point(1, 0));
  EXPECT_EQ(chainStep(2), cv::Point(0, -1));  // up on the screen
  EXPECT_EQ(chainStep(6), cv::Point(0, 1));
}

TEST(ChainCodeTest, SquareHasFourRunsOfEqualCodes) {
  cv::Mat m = cv::Mat::zeros(20, 20, CV_8UC1);
  m(cv::Rect(5, 5, 4, 4)).setTo(255);
  const ChainCode chain = boundaryChain(m);
  EXPECT_EQ(chain.start, cv::Point(5, 5));
  ASSERT_EQ(chain.codes.size(), 12u);  // 4 sides × 3 steps
  // The codes of a square are four runs of one direction each, turning by 90°.
  for (size_t side = 0; side < 4; ++side) {
    for (size_t k = 1; k < 3; ++k)
      EXPECT_EQ(chain.codes[3 * side + k], chain.codes[3 * side]);
    EXPECT_EQ((chain.codes[(3 * side + 3) % 12] + 8 - chain.codes[3 * side]) % 8 % 2, 0);
  }
  // Decoding walks the boundary and comes back to the start.
  const auto pixels = decodeChain(chain);
  EXPECT_EQ(pixels.size(), 12u);
  cv::Point p = chain.start;
  for (uint8_t c : chain.codes)
    p += chainStep(c);
  EXPECT_EQ(p, chain.start);
  for (const cv::Point& q : pixels)
    EXPECT_EQ(m.at<uint8_t>(q), 255);
}

TEST(ChainCodeTest, DiagonalLineUsesDiagonalCodes) {
  cv::Mat m = cv::Mat::zeros(20, 20, CV_8UC1);
  for (int i = 0; i < 6; ++i)
    m.at<uint8_t>(3 + i, 3 + i) = 255;
  const ChainCode chain = boundaryChain(m);
  ASSERT_EQ(chain.codes.size(), 10u);  // out and back
  for (size_t i = 0; i < 5; ++i)
    EXPECT_EQ(chain.codes[i], 7);
  for (size_t i = 5; i < 10; ++i)
    EXPECT_EQ(chain.codes[i], 3);
}

TEST(ChainCodeTest, EmptyMaskGivesEmptyChain) {
  EXPECT_TRUE(boundaryChain(cv::Mat::zeros(5, 5, CV_8UC1)).codes.empty());
}

TEST(ModifiedChainCodeTest, BridgesPlantedGapsFromFingertipToShoulder) {
  // A zig-zag "arm skeleton" from the hand (right) down to an elbow and up to the shoulder
  // (left), with gaps of 2–6 pixels planted along it.
  cv::Mat skeleton = cv::Mat::zeros(100, 200, CV_8UC1);
  const cv::Point hand(180, 30), wrist(140, 30), elbow(100, 70), shoulder(30, 45);
  cv::line(skeleton, hand, wrist, 255);
  cv::line(skeleton, wrist, elbow, 255);
  cv::line(skeleton, elbow, shoulder, 255);
  for (const cv::Point gap : {cv::Point(160, 30), cv::Point(120, 50), cv::Point(70, 59)}) {
    cv::circle(skeleton, gap, 3, 0, cv::FILLED);
  }
  const auto chain = modifiedChainCode(skeleton, cv::Mat(), hand, shoulder, 12);
  ASSERT_GE(chain.size(), 100u);
  EXPECT_EQ(chain.front(), hand);
  EXPECT_EQ(chain.back(), shoulder);
  // It passes the elbow (the lowest point) and never leaves the skeleton except at the end.
  int lowest = 0;
  for (size_t i = 0; i + 1 < chain.size(); ++i) {
    EXPECT_EQ(skeleton.at<uint8_t>(chain[i]), 255) << chain[i].x << "," << chain[i].y;
    lowest = std::max(lowest, chain[i].y);
  }
  EXPECT_GE(lowest, elbow.y - 1);
  // With a small gap radius it cannot bridge and ends at the shoulder directly.
  const auto short_chain = modifiedChainCode(skeleton, cv::Mat(), hand, shoulder, 2);
  EXPECT_EQ(short_chain.back(), shoulder);
  EXPECT_LT(short_chain.size(), 30u);
}

}  // namespace
}  // namespace bodybooth::vision
