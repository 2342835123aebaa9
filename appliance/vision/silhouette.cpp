#include "appliance/vision/silhouette.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "appliance/vision/runs.hpp"

namespace bodybooth::vision {
namespace {

// A morphological operation with a square element of `px` (odd; 1 = none), in place.
void morphology(cv::Mat& m, cv::MorphTypes op, int px) {
  if (px > 1)
    cv::morphologyEx(m, m, op, cv::getStructuringElement(cv::MORPH_RECT, {px, px}));
}

// The row spans (top first) of the sizeable pieces of `raw` when two or more of them together
// span a person's height: a subject split by clothing the colour of the curtain. Empty
// otherwise.
std::vector<std::pair<int, int>> splitSubject(const cv::Mat& raw, const SilhouetteOptions& o) {
  cv::Mat m = raw != 0;
  morphology(m, cv::MORPH_OPEN, o.open_px);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(m, labels, stats, centroids, 8, CV_32S);
  const double min_piece = 0.25 * o.min_area_fraction * static_cast<double>(raw.total());
  std::vector<std::pair<int, int>> pieces;
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= min_piece) {
      const int top = stats.at<int>(i, cv::CC_STAT_TOP);
      pieces.emplace_back(top, top + stats.at<int>(i, cv::CC_STAT_HEIGHT) - 1);
    }
  }
  std::sort(pieces.begin(), pieces.end());
  if (pieces.size() < 2 || pieces.back().second - pieces.front().first + 1 <
                               static_cast<int>(o.min_height_fraction * raw.rows)) {
    return {};
  }
  return pieces;
}

// The model's plate at the coarse pass's scale: its coarse copy, or made so for a
// statistical model (which has none).
cv::Mat coarsePlate(const BackgroundModel& model, const SegmentationOptions& o) {
  return model.coarse().empty() ? coarseFrame(model.raw(), o) : model.coarse();
}

std::string percent(double fraction) {
  char text[16];
  std::snprintf(text, sizeof(text), "%+.0f %%", 100.0 * fraction);
  return text;
}

std::string lightChanged(const LightDrift& d) {
  const cv::Vec3d gain = d.gain;
  const std::string gains = "red " + percent(gain[2] - 1.0) + ", green " + percent(gain[1] - 1.0) +
                            ", blue " + percent(gain[0] - 1.0);
  return "the light changed since the empty-booth image (" + gains + "; " +
         std::to_string(static_cast<int>(std::lround(100.0 * d.agreement))) +
         " % of the booth agrees with that): retake it (refresh the background plates with the "
         "booth empty)";
}

}  // namespace

void SilhouetteOptions::check() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("silhouette options: " + what);
  };
  for (const auto& [name, v] : {std::pair{"open_px", open_px}, std::pair{"close_px", close_px}}) {
    if (v < 1 || v % 2 == 0 || v > 31) {
      fail(std::string(name) + " must be an odd number of pixels from 1 to 31, got " +
           std::to_string(v));
    }
  }
  if (!(min_area_fraction > 0.0 && min_area_fraction < 1.0)) {
    fail("min_area_fraction must be in (0, 1)");
  }
  if (!(min_height_fraction >= 0.0 && min_height_fraction < 1.0)) {
    fail("min_height_fraction must be in [0, 1)");
  }
  if (!(max_area_fraction > min_area_fraction && max_area_fraction <= 1.0)) {
    fail("max_area_fraction must be in (min_area_fraction, 1]");
  }
  if (border_margin_px < 0) {
    fail("border_margin_px must not be negative");
  }
  if (fixed_cut_row && *fixed_cut_row < 0) {
    fail("fixed_cut_row must not be negative");
  }
  if (!(cut_fraction_without_gap >= 0.3 && cut_fraction_without_gap <= 0.7)) {
    fail("cut_fraction_without_gap must be in [0.3, 0.7] (the hips lie there)");
  }
  if (!(max_off_spot >= 0.0 && max_off_spot <= 0.5)) {
    fail("max_off_spot must be in [0, 0.5] (0 = not checked), got " + std::to_string(max_off_spot));
  }
}

std::vector<cv::Point> largestRegionOutline(const cv::Mat& mask, cv::Point offset) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE, offset);
  size_t best = contours.size();
  double best_area = -1.0;
  for (size_t i = 0; i < contours.size(); ++i) {
    const double area = cv::contourArea(contours[i]);
    if (area > best_area) {
      best_area = area;
      best = i;
    }
  }
  return best < contours.size() ? std::move(contours[best]) : std::vector<cv::Point>{};
}

