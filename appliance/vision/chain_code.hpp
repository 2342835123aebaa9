// Chain codes (thesis §5.2): the Freeman code of a silhouette boundary (§5.2.1) and the
// modified chain code that follows a disconnected skeleton from an arm's outer end to the
// shoulder, bridging its gaps (§5.2.2).
//
// Directions, counted counter-clockwise as seen on the screen (y grows downwards):
//   3 2 1
//   4 · 0
//   5 6 7
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <vector>

namespace bodybooth::vision {

struct ChainCode {
  cv::Point start;
  std::vector<uint8_t> codes;  // 0–7, one per step
};

// The step of a code: 0 → (1, 0), 2 → (0, −1), 4 → (−1, 0), 6 → (0, 1), odd = diagonals.
cv::Point chainStep(uint8_t code);
// The code of a unit step (|dx|, |dy| ≤ 1, not both 0).
uint8_t chainCodeOf(cv::Point step);

// The outer boundary of the largest region of `mask` (CV_8U, nonzero = inside), traced with
// cv::findContours. The first pixel is the region's top-left boundary pixel. Empty for an
// empty mask. The boundary is closed: decoding returns to `start`.
ChainCode boundaryChain(const cv::Mat& mask);
// The boundary pixels of a chain, starting at `start` (the closing return step is not
// repeated).
std::vector<cv::Point> decodeChain(const ChainCode& chain);

// Modified chain code (§5.2.2). Follows the skeleton (CV_8U, nonzero = skeleton pixel) from
// `from` (the arm's outer end) to `to` (the shoulder joint). At each pixel the next one is an
// unvisited 8-neighbour skeleton pixel that moves towards `to` — the one with the largest
// ridge value in `ridge` (CV_32S or CV_16U distance map, may be empty). Where there is none,
// the pixel is at a gap: the nearest skeleton pixel within `gap_radius` (px) that is closer
// to `to` becomes the next point (the thesis scans a rectangle towards the shoulder, which
// assumes the arms' trend; a disc does not, so the elbow below the shoulder line is reached
// too); if there is no such pixel the chain ends at `to`. The result is a list of points, not
// codes, since a gap step is longer than one pixel.
std::vector<cv::Point> modifiedChainCode(const cv::Mat& skeleton, const cv::Mat& ridge,
                                         cv::Point from, cv::Point to, int gap_radius);

}  // namespace bodybooth::vision
