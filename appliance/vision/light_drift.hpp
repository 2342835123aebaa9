// The booth's light and the camera's gain drift between the empty-booth plate and a shot: a
// lamp warms up or ages, daylight comes in, the exposure settles a little differently. Where
// the booth is seen in both, the shot is the plate with each colour channel scaled by its own
// gain (a diagonal, von Kries model of a change of illuminant or gain). The gains are measured
// on the booth itself, the part of the frame that the subject does not cover, found as the
// consensus of the frame: a person covers a fifth of it at most, so the median ratio is the
// booth's, and the pixels that agree with it are the curtain and floor; the subject and its
// shadows do not. Then the frame is divided by the gains before it is segmented.
#pragma once

#include <opencv2/core/mat.hpp>

namespace bodybooth::vision {

struct LightDriftOptions {
  bool compensate = true;  // false: measured and reported only, the frame left as it is
  // A pixel agrees with the booth's gains when every channel's ratio is within this of them
  // (relative): wider than the sensor's noise on the coarse grid, narrower than a shadow.
  float agreement_tolerance = 0.06f;
  // Beyond this change in any channel (relative), or with less than min_agreement of the
  // usable samples agreeing, the shot is not the plate under another light: the booth
  // changed and the plate must be taken again.
  float max_gain_change = 0.25f;
  float min_agreement = 0.5f;
  // Gains closer than this to 1 leave the frame as it is (relative): 1 % of a curtain's
  // 150 DN is far inside the chroma threshold.
  float ignore_below = 0.01f;
  // Throws std::invalid_argument naming the first bad field.
  void check() const;
};

struct LightDrift {
  cv::Vec3f gain{1.f, 1.f, 1.f};  // per channel, BGR: shot ≈ gain · plate on the booth
  double agreement = 1.0;         // fraction of the usable samples that agree with the gains
  int samples = 0;                // usable samples (neither too dark nor saturated)
  bool compensable = true;        // false: the scene changed, not only the light
  double largestChange() const;   // max |gain − 1| over the channels
};

// The drift of `frame_bgr` against `plate_bgr` (8-bit BGR, same size), from some 5 000
// pixels spread over them: pass the two at a coarse scale (as BackgroundModel::coarse()) so
// that the sensor's noise is averaged down.
LightDrift estimateLightDrift(const cv::Mat& plate_bgr, const cv::Mat& frame_bgr,
                              const LightDriftOptions& options);

// `frame_bgr` with the drift taken out (each channel divided by its gain, saturated), inside
// `region` only when it is given (the rest copied as it is); the frame itself, not a copy,
// when no gain is further than options.ignore_below from 1.
cv::Mat compensateLightDrift(const cv::Mat& frame_bgr, const LightDrift& drift,
                             const LightDriftOptions& options, const cv::Rect& region = {});

}  // namespace bodybooth::vision
