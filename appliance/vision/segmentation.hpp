// Background subtraction (thesis §4.1–4.2, after Horprasert et al.): per pixel the brightness
// distortion α and the chromaticity distortion CD of the frame colour F against the expected
// (background) colour E, thresholded into a subject mask.
//
//   α  = F·E / E·E            CD = ‖F − α E‖
//
// With one background plate the thresholds are absolute (CD in 8-bit digital numbers, DN).
// With several background frames the model is statistical: per pixel the mean μ and the
// per-channel spread σ weight the distortions, and CD is normalised by its own spread b_i
// over the training frames (Horprasert's normalised CD), so the chroma threshold is then in
// units of b_i.
//
// Booth shadows: a shadow on the curtain or the floor is lit by light that the blue curtain
// reflects, so its colour moves towards the booth colour. For darker pixels the component of
// the colour shift along the booth colour (orthogonal to E) is not counted as chromaticity
// distortion. The booth colour is the median plate colour; nothing here knows the subject.
//
// Threading: BackgroundModel is immutable after construction; segment() may be called from
// several threads at once with their own output.
#pragma once

#include <opencv2/core/mat.hpp>
#include <vector>

#include "appliance/vision/light_drift.hpp"

namespace bodybooth::vision {

struct SegmentationOptions {
  int prefilter_px = 3;           // odd box-filter size applied to frame and plate (px; 1 = none)
  float alpha_low = 0.5f;         // α below: subject (darker than any booth shadow)
  float alpha_high = 1.5f;        // α above: subject (brighter than any highlight)
  float chroma_threshold = 8.0f;  // CD above: subject (DN with a plate; b_i units when statistical)
  bool booth_shadow = true;       // discount shifts towards the booth colour in darker pixels
  float coverage = 0.5f;          // boundary pixels: subject iff their coverage ≥ this (0–1)
  int refine_radius_px = 2;       // boundary band half-width for the coverage refinement (px)
  // A boundary pixel F mixes the plate E and the subject as it is at its edge, which is not
  // quite the colour S found refine_radius_px inside: where the surface turns away, a limb
  // lit from above is brighter along its top and darker along its underside. The mix is
  // F = a S + b E with coverage c = 1 − b, and the subject's shade there, a / c, is free at a
  // cost: shading it by shade_allowance DN costs as much as 1 DN of colour that the mix
  // leaves unexplained. 0 = the plain linear mix F = c S + (1 − c) E, which is what frames
  // with subsampled colour need (4:2:0 JPEG, video): their colour smears across the edge and
  // only their brightness is sharp, so a brighter or darker edge is not the subject's shade.
  float shade_allowance = 2.0f;  // DN of shading per DN of residual (0–100; 0 = linear mix)
  // After the gaps are opened (openGaps), the refinement runs this many more passes above the
  // feet: the gaps' new boundary is decided in turn, and each pass moves the boundary at most
  // 1 px outwards. A second pass also takes the shaded side of grey trousers back from the
  // grey floor, but as much again of the floor beside their lit side.
  int refine_passes = 1;
  // openGaps: a silhouette pixel is background when it is less than half as far from the
  // plate as its most distinct 8-neighbour, less than gap_coverage of it by the linear mix,
  // and that neighbour differs from the plate by at least gap_contrast (DN). 0.3, not
  // coverage: the most distinct of eight neighbours is brighter than the subject colour a
  // boundary pixel mixes, so its coverage reads low.
  float gap_coverage = 0.3f;   // 0–1; 0 = off
  float gap_contrast = 40.0f;  // DN
  // Where the feet meet the floor, the floor's shadow is darker than alpha_low allows. In the
  // lowest contact_shadow_height of the subject's height, the refinement calls a boundary
  // pixel floor when a darkened plate explains it better than the linear mix does, by more
  // than contact_shadow_margin. 0.08: the ankle is at about 0.04 of stature, and a shoe's
  // upper and the shadow beside the heel reach about twice that. 0 = off.
  float contact_shadow_height = 0.08f;  // fraction of the subject's height (0–0.5)
  float contact_shadow_margin = 8.0f;   // DN, as chroma_threshold in the plate form
  // The light's drift since the plate, measured on the booth and taken out of each frame
  // (silhouetteOfFrame); beyond what it can take out, the plate must be taken again.
  LightDriftOptions light_drift;
  int coarse_step_px = 4;     // findSubjectRegion: the coarse pass samples every step-th px
  int region_margin_px = 24;  // findSubjectRegion: margin around the coarse subject (px)
  // Throws std::invalid_argument naming the first bad field.
  void check() const;
};

// The expected background. Built once per plate refresh; read-only afterwards.
class BackgroundModel {
 public:
  // One background plate, 8-bit BGR.
  static BackgroundModel fromPlate(const cv::Mat& plate_bgr, const SegmentationOptions& options);
  // Several frames of the empty booth (≥ 2, same size, 8-bit BGR): the statistical model.
  static BackgroundModel fromFrames(const std::vector<cv::Mat>& frames,
                                    const SegmentationOptions& options);

