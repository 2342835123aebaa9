// Skeletons by the (3,4) chamfer distance transform (thesis §5.1.2): two raster passes with
// the forward and backward halves of the 3×3 mask (3 for edge neighbours, 4 for diagonal),
// then the skeleton as the local maxima of the distance.
#pragma once

#include <opencv2/core/mat.hpp>

namespace bodybooth::vision {

// Distance to the nearest background pixel in chamfer units (3 per pixel step), CV_32S.
// Pixels outside the image count as background. `mask`: CV_8U, nonzero = object.
cv::Mat chamferDistance34(const cv::Mat& mask);

// Pixels whose distance is ≥ every 8-neighbour's and at least `min_distance` (chamfer units),
// CV_8U 255. (5.1.2's definition; not connected in general.)
cv::Mat localMaxima(const cv::Mat& distance, int min_distance);

}  // namespace bodybooth::vision
