#include "appliance/vision/skeleton.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <queue>
#include <random>

namespace bodybooth::vision {
namespace {

// Brute force: Dijkstra from every background pixel (and the outside) with steps 3 and 4.
cv::Mat bruteForceChamfer(const cv::Mat& mask) {
  const int h = mask.rows, w = mask.cols;
  cv::Mat d(h, w, CV_32S, cv::Scalar(INT_MAX));
  using Item = std::pair<int, int>;  // distance, index
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!mask.at<uint8_t>(y, x)) {
        d.at<int>(y, x) = 0;
        queue.push({0, y * w + x});
      } else if (x == 0 || y == 0 || x == w - 1 || y == h - 1) {
        // An edge neighbour outside the image, which is background.
        d.at<int>(y, x) = 3;
        queue.push({3, y * w + x});
      }
    }
  }
  while (!queue.empty()) {
    const auto [dist, idx] = queue.top();
    queue.pop();
    const int y = idx / w, x = idx % w;
    if (dist > d.at<int>(y, x))
      continue;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy)
          continue;
        const int yy = y + dy, xx = x + dx;
        if (yy < 0 || xx < 0 || yy >= h || xx >= w)
          continue;
        const int nd = dist + (dx && dy ? 4 : 3);
        if (nd < d.at<int>(yy, xx)) {
          d.at<int>(yy, xx) = nd;
          queue.push({nd, yy * w + xx});
        }
      }
    }
  }
  return d;
}

TEST(SkeletonTest, ChamferMatchesBruteForceOnRandomShapes) {
  std::mt19937 rng(34);
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat m = cv::Mat::zeros(40, 50, CV_8UC1);
    for (int k = 0; k < 6; ++k) {
      cv::ellipse(m, cv::Point(rng() % 50, rng() % 40), cv::Size(3 + rng() % 15, 3 + rng() % 10),
                  rng() % 180, 0, 360, 255, cv::FILLED);
    }
    const cv::Mat fast = chamferDistance34(m);
    const cv::Mat brute = bruteForceChamfer(m);
    ASSERT_EQ(cv::countNonZero(fast != brute), 0) << "trial " << trial;
  }
}

TEST(SkeletonTest, BarHasItsMedialAxisAsLocalMaxima) {
  cv::Mat m = cv::Mat::zeros(30, 60, CV_8UC1);
  m(cv::Rect(5, 10, 50, 11)).setTo(255);  // rows 10..20: axis at row 15
  const cv::Mat d = chamferDistance34(m);
  EXPECT_EQ(d.at<int>(15, 30), 18);  // 6 px from the edge
  const cv::Mat s = localMaxima(d, 6);
  for (int x = 12; x < 48; ++x)
    EXPECT_EQ(s.at<uint8_t>(15, x), 255) << x;
  EXPECT_EQ(cv::countNonZero(s.row(12)), 0);
}

}  // namespace
}  // namespace bodybooth::vision