  cv::Size size() const { return raw_.size(); }
  bool statistical() const { return !stat_.empty(); }
  const cv::Mat& raw() const { return raw_; }              // mean colour, 8-bit BGR, unfiltered
  const cv::Mat& filtered() const { return filtered_; }    // the same, pre-filtered
  const cv::Vec3f& boothColour() const { return booth_; }  // unit vector, BGR
  // Plate model only (else empty): raw() averaged over coarse_step_px² blocks.
  const cv::Mat& coarse() const { return coarse_; }
  // Statistical model only (else empty): per pixel μ_c (3), 1/σ_c (3), 1/b_i and a pad,
  // interleaved as CV_32FC(8).
  const cv::Mat& statistics() const { return stat_; }

 private:
  cv::Mat raw_;
  cv::Mat filtered_;
  cv::Mat coarse_;
  cv::Mat stat_;
  cv::Vec3f booth_{1.f, 0.f, 0.f};
};

// The distortions of one pixel (for tests and diagnostics), in the plate form.
struct Distortion {
  float alpha = 1.f;
  float cd = 0.f;        // raw chromaticity distortion
  float cd_booth = 0.f;  // after the booth-shadow discount
};
Distortion distortion(const cv::Vec3b& observed, const cv::Vec3b& expected,
                      const cv::Vec3f& booth_unit);

// Throws std::invalid_argument, saying what it is, unless `frame_bgr` is an 8-bit BGR image
// of the model's size.
void checkFrame(const BackgroundModel& model, const cv::Mat& frame_bgr);

// Classifies every pixel of `frame_bgr` (same size as the model) into `mask` (CV_8U, 255 =
// subject). Only the thresholded distortions; no morphology. `mask` is (re)allocated.
void segment(const BackgroundModel& model, const cv::Mat& frame_bgr,
             const SegmentationOptions& options, cv::Mat& mask);
// The same inside `region` only; the mask is 0 outside it.
void segment(const BackgroundModel& model, const cv::Mat& frame_bgr,
             const SegmentationOptions& options, cv::Mat& mask, const cv::Rect& region);

// Where the subject is, so that the full-resolution work stays there: a pass over the frame
// resampled at 1 / coarse_step_px, the largest region it finds (after a closing), scaled
// back and widened by region_margin_px. Empty when nothing differs from the plate; the whole
// frame for a statistical model. `changed_fraction`, when given, receives the fraction of
// the coarse image that differs from the plate.
cv::Rect findSubjectRegion(const BackgroundModel& model, const cv::Mat& frame_bgr,
                           const SegmentationOptions& options, double* changed_fraction = nullptr);
// The frame at the coarse pass's scale, as findSubjectRegion takes it: the mean of each
// coarse_step_px² block (of the same size as the plate model's coarse()).
cv::Mat coarseFrame(const cv::Mat& frame_bgr, const SegmentationOptions& options);
// findSubjectRegion from the coarse frame already made (plate model only), for a frame of
// `frame_size`. `other_people`, when given, receives the boxes (with the margin) of the other
// regions of a person's size (at least half the subject's height and a quarter of its area)
// that are mostly far from the booth's colour (not a shadow on the curtain).
cv::Rect findSubjectRegionFromCoarse(const BackgroundModel& model, const cv::Mat& coarse_bgr,
                                     cv::Size frame_size, const SegmentationOptions& options,
                                     double* changed_fraction = nullptr,
                                     std::vector<cv::Rect>* other_people = nullptr);

// The plate kernel segment() runs on this CPU: "avx512", "avx2" or "portable" (for logs).
const char* plateKernelName();

// Moves the boundary of a cleaned mask to where the unfiltered frame is at least
// `options.coverage` subject, by the mixing model of shade_allowance with S the colour of the
// nearest interior pixel. Works only in a band around the boundary: one pass
// moves it at most 1 px outwards. At the feet, a pixel that is the plate darkened (F ≈ αE,
// α < 1) rather than a mix is floor shadow (contact_shadow_height). A further pass there
// would take the shadow beside a heel for a dark shoe one pixel further each time, so with
// kAboveFeet the rows of the feet are left as they are.
// `region`, when not empty, is where the mask can be nonzero (findSubjectRegion's): the
// work stays inside it.
enum class RefineRows { kAll, kAboveFeet };
void refineBoundary(const BackgroundModel& model, const cv::Mat& frame_bgr,
                    const SegmentationOptions& options, cv::Mat& mask,
                    RefineRows rows = RefineRows::kAll, const cv::Rect& region = {});

// Takes out of a cleaned mask the pixels that are mostly background between two parts of the
// subject: the gaps between spread fingers, one or two pixels wide, that the prefilter and
// the closing bridged (SegmentationOptions::gap_coverage, gap_contrast). It works from the
// boundary inwards, testing a pixel once its neighbour towards the background is out, so a
// gap opens only where it reaches the background: the outside, or a pinhole that the
// refinement left (the caller fills holes afterwards).
void openGaps(const BackgroundModel& model, const cv::Mat& frame_bgr,
              const SegmentationOptions& options, cv::Mat& mask, const cv::Rect& region = {});

}  // namespace bodybooth::vision
