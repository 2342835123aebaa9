#include "appliance/vision/chain_code.hpp"

#include <array>
#include <cassert>
#include <opencv2/imgproc.hpp>

namespace bodybooth::vision {
namespace {
const std::array<cv::Point, 8> kSteps = {cv::Point(1, 0),   cv::Point(1, -1), cv::Point(0, -1),
                                         cv::Point(-1, -1), cv::Point(-1, 0), cv::Point(-1, 1),
                                         cv::Point(0, 1),   cv::Point(1, 1)};

double ridgeAt(const cv::Mat& ridge, cv::Point p) {
  if (ridge.empty())
    return 0.0;
  return ridge.type() == CV_32S ? ridge.at<int>(p) : ridge.at<uint16_t>(p);
}

int squaredDistance(cv::Point a, cv::Point b) {
  const cv::Point d = a - b;
  return d.x * d.x + d.y * d.y;
}
}  // namespace

cv::Point chainStep(uint8_t code) {
  return kSteps[code & 7u];
}

uint8_t chainCodeOf(cv::Point step) {
  for (uint8_t c = 0; c < 8; ++c) {
    if (kSteps[c] == step)
      return c;
  }
  assert(false && "not a unit step");
  return 0;
}

ChainCode boundaryChain(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask != 0, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  ChainCode chain;
  if (contours.empty()) {
    return chain;
  }
  size_t best = 0;
  for (size_t i = 1; i < contours.size(); ++i) {
    if (std::abs(cv::contourArea(contours[i])) > std::abs(cv::contourArea(contours[best]))) {
      best = i;
    }
  }
  const std::vector<cv::Point>& c = contours[best];
  // findContours starts at the topmost-leftmost pixel already; keep that as the start.
  chain.start = c.front();
  chain.codes.reserve(c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    const cv::Point next = c[(i + 1) % c.size()];
    if (next == c[i])
      continue;  // a one-pixel region
    chain.codes.push_back(chainCodeOf(next - c[i]));
  }
  return chain;
}

std::vector<cv::Point> decodeChain(const ChainCode& chain) {
  std::vector<cv::Point> points;
  points.reserve(chain.codes.size() + 1);
  cv::Point p = chain.start;
  points.push_back(p);
  for (size_t i = 0; i + 1 < chain.codes.size(); ++i) {
    p += chainStep(chain.codes[i]);
    points.push_back(p);
  }
  return points;
}

std::vector<cv::Point> modifiedChainCode(const cv::Mat& skeleton, const cv::Mat& ridge,
                                         cv::Point from, cv::Point to, int gap_radius) {
  const cv::Rect image(0, 0, skeleton.cols, skeleton.rows);
  std::vector<cv::Point> chain{from};
  cv::Mat visited = cv::Mat::zeros(skeleton.size(), CV_8UC1);
  visited.at<uint8_t>(from) = 1;
  cv::Point p = from;
  const size_t limit = static_cast<size_t>(skeleton.total());
  while (p != to && chain.size() < limit) {
    const int dist_now = squaredDistance(p, to);
    // 1. An unvisited skeleton neighbour that moves towards the end point.
    cv::Point next(-1, -1);
    double best_ridge = -1.0;
    for (const cv::Point& s : kSteps) {
      const cv::Point q = p + s;
      if (!image.contains(q) || !skeleton.at<uint8_t>(q) || visited.at<uint8_t>(q))
        continue;
      if ((q - p).dot(to - p) <= 0)
        continue;  // against the trend of the arm
      const double r = ridgeAt(ridge, q);
      if (r > best_ridge ||
          (r == best_ridge && squaredDistance(q, to) < squaredDistance(next, to))) {
        best_ridge = r;
        next = q;
      }
    }
    // 2. A gap: the nearest skeleton pixel within the gap radius that is closer to the end.
    if (next.x < 0) {
      const cv::Rect box =
          cv::Rect(p.x - gap_radius, p.y - gap_radius, 2 * gap_radius + 1, 2 * gap_radius + 1) &
          image;
      int best = gap_radius * gap_radius + 1;
      for (int y = box.y; y < box.y + box.height; ++y) {
        const uint8_t* srow = skeleton.ptr<uint8_t>(y);
        const uint8_t* vrow = visited.ptr<uint8_t>(y);
        for (int x = box.x; x < box.x + box.width; ++x) {
          if (!srow[x] || vrow[x])
            continue;
          const cv::Point q(x, y);
          if (squaredDistance(q, to) >= dist_now)
            continue;
          const int d = squaredDistance(q, p);
          if (d < best) {
            best = d;
            next = q;
          }
        }
      }
      if (next.x < 0) {
        chain.push_back(to);
        break;
      }
    }
    visited.at<uint8_t>(next) = 1;
    chain.push_back(next);
    p = next;
  }
  return chain;
}

}  // namespace bodybooth::vision
