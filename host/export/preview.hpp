// Preview pictures of a reconstructed body: the model rendered through a calibrated camera
// (flat-shaded triangles, painter's order), and its silhouette reprojected over the input
// mask with the intersection-over-union printed on it.
#pragma once

#include <opencv2/core/mat.hpp>
#include <vector>

#include "common/camera/camera.hpp"
#include "host/export/mesh.hpp"

namespace bodybooth::exporter {

// The model's silhouette in the camera (CV_8U, 255 = model).
cv::Mat modelSilhouette(const std::vector<Mesh>& meshes, const HumanoidFrame& frame,
                        const camera::Camera& cam);
// Grey-shaded render on black, BGR.
cv::Mat renderModel(const std::vector<Mesh>& meshes, const HumanoidFrame& frame,
                    const camera::Camera& cam);

// IoU of model and input silhouettes: over the whole image for a whole-body model, over the
// rows the model covers for a half body (a scan without the legs' joints: its legs lie below).
double silhouetteIoU(const cv::Mat& model, const cv::Mat& input, bool whole_body);

// The input mask in grey, the model's outline in red, the IoU written on it; BGR.
cv::Mat overlaySilhouettes(const cv::Mat& model, const cv::Mat& input, const std::string& label);

}  // namespace bodybooth::exporter
