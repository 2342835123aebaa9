#include "appliance/vision/segmentation.hpp"

#include "appliance/vision/plate_kernel.hpp"
#include "appliance/vision/silhouette.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace bodybooth::vision {
namespace {

void requireBgr(const cv::Mat& image, const char* what) {
  if (image.empty()) {
    throw std::invalid_argument(std::string(what) + " is empty");
  }
  if (image.type() != CV_8UC3) {
    throw std::invalid_argument(std::string(what) + " is not an 8-bit 3-channel (BGR) image");
  }
}

cv::Mat prefilter(const cv::Mat& image, int size) {
  if (size <= 1) {
    return image;
  }
  cv::Mat out;
  cv::blur(image, out, cv::Size(size, size), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  return out;
}

// Median of each channel of the plate, as a unit vector: the booth colour.
cv::Vec3f medianColour(const cv::Mat& bgr) {
  cv::Vec3f c;
  const int step = std::max(1, static_cast<int>(std::sqrt(bgr.total() / 20000.0)));
  for (int ch = 0; ch < 3; ++ch) {
    std::vector<uint8_t> values;
    values.reserve(bgr.total() / (step * step) + 1);
    for (int y = 0; y < bgr.rows; y += step) {
      const auto* row = bgr.ptr<cv::Vec3b>(y);
      for (int x = 0; x < bgr.cols; x += step)
        values.push_back(row[x][ch]);
    }
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    c[ch] = values[values.size() / 2];
  }
  const float norm = std::sqrt(c.dot(c));
  return norm > 0.f ? c / norm : cv::Vec3f(1.f, 0.f, 0.f);
}

using detail::kMinBoothSin2;

// The classification of one pixel from (possibly σ-scaled) colours. Returns the squared
// chromaticity distortion after the booth discount through cd2 and α through alpha.
struct Classified {
  float alpha;
  float cd2;
  float cd2_booth;
};

// Branch-free so that the row loops vectorise; `shadow` is 1 to apply the booth-shadow
// discount and 0 not to.
inline Classified classify(float f0, float f1, float f2, float e0, float e1, float e2, float b0,
                           float b1, float b2, float shadow) {
  const float ee = std::max(e0 * e0 + e1 * e1 + e2 * e2, 1e-3f);
  const float inv = 1.f / ee;
  const float fe = f0 * e0 + f1 * e1 + f2 * e2;
  const float ff = f0 * f0 + f1 * f1 + f2 * f2;
  const float alpha = fe * inv;
  const float cd2 = std::max(ff - fe * alpha, 0.f);
  // Residual r = F − αE is orthogonal to E, so r·u for u = B − (E·B/E·E)E is r·B.
  const float eb = e0 * b0 + e1 * b1 + e2 * b2;
  const float ru = (f0 * b0 + f1 * b1 + f2 * b2) - alpha * eb;
  const float uu = std::max(1.f - eb * eb * inv, 1e-6f);
  const float discount = shadow * static_cast<float>(ru > 0.f) * static_cast<float>(alpha < 1.f) *
                         static_cast<float>(uu >= kMinBoothSin2);
  const float cd2_booth = std::max(cd2 - discount * ru * ru / uu, 0.f);
  return {alpha, cd2, cd2_booth};
}

// Statistical model: per pixel [μ0 μ1 μ2 s0 s1 s2 1/b pad] with s_c = 1/σ_c.
void classifyRowStatistical(const uint8_t* f, const float* stat, uint8_t* out, int n,
                            cv::Vec3f booth, float alpha_low, float alpha_high, float t2,
                            float shadow) {
  for (int i = 0; i < n; ++i) {
    const float* p = stat + 8 * i;
    const Classified c = classify(f[3 * i] * p[3], f[3 * i + 1] * p[4], f[3 * i + 2] * p[5],
                                  p[0] * p[3], p[1] * p[4], p[2] * p[5], booth[0] * p[3],
                                  booth[1] * p[4], booth[2] * p[5], shadow);
    const float inv_b = p[6];
    const bool subject =
        (c.cd2_booth * inv_b * inv_b > t2) | (c.alpha < alpha_low) | (c.alpha > alpha_high);
    out[i] = static_cast<uint8_t>(-static_cast<int>(subject));
  }
}

}  // namespace

void SegmentationOptions::check() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("segmentation options: " + what);
  };
  if (prefilter_px < 1 || prefilter_px % 2 == 0 || prefilter_px > 15) {
    fail("prefilter_px must be an odd number of pixels from 1 to 15, got " +
         std::to_string(prefilter_px));
  }
  if (!(alpha_low >= 0.f && alpha_low < 1.f)) {
    fail("alpha_low must be in [0, 1), got " + std::to_string(alpha_low));
  }
  if (!(alpha_high > 1.f && alpha_high < 100.f)) {
    fail("alpha_high must be in (1, 100), got " + std::to_string(alpha_high));
  }
  if (!(chroma_threshold > 0.f && chroma_threshold < 442.f)) {
    fail("chroma_threshold must be in (0, 442), got " + std::to_string(chroma_threshold));
  }
  if (!(coverage > 0.f && coverage < 1.f)) {
    fail("coverage must be in (0, 1), got " + std::to_string(coverage));
  }
  if (!(shade_allowance >= 0.f && shade_allowance <= 100.f)) {
    fail("shade_allowance must be in [0, 100], got " + std::to_string(shade_allowance));
  }
  if (!(contact_shadow_height >= 0.f && contact_shadow_height <= 0.5f)) {
    fail("contact_shadow_height must be in [0, 0.5], got " + std::to_string(contact_shadow_height));
  }
  if (!(contact_shadow_margin > 0.f && contact_shadow_margin < 442.f)) {
    fail("contact_shadow_margin must be in (0, 442), got " + std::to_string(contact_shadow_margin));
  }
  if (coarse_step_px < 1 || coarse_step_px > 16) {
    fail("coarse_step_px must be from 1 to 16, got " + std::to_string(coarse_step_px));
  }
  if (region_margin_px < 0) {
    fail("region_margin_px must not be negative, got " + std::to_string(region_margin_px));
  }
  if (refine_radius_px < 0 || refine_radius_px > 8) {
    fail("refine_radius_px must be from 0 to 8, got " + std::to_string(refine_radius_px));
  }
  if (refine_passes < 0 || refine_passes > 8) {
    fail("refine_passes must be from 0 to 8, got " + std::to_string(refine_passes));
  }
  if (!(gap_coverage >= 0.f && gap_coverage < 1.f)) {
    fail("gap_coverage must be in [0, 1), got " + std::to_string(gap_coverage));
  }
  if (!(gap_contrast >= 1.f && gap_contrast < 442.f)) {
    fail("gap_contrast must be in [1, 442), got " + std::to_string(gap_contrast));
  }
  try {
    light_drift.check();
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
}

