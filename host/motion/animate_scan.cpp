#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/camera/camera.hpp"
#include "common/scan/scan_dir.hpp"
#include "host/export/preview.hpp"
#include "host/motion/animate.hpp"
#include "host/motion/frame_source.hpp"
#include "host/pipeline/reconstruct_scan.hpp"

namespace bodybooth::motion {

namespace fs = std::filesystem;

AnimateResult animateScan(const AnimateRequest& req) {
  std::map<std::string, camera::Camera> cameras;
  recon::Body body;
  try {
    cameras = camera::readCameras(req.cameras);
    body = pipeline::bodyOfScan(req.scan_dir, cameras, {});
  } catch (const std::exception& e) {
    throw AnimateError(req.scan_dir.string() + ": " + e.what());
  }
  const std::vector<AngleFrame> angles = readAngles(req.angles);
  const exporter::HumanoidFrame frame = exporter::humanoidFrame(body);
  const std::vector<exporter::Mesh> meshes = exporter::buildMeshes(body, frame);
  fs::create_directories(req.out_dir);
  // The textures beside the animation, named relative to it: the output directory can be
  // moved, copied or served over HTTP whole.
  std::map<std::string, std::string> textures;
  std::vector<exporter::SegmentTexture> images;
  for (const auto& m : meshes) {
    const std::string name = "texture_" + m.segment + ".png";
    const fs::path t = req.scan_dir / name;
    if (!fs::exists(t))
      continue;
    std::error_code ec;
    fs::copy_file(t, req.out_dir / name, fs::copy_options::overwrite_existing, ec);
    if (ec)
      throw AnimateError((req.out_dir / name).string() +
                         ": cannot copy the texture there: " + ec.message());
    textures[m.segment] = name;
    images.push_back({m.segment, cv::imread(t.string(), cv::IMREAD_COLOR)});
    if (images.back().image.empty())
      throw AnimateError(t.string() + ": cannot read the texture");
  }
  // The skinned body is textured only when every patch has its texture.
  if (images.size() != meshes.size())
    images.clear();
  scan::writeFileAtomic(req.out_dir / "animation.wrl",
                        writeAnimatedVrml(body, meshes, frame, angles, req.fps, textures,
                                          req.scan_dir.filename().string()));
  const exporter::GltfAnimation animation = gltfAnimation(angles, req.fps);
  scan::writeFileAtomic(
      req.out_dir / "animation.glb",
      exporter::writeGlb(exporter::buildSkinnedMesh(body, meshes, frame, images),
                         {req.scan_dir.filename().string(), "", &animation, &frame}));
  AnimateResult result{angles.size(), 0};
  if (req.video.empty())
    return result;

  // The posed model over each frame: the front camera scaled to the frames' size.
  try {
    FrameSource source(req.video);
    cv::Mat image;
    std::string name;
    fs::create_directories(req.out_dir / "posed");
    const std::vector<AngleFrame> held = holdLostAngles(angles);
    for (size_t i = 0; source.next(image, name); ++i) {
      if (i >= angles.size())
        break;
      camera::Camera cam = cameras.at("front");
      const double s = static_cast<double>(image.cols) / cam.width;
      cam.k(0, 0) *= s;
      cam.k(1, 1) *= s;
      cam.k(0, 2) = s * (cam.k(0, 2) + 0.5) - 0.5;
      cam.k(1, 2) = s * (cam.k(1, 2) + 0.5) - 0.5;
      cam.width = image.cols;
      cam.height = image.rows;
      const auto posed = poseMeshes(meshes, body, frame, jointRotations(held[i]));
      const cv::Mat silhouette = exporter::modelSilhouette(posed, frame, cam);
      std::vector<std::vector<cv::Point>> outline;
      cv::findContours(silhouette, outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
      cv::drawContours(image, outline, -1, cv::Scalar(0, 0, 255), 1);
      cv::putText(image, angles[i].frame, {8, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  cv::Scalar(255, 255, 255), 1);
      scan::writePng(req.out_dir / "posed" / (name + ".png"), image);
      ++result.overlays;
    }
  } catch (const FrameSourceError& e) {
    throw AnimateError(e.what());
  }
  return result;
}

}  // namespace bodybooth::motion
