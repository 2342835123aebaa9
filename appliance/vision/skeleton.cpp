#include "appliance/vision/skeleton.hpp"

#include <algorithm>
#include <climits>

namespace bodybooth::vision {

cv::Mat chamferDistance34(const cv::Mat& mask) {
  const int h = mask.rows;
  const int w = mask.cols;
  // One pixel of background padding on every side so the passes need no bounds checks.
  cv::Mat d(h + 2, w + 2, CV_32S, cv::Scalar(0));
  constexpr int kInf = INT_MAX / 4;
  for (int y = 0; y < h; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    int* row = d.ptr<int>(y + 1) + 1;
    for (int x = 0; x < w; ++x)
      row[x] = m[x] ? kInf : 0;
  }
  // Forward pass: upper-left half of the mask (5.1.1).
  for (int y = 1; y <= h; ++y) {
    const int* up = d.ptr<int>(y - 1);
    int* row = d.ptr<int>(y);
    for (int x = 1; x <= w; ++x) {
      if (row[x] == 0)
        continue;
      row[x] = std::min({row[x], up[x - 1] + 4, up[x] + 3, up[x + 1] + 4, row[x - 1] + 3});
    }
  }
  // Backward pass: lower-right half (5.1.2).
  for (int y = h; y >= 1; --y) {
    const int* down = d.ptr<int>(y + 1);
    int* row = d.ptr<int>(y);
    for (int x = w; x >= 1; --x) {
      if (row[x] == 0)
        continue;
      row[x] = std::min({row[x], down[x + 1] + 4, down[x] + 3, down[x - 1] + 4, row[x + 1] + 3});
    }
  }
  return d(cv::Rect(1, 1, w, h)).clone();
}

cv::Mat localMaxima(const cv::Mat& distance, int min_distance) {
  const int h = distance.rows;
  const int w = distance.cols;
  cv::Mat out = cv::Mat::zeros(distance.size(), CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const int* row = distance.ptr<int>(y);
    const int* up = y > 0 ? distance.ptr<int>(y - 1) : nullptr;
    const int* down = y + 1 < h ? distance.ptr<int>(y + 1) : nullptr;
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const int v = row[x];
      if (v < min_distance || v == 0)
        continue;
      bool max = true;
      for (int dx = -1; dx <= 1 && max; ++dx) {
        const int xx = x + dx;
        if (xx < 0 || xx >= w)
          continue;
        if ((up && up[xx] > v) || (down && down[xx] > v) || (dx != 0 && row[xx] > v))
          max = false;
      }
      if (max)
        o[x] = 255;
    }
  }
  return out;
}

}  // namespace bodybooth::vision