void keepLargestRegionFilled(cv::Mat& mask) {
  const cv::Rect box = cv::boundingRect(mask);
  if (box.empty())
    return;
  // Filling the largest region's outer boundary also fills its holes.
  const std::vector<cv::Point> outline = largestRegionOutline(mask(box), box.tl());
  mask.setTo(0);
  cv::drawContours(mask, std::vector<std::vector<cv::Point>>{outline}, 0, 255, cv::FILLED,
                   cv::LINE_8);
}

cv::Mat cleanMask(const cv::Mat& raw, const SilhouetteOptions& options) {
  return cleanMask(raw, options, cv::Rect(cv::Point(0, 0), raw.size()));
}

cv::Mat cleanMask(const cv::Mat& raw, const SilhouetteOptions& options, const cv::Rect& region) {
  cv::Mat out = cv::Mat::zeros(raw.size(), CV_8UC1);
  const cv::Rect roi = region & cv::Rect(cv::Point(0, 0), raw.size());
  if (roi.empty()) {
    return out;
  }
  cv::Mat m = raw(roi) != 0;
  morphology(m, cv::MORPH_OPEN, options.open_px);
  morphology(m, cv::MORPH_CLOSE, options.close_px);
  m.copyTo(out(roi));
  keepLargestRegionFilled(out);
  return out;
}

std::optional<RowBand> rowBand(const cv::Mat& mask, int top_row, int bottom_row) {
  if (top_row < 0 || bottom_row >= mask.rows || top_row > bottom_row)
    return std::nullopt;
  const int rows = bottom_row - top_row + 1;
  // Only the regions that cross the whole band: a blob that ends inside it (a shadow on the
  // wall, a hand's tip) is not the limbs the band is about.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask.rowRange(top_row, bottom_row + 1) != 0,
                                                 labels, stats, centroids, 8, CV_32S);
  std::vector<uint8_t> crosses(static_cast<size_t>(n), 0);
  for (int k = 1; k < n; ++k)
    crosses[static_cast<size_t>(k)] = stats.at<int>(k, cv::CC_STAT_HEIGHT) == rows;
  RowBand band{top_row, bottom_row, 0, 0};
  for (int y = 0; y < rows; ++y) {
    const int* row = labels.ptr<int>(y);
    int first = 0;
    while (first < mask.cols && !crosses[static_cast<size_t>(row[first])])
      ++first;
    int last = mask.cols - 1;
    while (last > first && !crosses[static_cast<size_t>(row[last])])
      --last;
    if (first == mask.cols || first == 0 || last == mask.cols - 1)
      return std::nullopt;
    band.middle_x += 0.5 * (first + last);
    band.width += last - first + 1;
  }
  band.middle_x /= rows;
  band.width /= rows;
  return band;
}

std::optional<int> findLegGapTop(const cv::Mat& mask, const cv::Rect& bbox) {
  // Start a little above the feet, where two legs are two runs, and follow the background
  // run between them upwards until it closes.
  const int x0 = bbox.x;
  const int x1 = bbox.x + bbox.width;
  const int start = bbox.y + bbox.height - 1 - bbox.height / 10;
  std::vector<Run> runs = runsOfRow(mask, start, x0, x1);
  if (runs.size() < 2) {
    return std::nullopt;
  }
  const double centre = bbox.x + bbox.width / 2.0;
  // The gap nearest the middle of the box.
  int gap_begin = -1;
  int gap_end = -1;
  double best = 1e9;
  for (size_t i = 0; i + 1 < runs.size(); ++i) {
    const double mid = (runs[i].end + runs[i + 1].begin) / 2.0;
    if (std::abs(mid - centre) < best) {
      best = std::abs(mid - centre);
      gap_begin = runs[i].end;
      gap_end = runs[i + 1].begin;
    }
  }
  for (int y = start - 1; y >= bbox.y; --y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    // The background run of this row that overlaps the previous gap most: a notch in a leg's
    // edge that ends a row higher is not the gap.
    int g0 = -1;
    int g1 = -1;
    int overlap = 0;
    for (int x = gap_begin; x < gap_end; ++x) {
      if (row[x])
        continue;
      int b = x;
      while (b > x0 && !row[b - 1])
        --b;
      int e = x;
      while (e < x1 && !row[e])
        ++e;
      const int shared = std::min(e, gap_end) - x;
      if (shared > overlap) {
        overlap = shared;
        g0 = b;
        g1 = e;
      }
      x = e;
    }
    if (g0 < 0 || g0 <= x0 || g1 >= x1) {
      // Closed (or opened onto the outside, which is no gap between legs).
      return g0 < 0 ? std::optional<int>(y + 1) : std::nullopt;
    }
    gap_begin = g0;
    gap_end = g1;
  }
  return std::nullopt;
}

