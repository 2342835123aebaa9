// The on-device job for one scan: a capture directory (background plates and the four views)
// in, a scan package (manifest, masks, overlays, colour images) out. Used by
// `bodybooth-appliance process` and by the daemon after a capture.
//
// Nothing is lost on failure: every view that can be processed is, its partial outputs are
// written, and each failed step is recorded in the manifest as "<view> view: <step>".
#pragma once

#include <filesystem>
#include <map>
#include <opencv2/core/mat.hpp>
#include <set>

#include "appliance/vision/joints.hpp"
#include "appliance/vision/legs.hpp"
#include "appliance/vision/segmentation.hpp"
#include "appliance/vision/silhouette.hpp"
#include "appliance/vision/tracking.hpp"
#include "common/scan/manifest.hpp"

namespace bodybooth::pipeline {

// Who made a scan and with what, written into its manifest for the host to check: the
// booth's id (its certificate's name), the id of the camera calibration the booth was set up
// with (what `bodybooth-host calibrate` printed), and the digest of its configuration.
struct Provenance {
  std::string appliance_id;
  std::string calibration_id;
  std::string config_digest;
};

struct PipelineOptions {
  Provenance provenance;
  vision::SegmentationOptions segmentation;
  vision::SilhouetteOptions silhouette;
  vision::JointOptions joints;
  vision::LegOptions legs;
  bool keep_colour = true;  // ship colour images for texture mapping (privacy setting)
  void check() const;
};

// The images of one capture, 8-bit BGR; an empty Mat for one that is missing.
struct CaptureImages {
  cv::Mat background_front;
  cv::Mat background_side;
  std::map<scan::ViewId, cv::Mat> views;
  // Views whose colour came at a lower resolution than their brightness (4:2:0 or 4:2:2
  // JPEG files): their boundaries are refined by the linear mix (shade_allowance 0), and the
  // manifest flags them `chroma_subsampled`.
  std::set<scan::ViewId> chroma_subsampled;
};

// Fills the manifest's appliance_id, calibration_id and config_digest.
void stamp(scan::Manifest& manifest, const Provenance& provenance);

// Reads a capture directory laid out like shared/data/booth-s1/images. Unreadable files are
// left empty and reported in `errors` ("front view: load: …").
CaptureImages loadCapture(const std::filesystem::path& capture_dir,
                          std::vector<scan::StepError>& errors);

// Processes a capture into `out_dir` (created if missing) and returns its manifest (also
// written as out_dir/manifest.json). manifest.ok() says whether every step succeeded.
scan::Manifest processCapture(const CaptureImages& capture, const std::filesystem::path& out_dir,
                              const PipelineOptions& options,
                              std::vector<scan::StepError> load_errors = {});

// The file of a view inside a capture directory, e.g. images/tpose_front.jpg.
std::filesystem::path captureImagePath(const std::filesystem::path& capture_dir, scan::ViewId view);

// What joint tracking needs of a processed scan (its front view's shoulders, neck joint and
// head top, and the body parameters L_up, L_low and the hand length): throws
// std::invalid_argument naming what the manifest lacks.
vision::TrackingModel trackingModelOf(const scan::Manifest& manifest);

}  // namespace bodybooth::pipeline
