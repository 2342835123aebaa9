// Runs of subject pixels along a mask's row, for the silhouette and lower-body analyses
// (internal to bodybooth_vision).
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace bodybooth::vision {

struct Run {
  int begin;  // first subject column
  int end;    // one past the last
};

// The runs of nonzero pixels of row y of `mask` (CV_8U) between columns x0 and x1 (one past),
// left to right.
inline std::vector<Run> runsOfRow(const cv::Mat& mask, int y, int x0, int x1) {
  std::vector<Run> runs;
  const uint8_t* row = mask.ptr<uint8_t>(y);
  int x = x0;
  while (x < x1) {
    while (x < x1 && !row[x])
      ++x;
    if (x >= x1)
      break;
    const int begin = x;
    while (x < x1 && row[x])
      ++x;
    runs.push_back({begin, x});
  }
  return runs;
}

}  // namespace bodybooth::vision