// A person's height and arm span are about equal (0.95–1.06 in anthropometric surveys), so a
// whole person is never much wider than tall, in any of the booth's poses.
constexpr double kMinHeightToWidth = 0.85;

// What to add to a failure when the subject's box is much wider than a person is tall;
// empty when it is not.
std::string legsMissing(const cv::Rect& box) {
  if (box.height >= kMinHeightToWidth * box.width)
    return {};
  return ", and the silhouette is " + std::to_string(100 * box.height / box.width) +
         " % as tall as wide: its legs are missing (trousers the colour of the curtain?)";
}

SilhouetteResult extractSilhouette(const cv::Mat& cleaned, const SilhouetteOptions& options,
                                   double changed_fraction) {
  SilhouetteResult result;
  Silhouette s;
  s.mask = cleaned;
  s.bbox = cv::boundingRect(s.mask);
  const cv::Moments m = cv::moments(s.mask(s.bbox), true);
  s.area = m.m00;
  const double min_area = options.min_area_fraction * static_cast<double>(cleaned.total());
  if (s.area < min_area) {
    result.failure = StepFailure{
        "segmentation", "empty booth: no subject (largest region " +
                            std::to_string(static_cast<long>(s.area)) + " px, need " +
                            std::to_string(static_cast<long>(min_area)) + " px; image ≈ plate)"};
    result.too_small = true;
    result.silhouette = std::move(s);
    return result;
  }
  // A person in the booth covers a fifth of the frame at most; most of the frame unlike the
  // plate is a changed scene (the light, a moved camera, a test pattern), not a subject.
  const double changed = std::max(changed_fraction, s.area / static_cast<double>(cleaned.total()));
  if (changed > options.max_area_fraction) {
    result.failure = StepFailure{
        "segmentation", "no subject: " + std::to_string(static_cast<int>(100.0 * changed)) +
                            " % of the image differs from the background plate (the "
                            "light or the camera changed: refresh the plates)"};
    result.silhouette = std::move(s);
    return result;
  }
  // A person standing in the booth spans a good part of the frame's height; a short region
  // (a light flicker, a caption burnt into the image) is not one, wherever it is.
  const int min_height = static_cast<int>(options.min_height_fraction * cleaned.rows);
  if (s.bbox.height < min_height) {
    result.failure = StepFailure{
        "segmentation", "no subject: the largest region unlike the background plate is " +
                            std::to_string(s.bbox.height) + " px tall, a person at least " +
                            std::to_string(min_height) + " px" + legsMissing(s.bbox)};
    result.too_small = true;
    result.silhouette = std::move(s);
    return result;
  }
  s.centroid = {s.bbox.x + m.m10 / m.m00, s.bbox.y + m.m01 / m.m00};
  const int margin = options.border_margin_px;
  std::string edge;
  if (s.bbox.x <= margin) {
    edge = "left";
  } else if (s.bbox.x + s.bbox.width >= cleaned.cols - margin) {
    edge = "right";
  } else if (s.bbox.y <= margin) {
    edge = "top";
  }
  if (!edge.empty()) {
    result.failure = StepFailure{"segmentation", "subject cut off by the frame at the " + edge +
                                                     " edge (step into the marked spot)"};
  }
  if (options.fixed_cut_row) {
    s.cut_row = *options.fixed_cut_row;
    s.cut = Silhouette::Cut::kConfig;
  } else if (const auto gap = findLegGapTop(s.mask, s.bbox)) {
    s.cut_row = *gap;
  } else if (const std::string missing = legsMissing(s.bbox); !result.failure && !missing.empty()) {
    result.failure = StepFailure{"segmentation", "no gap between the legs" + missing};
  } else if (!result.failure && s.bbox.y + s.bbox.height >= cleaned.rows - margin) {
    result.failure = StepFailure{
        "segmentation",
        "no gap between the legs, and the feet are below the frame: the cut line cannot be "
        "placed from the body's height (step onto the marked spot, or fix silhouette.cut_row)"};
  } else {
    const int lowest = s.bbox.y + s.bbox.height - 1;
    s.cut_row = lowest - static_cast<int>(
                             std::lround(options.cut_fraction_without_gap * (s.bbox.height - 1)));
    s.cut = Silhouette::Cut::kStature;
  }
  result.silhouette = std::move(s);
  return result;
}

