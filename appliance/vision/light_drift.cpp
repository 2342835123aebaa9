#include "appliance/vision/light_drift.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace bodybooth::vision {
namespace {

// A channel this dark in the plate says little about a gain; one this bright may be clipped.
constexpr int kDarkest = 12;
constexpr int kBrightest = 245;
// Besides the relative tolerance, a sample may differ by the coarse grid's noise (DN).
constexpr float kNoiseDn = 2.5f;
constexpr int kRounds = 4;

struct Sample {
  std::array<float, 3> plate, frame;
};

bool agrees(const Sample& s, const cv::Vec3f& gain, float tolerance) {
  for (int c = 0; c < 3; ++c) {
    const float expected = gain[c] * s.plate[c];
    if (std::abs(s.frame[c] - expected) > tolerance * expected + kNoiseDn)
      return false;
  }
  return true;
}

}  // namespace

void LightDriftOptions::check() const {
  auto require = [](bool ok, const char* field, const char* range, float value) {
    if (!ok)
      throw std::invalid_argument(std::string("light_drift.") + field + " must be " + range +
                                  ", got " + std::to_string(value));
  };
  require(agreement_tolerance > 0.f && agreement_tolerance <= 0.5f, "agreement_tolerance",
          "in (0, 0.5]", agreement_tolerance);
  require(max_gain_change > 0.f && max_gain_change <= 1.f, "max_gain_change", "in (0, 1]",
          max_gain_change);
  require(min_agreement > 0.f && min_agreement <= 1.f, "min_agreement", "in (0, 1]", min_agreement);
  require(ignore_below >= 0.f && ignore_below < max_gain_change, "ignore_below",
          "in [0, max_gain_change)", ignore_below);
}

double LightDrift::largestChange() const {
  double worst = 0;
  for (int c = 0; c < 3; ++c)
    worst = std::max(worst, std::abs(static_cast<double>(gain[c]) - 1.0));
  return worst;
}

LightDrift estimateLightDrift(const cv::Mat& plate_bgr, const cv::Mat& frame_bgr,
                              const LightDriftOptions& options) {
  if (plate_bgr.type() != CV_8UC3 || frame_bgr.type() != CV_8UC3 ||
      plate_bgr.size() != frame_bgr.size())
    throw std::invalid_argument("light drift: plate and frame must be 8-bit BGR of one size");
  // Some 5 000 samples spread over the frame are plenty for three gains (the noise of a gain
  // is then 0.02 % for 1.5 % of noise a sample).
  const int step = std::max(
      1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(plate_bgr.total()) / 5000.0))));
  std::vector<Sample> samples;
  samples.reserve(plate_bgr.total() / static_cast<size_t>(step * step) + 1);
  for (int y = step / 2; y < plate_bgr.rows; y += step) {
    const auto* p = plate_bgr.ptr<cv::Vec3b>(y);
    const auto* f = frame_bgr.ptr<cv::Vec3b>(y);
    for (int x = step / 2; x < plate_bgr.cols; x += step) {
      bool usable = true;
      Sample s;
      for (int c = 0; c < 3; ++c) {
        usable = usable && p[x][c] >= kDarkest && p[x][c] <= kBrightest && f[x][c] <= kBrightest;
        s.plate[c] = p[x][c];
        s.frame[c] = f[x][c];
      }
      if (usable)
        samples.push_back(s);
    }
  }
  LightDrift drift;
  drift.samples = static_cast<int>(samples.size());
  if (samples.empty()) {
    drift.agreement = 0;
    drift.compensable = false;
    return drift;
  }
  // The median ratio per channel is the booth's: the subject covers far less than half.
  std::vector<float> ratios(samples.size());
  for (int c = 0; c < 3; ++c) {
    for (size_t i = 0; i < samples.size(); ++i)
      ratios[i] = samples[i].frame[c] / samples[i].plate[c];
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    drift.gain[c] = ratios[ratios.size() / 2];
  }
  // Then the gains of the samples that agree with them, in turn: the ratio of the sums, which
  // weighs each sample by its brightness as its noise does.
  size_t agreeing = 0;
  for (int round = 0; round < kRounds; ++round) {
    std::array<double, 3> frame_sum{}, plate_sum{};
    agreeing = 0;
    for (const Sample& s : samples) {
      if (!agrees(s, drift.gain, options.agreement_tolerance))
        continue;
      ++agreeing;
      for (int c = 0; c < 3; ++c) {
        frame_sum[c] += static_cast<double>(s.frame[c]);
        plate_sum[c] += static_cast<double>(s.plate[c]);
      }
    }
    if (agreeing == 0)
      break;
    for (int c = 0; c < 3; ++c)
      drift.gain[c] = static_cast<float>(frame_sum[c] / plate_sum[c]);
  }
  drift.agreement = static_cast<double>(agreeing) / static_cast<double>(samples.size());
  drift.compensable = drift.agreement >= static_cast<double>(options.min_agreement) &&
                      drift.largestChange() <= static_cast<double>(options.max_gain_change);
  return drift;
}

cv::Mat compensateLightDrift(const cv::Mat& frame_bgr, const LightDrift& drift,
                             const LightDriftOptions& options, const cv::Rect& region) {
  if (drift.largestChange() <= static_cast<double>(options.ignore_below))
    return frame_bgr;
  // A table per channel: one lookup a byte, where a multiply converts every byte to double
  // (and OpenCV's LUT with a three-channel table is slower still).
  std::array<std::array<uint8_t, 256>, 3> table;
  for (int c = 0; c < 3; ++c) {
    for (int v = 0; v < 256; ++v)
      table[c][v] = cv::saturate_cast<uint8_t>(v / drift.gain[c]);
  }
  const cv::Rect inside = region.empty() ? cv::Rect(cv::Point(0, 0), frame_bgr.size())
                                         : region & cv::Rect(cv::Point(0, 0), frame_bgr.size());
  cv::Mat out = region.empty() ? cv::Mat(frame_bgr.size(), CV_8UC3) : frame_bgr.clone();
  for (int y = inside.y; y < inside.y + inside.height; ++y) {
    const uint8_t* in = frame_bgr.ptr<uint8_t>(y) + 3 * inside.x;
    uint8_t* o = out.ptr<uint8_t>(y) + 3 * inside.x;
    for (int x = 0; x < inside.width; ++x, in += 3, o += 3) {
      o[0] = table[0][in[0]];
      o[1] = table[1][in[1]];
      o[2] = table[2][in[2]];
    }
  }
  return out;
}

}  // namespace bodybooth::vision
