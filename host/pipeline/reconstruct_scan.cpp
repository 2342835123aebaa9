#include "host/pipeline/reconstruct_scan.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <cstdio>
#include <future>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/image/image_file.hpp"
#include "common/scan/scan_dir.hpp"
#include "host/export/gltf.hpp"
#include "host/export/mesh.hpp"
#include "host/export/preview.hpp"
#include "host/export/vrml.hpp"
#include "host/export/x3d.hpp"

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

// The view's colour image, or an empty Mat when the scan withholds it.
cv::Mat loadColour(const fs::path& dir, const scan::Manifest& m, scan::ViewId id,
                   const recon::ViewInput& view) {
  const std::string& file = m.views.at(id).colour;
  if (file.empty())
    return {};
  cv::Mat colour;
  try {
    colour = image::readImage(dir / file);
  } catch (const image::ImageFileError& e) {
    throw StepFailure(std::string("reading the scan: ") + e.what());
  }
  if (colour.size() != view.mask.size()) {
    throw StepFailure("reading the scan: " + file + " is not the size of its mask");
  }
  return colour;
}

// Where the T-pose arm is in the arms-side view: turned 90° about the shoulder–fingertip
// axis (palms down → palms forward) and moved to the arms-side fingertip on the mid-plane.
Eigen::Affine3d armsSidePose(const recon::Body& body, const camera::Camera& front,
                             const recon::ViewInput& arms_side, const std::string& side) {
  const Eigen::Vector3d shoulder = body.joints.at(side + "_shoulder");
  const Eigen::Vector3d tip = body.joints.at(side + "_fingertip");
  const auto it = arms_side.joints.find(side + "_fingertip");
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  if (it != arms_side.joints.end()) {
    const camera::Camera::Ray r = front.ray(it->second);
    if (const auto hit = geom::intersectLinePlane(body.mid_plane, r.origin, r.at(1.0)))
      shift = hit->point - tip;
  }
  const Eigen::AngleAxisd turn(-std::numbers::pi / 2, body.frame.col(0));
  return Eigen::Translation3d(shift + shoulder) * turn * Eigen::Translation3d(-shoulder);
}

// Reflection across the arm's horizontal plane: the plane through the shoulder–fingertip
// axis that contains the mid-plane's normal.
Eigen::Affine3d armMirror(const recon::Body& body, const std::string& side) {
  const Eigen::Vector3d s = body.joints.at(side + "_shoulder");
  const Eigen::Vector3d d = (body.joints.at(side + "_fingertip") - s).normalized();
  const Eigen::Vector3d n = d.cross(body.mid_plane.n).normalized();
  Eigen::Affine3d m = Eigen::Affine3d::Identity();
  m.linear() = Eigen::Matrix3d::Identity() - 2 * n * n.transpose();
  m.translation() = 2 * n.dot(s) * n;
  return m;
}

// Who made the scan and with what, against what the host knows.
std::vector<std::string> provenanceFlags(const scan::Manifest& m, const ReconstructOptions& o) {
  std::vector<std::string> flags;
  if (!o.booth_id.empty() && m.appliance_id != o.booth_id) {
    flags.push_back(m.appliance_id.empty()
                        ? "provenance: the scan does not name the booth that made it (booth " +
                              o.booth_id + " delivered it)"
                        : "provenance: the scan says booth \"" + m.appliance_id +
                              "\" made it, but booth \"" + o.booth_id + "\" delivered it");
  }
  if (!o.calibration_id.empty() && m.calibration_id != o.calibration_id) {
    flags.push_back(
        m.calibration_id.empty()
            ? "provenance: the scan does not name the calibration its booth was set up with "
              "(the host's is " +
                  o.calibration_id + ")"
            : "provenance: the scan was made with calibration " + m.calibration_id +
                  " but the host's cameras are " + o.calibration_id +
                  ": the model may be distorted (calibrate again, or set the booth's "
                  "calibration_id)");
  }
  return flags;
}