void refineSilhouette(const BackgroundModel& model, const cv::Mat& frame_bgr,
                      const SegmentationOptions& options, cv::Mat& mask, const cv::Rect& region) {
  // The gaps are opened on a settled outline, and their new boundary is refined in turn. The
  // refinement decides each boundary pixel alone: a pixel can come off as a speck, or a pixel
  // inside the band stay a pinhole; the silhouette is one region without holes again at the
  // end.
  refineBoundary(model, frame_bgr, options, mask, RefineRows::kAll, region);
  openGaps(model, frame_bgr, options, mask, region);
  for (int pass = 0; pass < options.refine_passes; ++pass)
    refineBoundary(model, frame_bgr, options, mask, RefineRows::kAboveFeet, region);
  cv::Mat inside = region.empty() ? mask : mask(region & cv::Rect(cv::Point(0, 0), mask.size()));
  keepLargestRegionFilled(inside);
}

SilhouetteResult silhouetteOfFrame(const BackgroundModel& model, const cv::Mat& original_bgr,
                                   const SegmentationOptions& segmentation,
                                   const SilhouetteOptions& options) {
  // The light's drift, on the frame and the plate at the coarse pass's scale; the coarse
  // frame, with the drift taken out, then finds the subject's region, and only that region of
  // the frame needs it taken out.
  checkFrame(model, original_bgr);
  cv::Mat coarse = coarseFrame(original_bgr, segmentation);
  const LightDriftOptions& light = segmentation.light_drift;
  const LightDrift drift = estimateLightDrift(coarsePlate(model, segmentation), coarse, light);
  if (!drift.compensable && light.compensate) {
    SilhouetteResult changed_light;
    changed_light.light = drift;
    changed_light.failure = StepFailure{"segmentation", lightChanged(drift)};
    return changed_light;
  }
  const LightDrift taken_out = light.compensate ? drift : LightDrift{};
  coarse = compensateLightDrift(coarse, taken_out, light);
  double coarse_changed = 0;  // over the whole image, from the coarse pass
  std::vector<cv::Rect> others;
  const cv::Rect region = findSubjectRegionFromCoarse(model, coarse, original_bgr.size(),
                                                      segmentation, &coarse_changed, &others);
  const cv::Mat frame_bgr = compensateLightDrift(original_bgr, taken_out, light, region);
  cv::Mat raw;
  segment(model, frame_bgr, segmentation, raw, region);
  const double changed = std::max(coarse_changed, static_cast<double>(cv::countNonZero(raw)) /
                                                      static_cast<double>(raw.total()));
  cv::Mat cleaned = cleanMask(raw, options, region);
  refineSilhouette(model, frame_bgr, segmentation, cleaned, region);
  SilhouetteResult result = extractSilhouette(cleaned, options, changed);
  if (result.too_small) {
    // Is the subject in pieces? Look at the whole frame, not only the largest piece's region.
    segment(model, compensateLightDrift(original_bgr, taken_out, light), segmentation, raw);
    const auto pieces = splitSubject(raw, options);
    if (!pieces.empty()) {
      std::string rows;
      for (const auto& [top, bottom] : pieces)
        rows += (rows.empty() ? "" : ", ") + std::to_string(top) + "–" + std::to_string(bottom);
      result.failure->reason =
          "the subject is in " + std::to_string(pieces.size()) + " pieces (rows " + rows +
          "), none a whole person: clothing the colour of the curtain splits the silhouette "
          "(ask for clothing unlike the curtain)";
    }
  }
  if (!result.failure && !others.empty()) {
    const cv::Rect& other = others.front();
    result.failure =
        StepFailure{"pose check", "a second person is in view (columns " + std::to_string(other.x) +
                                      "–" + std::to_string(other.x + other.width - 1) +
                                      "): only the person being scanned may stand in the booth"};
  }
  result.light = drift;
  return result;
}

}  // namespace bodybooth::vision