BackgroundModel BackgroundModel::fromPlate(const cv::Mat& plate_bgr,
                                           const SegmentationOptions& options) {
  requireBgr(plate_bgr, "background plate");
  BackgroundModel model;
  model.raw_ = plate_bgr.clone();
  model.filtered_ = prefilter(model.raw_, options.prefilter_px).clone();
  model.coarse_ = coarseFrame(model.raw_, options);
  model.booth_ = medianColour(model.raw_);
  return model;
}

BackgroundModel BackgroundModel::fromFrames(const std::vector<cv::Mat>& frames,
                                            const SegmentationOptions& options) {
  if (frames.size() < 2) {
    throw std::invalid_argument("a statistical background model needs at least 2 frames, got " +
                                std::to_string(frames.size()));
  }
  for (size_t i = 0; i < frames.size(); ++i) {
    requireBgr(frames[i], "background frame");
    if (frames[i].size() != frames[0].size()) {
      throw std::invalid_argument("background frame " + std::to_string(i) +
                                  " differs in size from frame 0");
    }
  }
  const cv::Size size = frames[0].size();
  std::vector<cv::Mat> filtered;
  cv::Mat sum = cv::Mat::zeros(size, CV_64FC3);
  cv::Mat sum2 = cv::Mat::zeros(size, CV_64FC3);
  for (const cv::Mat& frame : frames) {
    filtered.push_back(prefilter(frame, options.prefilter_px));
    cv::Mat f;
    filtered.back().convertTo(f, CV_64FC3);
    sum += f;
    sum2 += f.mul(f);
  }
  const double n = static_cast<double>(frames.size());
  cv::Mat mean = sum / n;
  cv::Mat var = sum2 / n - mean.mul(mean);

  BackgroundModel model;
  mean.convertTo(model.filtered_, CV_8UC3);
  cv::Mat raw_sum = cv::Mat::zeros(size, CV_64FC3);
  for (const cv::Mat& frame : frames)
    cv::accumulate(frame, raw_sum);
  cv::Mat raw_mean = raw_sum / n;
  raw_mean.convertTo(model.raw_, CV_8UC3);
  model.booth_ = medianColour(model.raw_);

  model.stat_.create(size, CV_32FC(8));
  constexpr double kMinSigma = 1.0;  // DN: quantisation floor
  for (int y = 0; y < size.height; ++y) {
    const auto* m = mean.ptr<cv::Vec3d>(y);
    const auto* v = var.ptr<cv::Vec3d>(y);
    auto* s = model.stat_.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        s[8 * x + c] = static_cast<float>(m[x][c]);
        s[8 * x + 3 + c] =
            static_cast<float>(1.0 / std::max(std::sqrt(std::max(v[x][c], 0.0)), kMinSigma));
      }
      s[8 * x + 6] = 0.f;
      s[8 * x + 7] = 0.f;
    }
  }
  // b_i: RMS of the σ-scaled CD of each training frame against the model.
  for (const cv::Mat& f : filtered) {
    for (int y = 0; y < size.height; ++y) {
      const auto* fr = f.ptr<uint8_t>(y);
      auto* s = model.stat_.ptr<float>(y);
      for (int x = 0; x < size.width; ++x) {
        float* p = s + 8 * x;
        const Classified c = classify(fr[3 * x] * p[3], fr[3 * x + 1] * p[4], fr[3 * x + 2] * p[5],
                                      p[0] * p[3], p[1] * p[4], p[2] * p[5], 0.f, 0.f, 0.f, 0.f);
        p[7] += c.cd2;
      }
    }
  }
  constexpr float kMinB = 0.5f;  // σ units
  for (int y = 0; y < size.height; ++y) {
    auto* s = model.stat_.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      const float b = std::sqrt(s[8 * x + 7] / static_cast<float>(n));
      s[8 * x + 6] = 1.f / std::max(b, kMinB);
      s[8 * x + 7] = 0.f;
    }
  }
  return model;
}

