#include "appliance/vision/overlay.hpp"

#include <opencv2/imgproc.hpp>

namespace bodybooth::vision {
namespace {
const cv::Scalar kOutline(80, 255, 80);
const cv::Scalar kSkeleton(0, 220, 255);
const cv::Scalar kChain(255, 255, 0);
const cv::Scalar kCorner(0, 0, 255);
const cv::Scalar kJoint(255, 0, 255);
const cv::Scalar kCut(0, 140, 255);
const cv::Scalar kText(255, 255, 255);
const cv::Scalar kFeature(255, 160, 0);

bool isJoint(const std::string& name) {
  for (const char* joint : {"shoulder", "elbow", "wrist", "fingertip", "head_top", "skullbase",
                            "hip", "knee", "ankle"}) {
    const std::string j(joint);
    if (name == j || name == "l_" + j || name == "r_" + j)
      return true;
  }
  return false;
}

cv::Point px(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
}
}  // namespace

cv::Mat drawOverlay(const cv::Mat& image, const Silhouette* silhouette,
                    const ViewAnalysis& analysis, const std::string& title) {
  cv::Mat out;
  if (!image.empty()) {
    out = image * 0.6;
  } else if (silhouette) {
    cv::cvtColor(silhouette->mask / 3, out, cv::COLOR_GRAY2BGR);
  } else {
    out = cv::Mat::zeros(480, 640, CV_8UC3);
  }
  const double scale = std::max(0.4, out.rows / 1200.0);
  if (!analysis.contour.empty()) {
    cv::polylines(out, analysis.contour, true, kOutline, 1, cv::LINE_8);
  }
  if (silhouette && silhouette->cut_row) {
    cv::line(out, {0, *silhouette->cut_row}, {out.cols - 1, *silhouette->cut_row}, kCut, 1);
    const char* label = silhouette->cut == Silhouette::Cut::kConfig    ? "cut line (config)"
                        : silhouette->cut == Silhouette::Cut::kStature ? "cut line (no leg gap)"
                                                                       : "cut line (leg gap)";
    cv::putText(out, label, {8, *silhouette->cut_row - 4}, cv::FONT_HERSHEY_SIMPLEX, scale, kCut,
                1);
  }
  for (const auto& leg : analysis.leg_outlines) {
    cv::polylines(out, leg, true, kChain, 1, cv::LINE_8);
  }
  if (analysis.floor_row) {
    cv::line(out, {0, *analysis.floor_row}, {out.cols - 1, *analysis.floor_row}, kCut, 1);
    cv::putText(out, "floor", {8, *analysis.floor_row - 4}, cv::FONT_HERSHEY_SIMPLEX, scale, kCut,
                1);
  }
  if (!analysis.skeleton.empty()) {
    out.setTo(kSkeleton, analysis.skeleton);
  }
  for (const auto& chain : analysis.arm_chains) {
    cv::polylines(out, chain, false, kChain, 1, cv::LINE_AA);
  }
  for (const Corner& c : analysis.corners) {
    cv::circle(out, px(c.point), 4, kCorner, 1, cv::LINE_AA);
  }
  for (const Corner& c : analysis.arm_corners) {
    cv::circle(out, px(c.point), 5, kCorner, 2, cv::LINE_AA);
  }
  // Joints get a cross and their name; feature points (armpits, shoulder tops, neck sides,
  // the skeleton's elbow corner) only a dot, so the labels stay readable.
  for (const auto& [name, p] : analysis.joints) {
    if (!isJoint(name)) {
      cv::circle(out, px(p), 3, kFeature, cv::FILLED, cv::LINE_AA);
      continue;
    }
    cv::drawMarker(out, px(p), kJoint, cv::MARKER_CROSS, 12, 2);
    // Labels of the subject's left side go to the right of the point, the others to the left.
    const bool left = name.rfind("l_", 0) == 0;
    int baseline = 0;
    const cv::Size text =
        cv::getTextSize(name, cv::FONT_HERSHEY_SIMPLEX, 0.8 * scale, 1, &baseline);
    const cv::Point at = px(p) + (left ? cv::Point(8, -8) : cv::Point(-8 - text.width, -8));
    cv::putText(out, name, at, cv::FONT_HERSHEY_SIMPLEX, 0.8 * scale, kText, 1, cv::LINE_AA);
  }
  std::string banner = title;
  cv::Scalar colour = kText;
  if (analysis.failure) {
    banner += " - FAILED at " + analysis.failure->step + ": " + analysis.failure->reason;
    colour = kCorner;
  }
  cv::putText(out, banner, {10, static_cast<int>(30 * scale) + 4}, cv::FONT_HERSHEY_SIMPLEX, scale,
              colour, 2, cv::LINE_AA);
  return out;
}

}  // namespace bodybooth::vision
