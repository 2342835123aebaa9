// Texture mapping (thesis §6.5) for every surface patch: each texel of a patch's flattened
// grid is projected into two calibrated views and sampled there, giving two texture images
// that match texel for texel; they are fused where the surface turns from one camera to the
// other with multi-band blending (Burt and Adelson's spline, OpenCV's MultiBandBlender).
//
// Torso and head take the front and side T-pose views. The arms take the front view and the
// arms-side view: there the arms have turned 90° about their own axes (palms forward), so a
// point of the T-pose arm is first moved the way the arm turned — rotated about the
// shoulder–fingertip axis and shifted to the arms-side fingertip — and then projected.
// Each texel comes from the candidate that sees it most squarely (largest cosine between
// the surface normal and the direction to the camera), among the views and the mirror
// images of TextureInput; texels no candidate has inside its silhouette are inpainted.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "common/camera/camera.hpp"
#include "host/export/mesh.hpp"

namespace bodybooth::exporter {

struct TextureView {
  cv::Mat colour;  // 8-bit BGR
  cv::Mat mask;    // CV_8U, 255 = subject; samples are taken only inside it
  const camera::Camera* camera = nullptr;
};

struct TextureInput {
  TextureView front, side, arms_side;
  // Per arm ("l", "r"): where a T-pose arm point (world) is in the arms-side view (world).
  std::map<std::string, Eigen::Affine3d> arms_side_pose;
  // What neither camera sees is taken from its mirror image, the body being close to
  // symmetric: left from right across the sagittal plane (torso, head), an arm's back from
  // its front across the mid-plane, its top from its bottom across the arm's horizontal
  // plane (per arm). World → world reflections.
  Eigen::Affine3d sagittal_mirror = Eigen::Affine3d::Identity();
  Eigen::Affine3d coronal_mirror = Eigen::Affine3d::Identity();
  std::map<std::string, Eigen::Affine3d> arm_mirror;
};

struct TextureOptions {
  // Texel size on the body, mm; 0 = the front camera's pixel footprint at the body (what
  // the cameras resolve: about 3.3 mm at 3.3 m). Each patch's texture is its circumference
  // by its length in texels, at most max_px either way.
  double texel_mm = 0;
  int max_px = 1024;
  int bands = 5;       // multi-band blending levels, 1 … 8
  void check() const;  // throws std::invalid_argument naming the field
};

struct SegmentTexture {
  std::string segment;
  cv::Mat image;  // 8-bit BGR; row 0 is the patch's first ring (v = 1)
};

std::vector<SegmentTexture> textureMeshes(const std::vector<Mesh>& meshes,
                                          const HumanoidFrame& frame, const TextureInput& input,
                                          const TextureOptions& options);

}  // namespace bodybooth::exporter