Distortion distortion(const cv::Vec3b& observed, const cv::Vec3b& expected,
                      const cv::Vec3f& booth_unit) {
  const Classified c = classify(observed[0], observed[1], observed[2], expected[0], expected[1],
                                expected[2], booth_unit[0], booth_unit[1], booth_unit[2], 1.f);
  return {c.alpha, std::sqrt(c.cd2), std::sqrt(c.cd2_booth)};
}

namespace {
detail::PlateThresholds plateThresholds(const BackgroundModel& model,
                                        const SegmentationOptions& options) {
  detail::PlateThresholds t;
  for (int c = 0; c < 3; ++c)
    t.booth[c] = model.boothColour()[c];
  t.alpha_low = options.alpha_low;
  t.alpha_high = options.alpha_high;
  t.chroma2 = options.chroma_threshold * options.chroma_threshold;
  t.shadow = options.booth_shadow;
  return t;
}

}  // namespace

void checkFrame(const BackgroundModel& model, const cv::Mat& frame_bgr) {
  requireBgr(frame_bgr, "frame");
  if (frame_bgr.size() != model.size()) {
    throw std::invalid_argument("frame is " + std::to_string(frame_bgr.cols) + "x" +
                                std::to_string(frame_bgr.rows) + " but the background is " +
                                std::to_string(model.size().width) + "x" +
                                std::to_string(model.size().height));
  }
}

