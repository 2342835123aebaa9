// From a raw subject mask to the silhouette (thesis §4.3, §3.2.1): opening and closing, the
// largest connected component, hole filling, and the cut line below which the body is not
// modelled — placed for each person where the gap between the legs starts, unless the
// configuration fixes it.
#pragma once

#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "appliance/vision/segmentation.hpp"

namespace bodybooth::vision {

struct SilhouetteOptions {
  int open_px = 3;                  // square structuring element of the opening (px, odd; 1 = off)
  int close_px = 3;                 // square structuring element of the closing (px, odd; 1 = off)
  double min_area_fraction = 0.01;  // smallest subject, as a fraction of the image area
  double max_area_fraction = 0.5;   // more than this unlike the plate: the scene changed
  double min_height_fraction = 0.25;  // a subject spans at least this of the image height
  int border_margin_px = 1;           // a subject this close to the left/right/top edge is cut off
  std::optional<int> fixed_cut_row;   // cut line fixed by config (px); unset = find the leg gap
  // No leg gap (legs together, a skirt or a dress): the cut line this fraction of the
  // subject's height above its lowest row. Surveys put the crotch at 0.45–0.49 of stature, so
  // the torso still ends above the legs for nearly everyone.
  double cut_fraction_without_gap = 0.52;
  // The booth's cameras are aimed at its marked spot, so a person standing on it has their
  // legs about the image's middle column. Legs further from it than this fraction of the
  // silhouette's height (0.1: 17 cm for 1.7 m) fail the view as a pose check; 0 = not
  // checked.
  double max_off_spot = 0.1;
  void check() const;
};

struct Silhouette {
  cv::Mat mask;     // CV_8U, 255 = subject, the whole image
  cv::Rect bbox;    // bounding box of the subject (px)
  double area = 0;  // px²
  cv::Point2d centroid;
  enum class Cut {
    kLegGap,   // the top of the gap between the legs
    kConfig,   // fixed by the configuration
    kStature,  // no leg gap: at cut_fraction_without_gap of the subject's height
  };
  std::optional<int> cut_row;  // first row not modelled; unset only for a failed silhouette
  Cut cut = Cut::kLegGap;
};

// The outcome of a vision step: a value, or the step and reason it failed.
struct StepFailure {
  std::string step;
  std::string reason;
};

// The silhouette of a mask already cleaned by cleanMask() (and refined): its box, area,
// centroid and cut line. Fails with "empty booth" when the subject is too small, "cut off"
// when it touches the frame, and, when it has no leg gap, if it is much wider than tall (the
// legs are missing) or its feet are below the frame (no height to place the cut line from).
// The mask is shared, not copied.
struct SilhouetteResult {
  std::optional<Silhouette> silhouette;
  std::optional<StepFailure> failure;
  bool too_small = false;  // failed as too small or too short for a person
  LightDrift light;        // silhouetteOfFrame: the light's drift since the plate
};
// `changed_fraction`: how much of the image differed from the plate before the clean-up
// (more than max_area_fraction is no subject; 0 = unknown, the largest region decides).
SilhouetteResult extractSilhouette(const cv::Mat& cleaned, const SilhouetteOptions& options,
                                   double changed_fraction = 0.0);

// Morphological clean-up, largest component and hole filling only (no checks).
cv::Mat cleanMask(const cv::Mat& raw, const SilhouetteOptions& options);
// The same looking only inside `region` (e.g. findSubjectRegion's); 0 outside it.
cv::Mat cleanMask(const cv::Mat& raw, const SilhouetteOptions& options, const cv::Rect& region);

// The boundary of a cleaned mask refined against the frame, as the pipeline does it: a
// refinement pass, the gaps between fingers opened, then SegmentationOptions::refine_passes
// more passes above the feet; then the mask is one region without holes again. `region`, when
// not empty, is where the mask can be nonzero (findSubjectRegion's).
void refineSilhouette(const BackgroundModel& model, const cv::Mat& frame_bgr,
                      const SegmentationOptions& options, cv::Mat& mask,
                      const cv::Rect& region = {});

// The whole way from a frame to its silhouette, as the pipeline runs it: the light's drift
// since the plate measured on the booth and taken out of the frame (a drift beyond
// SegmentationOptions::light_drift fails as a changed light, with no silhouette), the
// subject's region (findSubjectRegion), segmentation and clean-up inside it,
// refineSilhouette, then extractSilhouette. A subject too small for a person that lies in pieces
// across the frame is reported as split (clothing the colour of the curtain); a second region
// of a person's size fails the view as a pose check (a second person in view), with the
// subject's silhouette kept.
SilhouetteResult silhouetteOfFrame(const BackgroundModel& model, const cv::Mat& frame_bgr,
                                   const SegmentationOptions& segmentation,
                                   const SilhouetteOptions& options);

// The outer boundary (polygon vertices) of the largest region of `mask` (CV_8U, nonzero =
// region), shifted by `offset`; empty when there is none. Its filled polygon is the region
// with its holes filled.
std::vector<cv::Point> largestRegionOutline(const cv::Mat& mask, cv::Point offset = {});

// `mask` (CV_8U) reduced to its largest region with the holes filled (255); unchanged when
// it has none.
void keepLargestRegionFilled(cv::Mat& mask);

// The row where the gap between the legs closes (the crotch), scanning up from the lowest
// rows of the silhouette; nullopt when the legs show no gap (extractSilhouette then cuts at
// SilhouetteOptions::cut_fraction_without_gap).
std::optional<int> findLegGapTop(const cv::Mat& mask, const cv::Rect& bbox);

// A band of rows across a silhouette and what it spans there: the mean middle and the mean
// width of the extent from each row's first to its last subject pixel (px, pixel centres).
struct RowBand {
  int top_row = 0, bottom_row = 0;  // inclusive
  double middle_x = 0;
  double width = 0;
};

// The extent across rows top_row…bottom_row of the regions of `mask` (CV_8U, nonzero =
// subject) that cross all of them (within the band, 8-connected): the legs, not a blob that
// ends inside the band. nullopt when there is none, when one touches the image's left or
// right column (the band is cut off), or when the rows are not inside the image.
std::optional<RowBand> rowBand(const cv::Mat& mask, int top_row, int bottom_row);

}  // namespace bodybooth::vision
