#include "host/pipeline/reconstruct_scan.hpp"

#include <chrono>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "common/scan/scan_dir.hpp"
#include "host/export/mesh.hpp"
#include "host/export/preview.hpp"
#include "host/export/vrml.hpp"

namespace bodybooth::pipeline {
namespace {

namespace fs = std::filesystem;

class StepFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

const camera::Camera& cameraFor(const std::map<std::string, camera::Camera>& cameras,
                                const std::string& name) {
  const auto it = cameras.find(name);
  if (it == cameras.end()) {
    throw StepFailure("cameras: the camera file has no \"" + name + "\" camera");
  }
  return it->second;
}

recon::ViewInput loadView(const fs::path& dir, const scan::Manifest& m, scan::ViewId id,
                          const camera::Camera& cam) {
  const std::string name(scan::viewName(id));
  const auto it = m.views.find(id);
  if (it == m.views.end())
    throw StepFailure("reading the scan: the manifest has no " + name + " view");
  const scan::View& view = it->second;
  if (view.error) {
    throw StepFailure("reading the scan: the appliance failed the " + name + " view (" +
                      view.error->step + ": " + view.error->reason + ")");
  }
  if (view.camera != cam.name) {
    throw StepFailure("reading the scan: the " + name + " view was taken by the \"" + view.camera +
                      "\" camera, expected \"" + cam.name + "\"");
  }
  if (view.size.width != cam.width || view.size.height != cam.height) {
    throw StepFailure("cameras: the " + name + " view is " + std::to_string(view.size.width) + "×" +
                      std::to_string(view.size.height) + " but the " + cam.name +
                      " camera was calibrated at " + std::to_string(cam.width) + "×" +
                      std::to_string(cam.height));
  }
  recon::ViewInput in;
  try {
    in.mask = scan::readMask(dir, id, view);
  } catch (const std::exception& e) {
    throw StepFailure(std::string("reading the scan: ") + e.what());
  }
  in.joints = view.joints;
  in.cut_row = view.cut_row;
  return in;
}

}  // namespace

ScanReport reconstructScan(const fs::path& dir,
                           const std::map<std::string, camera::Camera>& cameras,
                           const ReconstructOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  ScanReport report;
  report.dir = dir;
  auto write = [&](const std::string& file, const std::string& bytes) {
    scan::writeFileAtomic(dir / file, bytes);
    report.written.push_back(file);
  };
  auto writeImage = [&](const std::string& file, const cv::Mat& image) {
    scan::writePng(dir / file, image);
    report.written.push_back(file);
  };
  // A failed run must not leave an earlier run's model behind looking current.
  for (const char* old :
       {"model.wrl", "measurements.json", "preview_model_front.png", "preview_model_side.png",
        "preview_iou_front.png", "preview_iou_side.png"}) {
    std::error_code ignored;
    fs::remove(dir / old, ignored);
  }
  try {
    scan::Manifest manifest;
    try {
      manifest = scan::readManifest(dir);
    } catch (const std::exception& e) {
      throw StepFailure(std::string("reading the scan: ") + e.what());
    }
    const camera::Camera& front = cameraFor(cameras, "front");
    const camera::Camera& side = cameraFor(cameras, "side");
    recon::BodyInput input;
    input.front = loadView(dir, manifest, scan::ViewId::Front, front);
    input.side = loadView(dir, manifest, scan::ViewId::Side, side);
    input.arms_side = loadView(dir, manifest, scan::ViewId::ArmsSide, front);
    const bool has_colour = !manifest.views.at(scan::ViewId::Front).colour.empty() &&
                            !manifest.views.at(scan::ViewId::Side).colour.empty();
    report.notes.push_back(has_colour
                               ? "untextured: texture mapping (thesis §6.5) is not implemented yet"
                               : "untextured: the scan carries no colour images (privacy setting)");

    recon::Body body;
    try {
      body = recon::reconstructBody(input, front, side, options.recon);
    } catch (const recon::ReconError& e) {
      throw StepFailure(e.what());
    }
    const exporter::HumanoidFrame frame = exporter::humanoidFrame(body);
    std::vector<exporter::Mesh> meshes;
    try {
      meshes = exporter::buildMeshes(body, frame);
    } catch (const recon::ReconError& e) {
      throw StepFailure(e.what());
    }
    write("model.wrl", exporter::writeVrml(body, meshes, frame, {manifest.scan_id, report.notes}));
    try {
      report.measurements = recon::measure(body);
    } catch (const recon::ReconError& e) {
      throw StepFailure(e.what());
    }
    write("measurements.json",
          recon::measurementsJson(report.measurements, manifest.scan_id, report.notes));
    const cv::Mat front_model = exporter::modelSilhouette(meshes, frame, front);
    const cv::Mat side_model = exporter::modelSilhouette(meshes, frame, side);
    report.iou_front = exporter::silhouetteIoU(front_model, input.front.mask);
    report.iou_side = exporter::silhouetteIoU(side_model, input.side.mask);
    if (options.previews) {
      char label[64];
      writeImage("preview_model_front.png", exporter::renderModel(meshes, frame, front));
      writeImage("preview_model_side.png", exporter::renderModel(meshes, frame, side));
      std::snprintf(label, sizeof label, "front: IoU %.3f", report.iou_front);
      writeImage("preview_iou_front.png",
                 exporter::overlaySilhouettes(front_model, input.front.mask, label));
      std::snprintf(label, sizeof label, "side: IoU %.3f", report.iou_side);
      writeImage("preview_iou_side.png",
                 exporter::overlaySilhouettes(side_model, input.side.mask, label));
    }
    report.ok = true;
  } catch (const std::exception& e) {
    report.ok = false;
    report.error = e.what();
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace bodybooth::pipeline