const char* plateKernelName() {
  return detail::plateKernels().front().name;
}

void segment(const BackgroundModel& model, const cv::Mat& frame_bgr,
             const SegmentationOptions& options, cv::Mat& mask) {
  segment(model, frame_bgr, options, mask, cv::Rect(cv::Point(0, 0), frame_bgr.size()));
}

void segment(const BackgroundModel& model, const cv::Mat& frame_bgr,
             const SegmentationOptions& options, cv::Mat& mask, const cv::Rect& region) {
  checkFrame(model, frame_bgr);
  mask.create(frame_bgr.size(), CV_8UC1);
  const cv::Rect roi = region & cv::Rect(cv::Point(0, 0), frame_bgr.size());
  if (roi != cv::Rect(cv::Point(0, 0), frame_bgr.size())) {
    mask.setTo(0);
  }
  if (roi.empty()) {
    return;
  }
  // Filtering a sub-image reads the pixels around it, so the region's edge is filtered as in
  // the whole frame.
  const cv::Mat filtered = prefilter(frame_bgr(roi), options.prefilter_px);
  const detail::PlateThresholds t = plateThresholds(model, options);
  for (int y = 0; y < roi.height; ++y) {
    uint8_t* out = mask.ptr<uint8_t>(roi.y + y) + roi.x;
    if (model.statistical()) {
      classifyRowStatistical(filtered.ptr<uint8_t>(y),
                             model.statistics().ptr<float>(roi.y + y) + 8 * roi.x, out, roi.width,
                             model.boothColour(), t.alpha_low, t.alpha_high, t.chroma2,
                             t.shadow ? 1.f : 0.f);
    } else {
      detail::classifyPlateRow(filtered.ptr<uint8_t>(y),
                               model.filtered().ptr<uint8_t>(roi.y + y) + 3 * roi.x, out, roi.width,
                               t);
    }
  }
}

cv::Mat coarseFrame(const cv::Mat& frame_bgr, const SegmentationOptions& options) {
  // Each coarse pixel is the mean of its step × step block, which averages the sensor's noise
  // down by the step (bilinear sampling took 2 × 2 pixels: with 3 DN of noise, the speckle in
  // a soft shadow on the curtain closed into a region larger than the person). The plate's
  // coarse copy is made once, the same way.
  const int step = std::max(options.coarse_step_px, 1);
  const cv::Size size(std::max(1, frame_bgr.cols / step), std::max(1, frame_bgr.rows / step));
  // A power of two in halvings: OpenCV's 2 × 2 means are three times as fast as one 4 × 4
  // (0.55 against 1.8 ms at 1920 × 1080), and the same to within a rounding.
  cv::Mat coarse = frame_bgr;
  int left = step;
  while (left > 1 && left % 2 == 0 && coarse.cols / 2 >= size.width &&
         coarse.rows / 2 >= size.height) {
    cv::Mat half;
    cv::resize(coarse, half, {coarse.cols / 2, coarse.rows / 2}, 0, 0, cv::INTER_AREA);
    coarse = half;
    left /= 2;
  }
  if (coarse.size() != size || coarse.data == frame_bgr.data) {
    cv::Mat exact;
    cv::resize(coarse, exact, size, 0, 0, cv::INTER_AREA);
    coarse = exact;
  }
  return coarse;
}

