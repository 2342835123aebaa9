// Finding the cube's marks in a calibration image and identifying each against the cube's
// known geometry (thesis §6.1.1).
//
// Detection: the cube is the largest bright, colourless region that does not touch the image
// border (the floor does); the marks are the dark blobs inside it, located to sub-pixel by
// their darkness-weighted centroid. Identification: the two faces a camera sees lie side by
// side; within a face the marks form rows (top to bottom) of columns (left to right). Both
// ways of assigning the two faces are tried, and the one a projective camera explains best
// wins; when both explain the marks about equally well the identification is ambiguous.
#pragma once

#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "host/calib/cube.hpp"

namespace bodybooth::calib {

struct MarkOptions {
  int white_min = 140;          // cube pixels: every channel at least this (8-bit)
  int neutral_spread_max = 60;  // cube pixels: max − min channel at most this
  double dark_fraction = 0.6;   // mark pixels: darker than this fraction of the cube's white
  int min_area_px = 10;         // smaller dark blobs are noise
};

struct DetectedMark {
  cv::Point2d centre;  // px
  double area = 0.0;   // px²
};

// Throws CalibrationError naming `image_name` when no cube is found.
std::vector<DetectedMark> detectMarks(const cv::Mat& bgr, const MarkOptions& options,
                                      const std::string& image_name);

struct IdentifiedMark {
  const CubeMark* mark = nullptr;
  cv::Point2d pixel;
};

// Assigns each detected mark to the cube mark it shows in `camera`'s image. Throws
// CalibrationError naming the image and the marks when the count is wrong, the faces cannot
// be told apart or the assignment is ambiguous.
std::vector<IdentifiedMark> identifyMarks(const std::vector<DetectedMark>& detected,
                                          const Cube& cube, const std::string& camera,
                                          const std::string& image_name);

// The direct linear transform: the 3×4 projection matrix that best maps the world points to
// the pixels (normalised, SVD), and its RMS reprojection error (px).
struct DltResult {
  cv::Matx34d p;
  double rms_px = 0.0;
};
DltResult directLinearTransform(const std::vector<cv::Point3d>& world,
                                const std::vector<cv::Point2d>& pixels);

}  // namespace bodybooth::calib
