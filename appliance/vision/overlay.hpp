// A picture of what a view's analysis found, for a person to check at a glance: the
// silhouette outline, the cut line, the skeleton and arm chains, the corners, and each joint
// with its name.
#pragma once

#include <opencv2/core/mat.hpp>

#include "appliance/vision/joints.hpp"
#include "appliance/vision/silhouette.hpp"

namespace bodybooth::vision {

// `image`: the view's colour frame (8-bit BGR) or empty (a grey picture of the mask is used).
// Returns a new 8-bit BGR image of the same size.
cv::Mat drawOverlay(const cv::Mat& image, const Silhouette* silhouette,
                    const ViewAnalysis& analysis, const std::string& title);

}  // namespace bodybooth::vision