cv::Rect findSubjectRegion(const BackgroundModel& model, const cv::Mat& frame_bgr,
                           const SegmentationOptions& options, double* changed_fraction) {
  checkFrame(model, frame_bgr);
  if (model.statistical() || options.coarse_step_px <= 1) {
    return cv::Rect(cv::Point(0, 0), frame_bgr.size());
  }
  return findSubjectRegionFromCoarse(model, coarseFrame(frame_bgr, options), frame_bgr.size(),
                                     options, changed_fraction);
}

cv::Rect findSubjectRegionFromCoarse(const BackgroundModel& model, const cv::Mat& coarse,
                                     cv::Size frame_size, const SegmentationOptions& options,
                                     double* changed_fraction,
                                     std::vector<cv::Rect>* other_people) {
  const cv::Rect whole(cv::Point(0, 0), frame_size);
  if (model.statistical() || options.coarse_step_px <= 1) {
    return whole;
  }
  if (coarse.size() != model.coarse().size() || coarse.type() != CV_8UC3)
    throw std::invalid_argument("the coarse frame is not the shape of the plate's coarse copy");
  cv::Mat coarse_mask(coarse.size(), CV_8UC1);
  const detail::PlateThresholds thresholds = plateThresholds(model, options);
  for (int y = 0; y < coarse.rows; ++y) {
    detail::classifyPlateRow(coarse.ptr<uint8_t>(y), model.coarse().ptr<uint8_t>(y),
                             coarse_mask.ptr<uint8_t>(y), coarse.cols, thresholds);
  }
  if (changed_fraction)
    *changed_fraction = static_cast<double>(cv::countNonZero(coarse_mask)) /
                        static_cast<double>(coarse_mask.total());
  // Join the body's parts (an arm thinned by the averaging), then keep the largest region.
  cv::morphologyEx(coarse_mask, coarse_mask, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(coarse_mask, labels, stats, centroids, 8, CV_32S);
  auto area = [&](int i) { return stats.at<int>(i, cv::CC_STAT_AREA); };
  auto boxOf = [&](int i) {
    return cv::Rect(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                    stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
  };
  int subject = 0;
  for (int i = 1; i < n; ++i) {
    if (subject == 0 || area(i) > area(subject))
      subject = i;
  }
  // Sensor noise leaves specks; a subject is far larger than any of them.
  constexpr double kMinSubjectFraction = 0.002;
  if (subject == 0 ||
      area(subject) < kMinSubjectFraction * static_cast<double>(coarse_mask.total())) {
    return {};
  }
  const double sx = static_cast<double>(frame_size.width) / coarse.cols;
  const double sy = static_cast<double>(frame_size.height) / coarse.rows;
  const int m = options.region_margin_px;
  auto frameBox = [&](const cv::Rect& box) {
    const int x0 = static_cast<int>(box.x * sx) - m;
    const int y0 = static_cast<int>(box.y * sy) - m;
    const int x1 = static_cast<int>(std::ceil((box.x + box.width) * sx)) + m;
    const int y1 = static_cast<int>(std::ceil((box.y + box.height) * sy)) + m;
    return cv::Rect(cv::Point(x0, y0), cv::Point(x1, y1)) & whole;
  };
  if (other_people) {
    // Another person: a region at least half the subject's height with a quarter of its area,
    // most of it unlike the booth by far more than the thresholds (darker than any shadow, or
    // three times the chroma threshold). The subject's soft shadow on a curtain can be as
    // large, but only just passes the thresholds.
    other_people->clear();
    const cv::Rect s = boxOf(subject);
    for (int i = 1; i < n; ++i) {
      const cv::Rect b = boxOf(i);
      if (i == subject || 2 * b.height < s.height || 4 * area(i) < area(subject))
        continue;
      int strong = 0;
      for (int y = b.y; y < b.y + b.height; ++y) {
        for (int x = b.x; x < b.x + b.width; ++x) {
          if (labels.at<int>(y, x) != i)
            continue;
          const Distortion d = distortion(coarse.at<cv::Vec3b>(y, x),
                                          model.coarse().at<cv::Vec3b>(y, x), model.boothColour());
          strong += d.alpha < options.alpha_low || d.alpha > options.alpha_high ||
                    d.cd_booth > 3.f * options.chroma_threshold;
        }
      }
      if (2 * strong >= area(i))
        other_people->push_back(frameBox(b));
    }
  }
  return frameBox(boxOf(subject));
}

namespace {
// The linear mix F = c S + (1 − c) E of a boundary pixel F, subject colour S and plate E.
struct Mix {
  float num = 0.f;  // (F − E)·(S − E): the coverage is num / den
  float den = 0.f;  // |S − E|²
};

Mix mixOf(const cv::Vec3b& f, const cv::Vec3b& s, const cv::Vec3b& e) {
  Mix m;
  for (int c = 0; c < 3; ++c) {
    const float se = static_cast<float>(s[c]) - e[c];
    m.num += (static_cast<float>(f[c]) - e[c]) * se;
    m.den += se * se;
  }
  return m;
}

// The coverage 1 − b of F = a S + b E that minimises |F − a S − b E|² + λ (a + b − 1)², with
// λ = |S|² / allowance² (SegmentationOptions::shade_allowance); the linear mix when 0.
// a + b − 1 = c (k − 1) for a subject shaded by k at the edge, so the second term prices
// the shading offset (a + b − 1) S in DN. Doubles: at λ's scale the 2 × 2 determinant of
// 8-bit colours cancels most of float's digits.
float coverageOf(const cv::Vec3b& f, const cv::Vec3b& s, const cv::Vec3b& e, const Mix& mix,
                 float allowance) {
  if (allowance <= 0.f)
    return mix.num / mix.den;
  const cv::Vec3d fv(f);
  const cv::Vec3d sv(s);
  const cv::Vec3d ev(e);
  const double a = allowance;
  const double s2 = sv.dot(sv);
  const double lambda = s2 / (a * a);
  const double ss = s2 + lambda;
  const double se = sv.dot(ev) + lambda;
  const double ee = ev.dot(ev) + lambda;
  const double fs = fv.dot(sv) + lambda;
  const double fe = fv.dot(ev) + lambda;
  // det = |S|²|E|² − (S·E)² + λ|S − E|² > 0 for S ≠ E (the caller's mix.den ≥ 1).
  const double det = ss * ee - se * se;
  return static_cast<float>(1.0 - (ss * fe - se * fs) / det);
}

// Is F the plate darkened (F ≈ αE, α < 1) rather than a mix of S and E, by more than
// `margin`? Both are distances of F from a line through E: to the shadow line through the
// origin, and to the mixing line towards S.
bool darkenedPlate(const cv::Vec3b& f, const cv::Vec3b& e, const Mix& mix, float margin) {
  const cv::Vec3f fv(f);
  const cv::Vec3f ev(e);
  const float fe = fv.dot(ev);
  const float ee = ev.dot(ev);
  if (!(fe < ee))
    return false;  // not darker than the plate
  const cv::Vec3f d = fv - ev;
  const float off_mix = std::sqrt(std::max(d.dot(d) - mix.num * mix.num / mix.den, 0.f));
  const float off_shadow = std::sqrt(std::max(fv.dot(fv) - fe * fe / ee, 0.f));
  return off_mix - off_shadow > margin;
}

// refineBoundary() on (sub-)images of the same size; `mask` may be a view into a larger mask.
// Rows from `shadow_row` on are tested for contact shadow.
void refineBoundaryIn(const cv::Mat& plate, const cv::Mat& frame_bgr, int r, float coverage,
                      float allowance, int shadow_row, float shadow_margin, cv::Mat mask) {
  cv::Mat inner;
  cv::Mat outer;
  // r erosions by a 3 × 3 square are one by a (2r + 1) square, in one pass.
  cv::erode(mask, inner, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1)));
  cv::dilate(mask, outer, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  const int h = mask.rows;
  const int w = mask.cols;
  // Offsets to look for the nearest interior pixel at, nearest first (raster order on ties).
  const int search = r + 1;
  std::vector<cv::Point> offsets;
  for (int dy = -search; dy <= search; ++dy) {
    for (int dx = -search; dx <= search; ++dx)
      offsets.emplace_back(dx, dy);
  }
  std::stable_sort(offsets.begin(), offsets.end(),
                   [](const cv::Point& a, const cv::Point& b) { return a.dot(a) < b.dot(b); });
  const cv::Rect bounds(0, 0, w, h);
  // The band: within a pixel outside the boundary and r inside it. Each of its pixels is
  // decided from `inner`, so the mask can be written as we go.
  cv::Mat band;
  cv::subtract(outer, inner, band);
  std::vector<cv::Point> pixels;
  cv::findNonZero(band, pixels);
  // The same offsets within `inner`'s rows, for pixels whose search stays inside it.
  std::vector<std::ptrdiff_t> steps;
  for (const cv::Point& d : offsets)
    steps.push_back(d.y * static_cast<std::ptrdiff_t>(inner.step[0]) + d.x);
  for (const cv::Point& p : pixels) {
    // Nearest interior pixel: the subject colour S of the mix.
    cv::Point s(-1, -1);
    if (p.x >= search && p.y >= search && p.x + search < w && p.y + search < h) {
      const uint8_t* centre = inner.ptr<uint8_t>(p.y) + p.x;
      for (size_t k = 0; k < steps.size(); ++k) {
        if (centre[steps[k]]) {
          s = p + offsets[k];
          break;
        }
      }
    } else {
      for (const cv::Point& d : offsets) {
        const cv::Point q = p + d;
        if (bounds.contains(q) && inner.at<uint8_t>(q)) {
          s = q;
          break;
        }
      }
    }
    if (s.x < 0)
      continue;
    const cv::Vec3b e = plate.at<cv::Vec3b>(p);
    const cv::Vec3b f = frame_bgr.at<cv::Vec3b>(p);
    const cv::Vec3b subject_colour = frame_bgr.at<cv::Vec3b>(s);
    const Mix mix = mixOf(f, subject_colour, e);
    if (mix.den < 1.f)
      continue;  // subject colour ≈ background: no evidence either way
    const bool subject = coverageOf(f, subject_colour, e, mix, allowance) >= coverage &&
                         !(p.y >= shadow_row && darkenedPlate(f, e, mix, shadow_margin));
    mask.at<uint8_t>(p) = subject ? 255 : 0;
  }
}

// Where the mask can be nonzero: `region` within the image, or all of it when empty.
cv::Rect workArea(const cv::Mat& mask, const cv::Rect& region) {
  const cv::Rect image(cv::Point(0, 0), mask.size());
  return region.empty() ? image : region & image;
}

// The silhouette's box, looking only inside `area`.
cv::Rect silhouetteBox(const cv::Mat& mask, const cv::Rect& area) {
  const cv::Rect box = cv::boundingRect(mask(area));
  return box.empty() ? box : box + area.tl();
}
}  // namespace

void refineBoundary(const BackgroundModel& model, const cv::Mat& frame_bgr,
                    const SegmentationOptions& options, cv::Mat& mask, RefineRows rows,
                    const cv::Rect& region) {
  const int r = options.refine_radius_px;
  if (r == 0) {
    return;
  }
  // Work in the subject's box, widened by the band and the search around it.
  const cv::Rect area = workArea(mask, region);
  const cv::Rect box = silhouetteBox(mask, area);
  if (box.empty()) {
    return;
  }
  const int pad = r + 3;
  cv::Rect work =
      cv::Rect(box.x - pad, box.y - pad, box.width + 2 * pad, box.height + 2 * pad) & area;
  // The feet: the lowest contact_shadow_height of the subject (none when 0).
  const int feet = options.contact_shadow_height > 0.f
                       ? box.y + box.height -
                             static_cast<int>(std::lround(options.contact_shadow_height *
                                                          static_cast<float>(box.height)))
                       : mask.rows;
  if (rows == RefineRows::kAboveFeet) {
    // A view into the mask: the band's erosion still sees the rows below it.
    work.height = std::min(work.height, feet - work.y);
    if (work.height <= 0)
      return;
  }
  refineBoundaryIn(model.raw()(work), frame_bgr(work), r, options.coverage, options.shade_allowance,
                   feet - work.y, options.contact_shadow_margin, mask(work));
}

void openGaps(const BackgroundModel& model, const cv::Mat& frame_bgr,
              const SegmentationOptions& options, cv::Mat& mask, const cv::Rect& region) {
  if (options.gap_coverage <= 0.f)
    return;
  const cv::Rect box = silhouetteBox(mask, workArea(mask, region));
  if (box.width < 3 || box.height < 3)
    return;
  const cv::Mat frame = frame_bgr(box);
  const cv::Mat plate = model.raw()(box);
  cv::Mat m = mask(box);
  const cv::Mat before = m.clone();
  const int w = box.width;
  const int h = box.height;
  auto distinct = [&](int x, int y) {  // squared distance from the plate
    const uint8_t* f = frame.ptr<uint8_t>(y) + 3 * x;
    const uint8_t* e = plate.ptr<uint8_t>(y) + 3 * x;
    int d = 0;
    for (int c = 0; c < 3; ++c)
      d += (f[c] - e[c]) * (f[c] - e[c]);
    return d;
  };
  const int contrast2 = static_cast<int>(std::ceil(options.gap_contrast * options.gap_contrast));
  // A pixel that is mostly plate lies less than half as far from it as the silhouette's
  // neighbour most unlike it, whose colour is then the subject colour of the mix.
  auto gap = [&](int x, int y) {
    if (x < 1 || y < 1 || x + 1 >= w || y + 1 >= h)
      return false;
    int most = -1;
    cv::Point s;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !before.at<uint8_t>(y + dy, x + dx))
          continue;
        if (const int d = distinct(x + dx, y + dy); d > most) {
          most = d;
          s = {x + dx, y + dy};
        }
      }
    }
    if (most < contrast2 || 4 * distinct(x, y) >= most)
      return false;
    const Mix mix =
        mixOf(frame.at<cv::Vec3b>(y, x), frame.at<cv::Vec3b>(s), plate.at<cv::Vec3b>(y, x));
    return mix.num < options.gap_coverage * mix.den;
  };
  // From the boundary in: the silhouette's pixels next to the background first, then the
  // pixels behind each one taken out, so that a gap opens only where it reaches the background.
  cv::Mat core;  // the pixels whose four neighbours are all silhouette
  cv::erode(before, core, cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3)),
            cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  std::vector<cv::Point> frontier;
  cv::findNonZero(before - core, frontier);
  std::vector<uint8_t> tested(static_cast<size_t>(w) * static_cast<size_t>(h), 0);
  while (!frontier.empty()) {
    const cv::Point p = frontier.back();
    frontier.pop_back();
    uint8_t& done =
        tested[static_cast<size_t>(p.y) * static_cast<size_t>(w) + static_cast<size_t>(p.x)];
    if (done)
      continue;
    done = 1;
    if (!gap(p.x, p.y))
      continue;
    m.at<uint8_t>(p) = 0;
    for (const cv::Point d :
         {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
      const cv::Point q = p + d;
      if (q.x >= 0 && q.y >= 0 && q.x < w && q.y < h && m.at<uint8_t>(q))
        frontier.push_back(q);
    }
  }
}

}  // namespace bodybooth::vision
