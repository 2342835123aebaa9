// One scan directory in, one body model out (DESIGN.md "reconstruct"): reads the scan
// package, reconstructs, and writes model.wrl, model.glb (the skinned body, glTF 2.0),
// measurements.json and the preview PNGs into
// the scan directory. Thread-safe: scans may be reconstructed in parallel.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "common/camera/camera.hpp"
#include "host/export/texture.hpp"
#include "host/recon/body.hpp"
#include "host/recon/measure.hpp"

namespace bodybooth::pipeline {

struct ScanReport {
  std::filesystem::path dir;
  bool ok = false;
  std::string error;  // "<step>: <reason>" when !ok
  // !ok for a fault of the host's, not of the scan's (its storage is full, read-only or
  // failing; memory ran out): the same scan may succeed later. What the attempt had
  // written is removed again.
  bool transient = false;
  std::vector<std::string> written;  // files written into dir, even on failure
  std::vector<std::string> notes;    // e.g. "untextured: …"; the flags too
  // What does not add up about who made the scan and with what ("provenance: …"): the
  // model is made all the same, and the flags say why it may not be trusted.
  std::vector<std::string> flags;
  recon::Measurements measurements;  // valid when ok
  double iou_front = 0;              // model vs input silhouette, torso, head and arms
  double iou_side = 0;
  double seconds = 0;
};

struct ReconstructOptions {
  recon::ReconOptions recon;
  exporter::TextureOptions texture;
  bool textured = true;  // texture-map when the scan carries colour images
  bool previews = true;
  // Checked against the manifest when set: the host's calibration (camera::readCalibrationId)
  // and the booth that delivered the scan (its certificate's name).
  std::string calibration_id;
  std::string booth_id;
};

// The body of a scan alone (no files written), for animation and tracking overlays.
// Throws std::runtime_error with "<step>: <reason>" for a bad scan.
recon::Body bodyOfScan(const std::filesystem::path& dir,
                       const std::map<std::string, camera::Camera>& cameras,
                       const recon::ReconOptions& options);

// Never throws for a bad scan: the report names the step and the reason. Outputs of an
// earlier run (and temporaries of an interrupted one) are removed first, so that a failure
// never leaves a stale model behind.
ScanReport reconstructScan(const std::filesystem::path& dir,
                           const std::map<std::string, camera::Camera>& cameras,
                           const ReconstructOptions& options);

}  // namespace bodybooth::pipeline