// The manifest, the three views the reconstruction reads, and their cameras.
struct LoadedScan {
  scan::Manifest manifest;
  const camera::Camera& front;
  const camera::Camera& side;
  recon::BodyInput input;
};
LoadedScan loadScan(const fs::path& dir, const std::map<std::string, camera::Camera>& cameras) {
  scan::Manifest manifest;
  try {
    manifest = scan::readManifest(dir);
  } catch (const std::exception& e) {
    throw StepFailure(std::string("reading the scan: ") + e.what());
  }
  LoadedScan out{std::move(manifest), cameraFor(cameras, "front"), cameraFor(cameras, "side"), {}};
  out.input.front = loadView(dir, out.manifest, scan::ViewId::Front, out.front);
  out.input.side = loadView(dir, out.manifest, scan::ViewId::Side, out.side);
  out.input.arms_side = loadView(dir, out.manifest, scan::ViewId::ArmsSide, out.front);
  return out;
}

}  // namespace

recon::Body bodyOfScan(const fs::path& dir, const std::map<std::string, camera::Camera>& cameras,
                       const recon::ReconOptions& options) {
  const LoadedScan scan = loadScan(dir, cameras);
  try {
    return recon::reconstructBody(scan.input, scan.front, scan.side, options);
  } catch (const recon::ReconError& e) {
    throw StepFailure(e.what());
  }
}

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
       {"model.wrl", "model.glb", "model.x3d", "measurements.json", "preview_model_front.png",
        "preview_model_side.png", "preview_iou_front.png", "preview_iou_side.png"}) {
    std::error_code ignored;
    fs::remove(dir / old, ignored);
  }
  std::error_code listing;
  for (const auto& entry : fs::directory_iterator(dir, listing)) {
    const std::string name = entry.path().filename().string();
    if ((name.starts_with("texture_") && name.ends_with(".png")) || name.ends_with(".tmp")) {
      std::error_code ignored;
      fs::remove(entry.path(), ignored);
    }
  }
  try {
    const LoadedScan loaded = loadScan(dir, cameras);
    const scan::Manifest& manifest = loaded.manifest;
    const camera::Camera& front = loaded.front;
    const camera::Camera& side = loaded.side;
    const recon::BodyInput& input = loaded.input;
    report.flags = provenanceFlags(manifest, options);
    report.notes.insert(report.notes.end(), report.flags.begin(), report.flags.end());
    exporter::TextureInput texture_in;
    if (options.textured) {
      texture_in.front = {loadColour(dir, manifest, scan::ViewId::Front, input.front),
                          input.front.mask, &front};
      texture_in.side = {loadColour(dir, manifest, scan::ViewId::Side, input.side), input.side.mask,
                         &side};
      texture_in.arms_side = {loadColour(dir, manifest, scan::ViewId::ArmsSide, input.arms_side),
                              input.arms_side.mask, &front};
    }
    const bool textured = !texture_in.front.colour.empty() && !texture_in.side.colour.empty() &&
                          !texture_in.arms_side.colour.empty();
    if (!options.textured) {
      report.notes.push_back("untextured: texture mapping was switched off");
    } else if (!textured) {
      report.notes.push_back("untextured: the scan carries no colour images (privacy setting)");
    } else {
      report.notes.push_back(
          "textured: front and side views (torso, head, legs) and front and arms-side views (arms, "
          "hands), fused by multi-band blending");
    }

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
    exporter::VrmlInfo info{manifest.scan_id, report.notes, {}};
    std::vector<exporter::SegmentTexture> textures;
    if (textured) {
      for (const std::string arm : {"l", "r"}) {
        texture_in.arms_side_pose[arm] = armsSidePose(body, front, input.arms_side, arm);
        texture_in.arm_mirror[arm] = armMirror(body, arm);
      }
      // Reflections in the humanoid frame: x → −x (sagittal), z → 2 z₀ − z (the mid-plane).
      const double z0 = frame.toHumanoid(body.mid_plane.d * body.mid_plane.n).z();
      Eigen::Affine3d sagittal = Eigen::Affine3d::Identity(), coronal = sagittal;
      sagittal.linear() = Eigen::Vector3d(-1, 1, 1).asDiagonal();
      coronal.linear() = Eigen::Vector3d(1, 1, -1).asDiagonal();
      coronal.translation() = Eigen::Vector3d(0, 0, 2 * z0);
      const Eigen::Affine3d to_h =
          Eigen::Affine3d(frame.r.transpose()) * Eigen::Translation3d(-frame.origin);
      texture_in.sagittal_mirror = to_h.inverse() * sagittal * to_h;
      texture_in.coronal_mirror = to_h.inverse() * coronal * to_h;
      textures = exporter::textureMeshes(meshes, frame, texture_in, options.texture);
    }
    try {
      report.measurements = recon::measure(body);
    } catch (const recon::ReconError& e) {
      throw StepFailure(e.what());
    }
    const std::string measurements =
        recon::measurementsJson(report.measurements, manifest.scan_id, report.notes);
    // The skinned body's two files are made on threads of their own while this one writes
    // the textures, the VRML and the measurements: the booth's wait for its model is the
    // longest of them, not their sum, on a host with cores to spare.
    const exporter::SkinnedMesh skinned = exporter::buildSkinnedMesh(body, meshes, frame, textures);
    auto glb = std::async(
        std::launch::async,
        [&, glb_info = exporter::GltfInfo{
                manifest.scan_id, "{\"measurements\": " + measurements + "}", nullptr, &frame}] {
          return exporter::writeGlb(skinned, glb_info);
        });
    auto x3d = std::async(std::launch::async,
                          [&, x3d_info = exporter::X3dInfo{manifest.scan_id, report.notes}] {
                            return exporter::writeX3d(skinned, x3d_info);
                          });
    for (const auto& t : textures) {
      const std::string file = "texture_" + t.segment + ".png";
      writeImage(file, t.image);
      info.textures[t.segment] = file;
    }
    write("model.wrl", exporter::writeVrml(body, meshes, frame, info));
    write("measurements.json", measurements);
    write("model.glb", glb.get());
    write("model.x3d", x3d.get());
    const cv::Mat front_model = exporter::modelSilhouette(meshes, frame, front);
    const cv::Mat side_model = exporter::modelSilhouette(meshes, frame, side);
    report.iou_front = exporter::silhouetteIoU(front_model, input.front.mask, !body.legs.empty());
    report.iou_side = exporter::silhouetteIoU(side_model, input.side.mask, !body.legs.empty());
    if (options.previews) {
      // Cropped to the subject (with a margin), so that they open and write fast.
      auto crop = [](const cv::Mat& model, const cv::Mat& mask) {
        const cv::Rect box = cv::boundingRect(model) | cv::boundingRect(mask);
        const cv::Rect padded(box.x - 24, box.y - 48, box.width + 48, box.height + 72);
        return padded & cv::Rect(0, 0, mask.cols, mask.rows);
      };
      const cv::Rect front_box = crop(front_model, input.front.mask);
      const cv::Rect side_box = crop(side_model, input.side.mask);
      char label[64];
      writeImage("preview_model_front.png", exporter::renderModel(meshes, frame, front)(front_box));
      writeImage("preview_model_side.png", exporter::renderModel(meshes, frame, side)(side_box));
      std::snprintf(label, sizeof label, "front: IoU %.3f", report.iou_front);
      writeImage(
          "preview_iou_front.png",
          exporter::overlaySilhouettes(front_model(front_box), input.front.mask(front_box), label));
      std::snprintf(label, sizeof label, "side: IoU %.3f", report.iou_side);
      writeImage(
          "preview_iou_side.png",
          exporter::overlaySilhouettes(side_model(side_box), input.side.mask(side_box), label));
    }
    report.ok = true;
  } catch (const scan::StorageError& e) {
    report.error = std::string("writing the outputs: ") + e.what();
    report.transient = true;
  } catch (const std::bad_alloc&) {
    report.error = "reconstructing: out of memory";
    report.transient = true;
  } catch (const cv::Exception& e) {
    report.error = e.what();
    report.transient = e.code == cv::Error::StsNoMem;
  } catch (const std::exception& e) {
    report.error = e.what();
  }
  if (report.transient) {
    for (const std::string& file : report.written) {
      std::error_code ignored;
      fs::remove(dir / file, ignored);
    }
    report.written.clear();
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace bodybooth::pipeline
