// The scan package manifest (DESIGN.md "scan package"): one definition that the appliance
// writes and the host reads. JSON with a schema name and version; the reader rejects
// foreign, newer and malformed manifests with a message naming the file and the field.
#pragma once

#include <Eigen/Core>
#include <array>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace bodybooth::scan {

inline constexpr std::string_view kManifestSchema = "bodybooth.scan";
inline constexpr int kManifestVersion = 1;

// The four views of one scan (DESIGN.md "The booth and one scan").
enum class ViewId { Front, Side, Joint, ArmsSide };
inline constexpr std::array<ViewId, 4> kAllViews = {ViewId::Front, ViewId::Side, ViewId::Joint,
                                                    ViewId::ArmsSide};
std::string_view viewName(ViewId view);  // "front", "side", "joint", "arms_side"
std::optional<ViewId> parseViewName(std::string_view name);
// The camera that takes a view: "side" for the side view, "front" for the other three.
std::string_view cameraOf(ViewId view);

struct ImageSize {
  int width = 0;   // px
  int height = 0;  // px
  bool operator==(const ImageSize&) const = default;
};

// A failed step: "joint view: corners: no elbow corner on the left arm skeleton".
struct StepError {
  std::string step;
  std::string reason;
  bool operator==(const StepError&) const = default;
};

// How the booth's light differed from the empty-booth plate when the view was taken: per
// colour channel the gain of the shot over the plate, measured on the booth's curtain and
// floor, and the fraction of them that agreed with it. The segmentation took the gains out.
struct LightDrift {
  Eigen::Vector3d gain_rgb = Eigen::Vector3d::Ones();
  double agreement = 1;  // 0–1
  bool operator==(const LightDrift&) const = default;
};

struct View {
  std::string camera;   // "front" | "side"
  ImageSize size;       // 0×0 only for a view that failed before its image was read
  std::string mask;     // silhouette PNG in the scan directory; empty if segmentation failed
  std::string overlay;  // human-readable overlay PNG; may be empty
  std::string colour;   // colour image for texture mapping; empty when withheld
  // Named 2D joints and feature points, image pixels (x right, y down, (0,0) = centre of the
  // top-left pixel). Names: H-Anim joints (skullbase, l_shoulder, …) and feature points
  // (head_top, l_armpit, l_fingertip, crotch, r_heel, …); left/right are the subject's.
  std::map<std::string, Eigen::Vector2d> joints;
  std::optional<double> cut_row;          // px; silhouette rows below it are not modelled
  std::optional<double> floor_row;        // px; the feet's lowest row (the floor contact line)
  std::vector<std::string> quality;       // quality flags, e.g. "cut_line_fixed_by_config"
  std::optional<LightDrift> light_drift;  // unset: not measured (segmentation did not run)
  std::optional<StepError> error;
  bool operator==(const View&) const = default;
};

struct Manifest {
  std::string scan_id;  // UUID
  std::string appliance_id;
  std::string calibration_id;
  std::string config_digest;
  std::string created_utc;        // ISO 8601
  std::optional<double> skew_ms;  // front/side capture skew
  std::map<ViewId, View> views;
  // 2D body parameters in pixels of the front camera, e.g. "l_upper_arm_px" (L_up),
  // "l_lower_arm_px" (L_low), "l_hand_px", "l_upper_arm_offset_px" and "l_forearm_offset_px"
  // (how far the arm's centre lines run above its bones at the elbow, palms forward).
  std::map<std::string, double> body;
  std::vector<StepError> errors;  // every failed step of the scan, in order

  bool ok() const { return errors.empty(); }
  bool operator==(const Manifest&) const = default;
};

class ScanFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Serialises to JSON text (numbers locale-independent, '.' decimal point).
std::string toJson(const Manifest& manifest);
// Parses and validates; `origin` (e.g. the file path) starts every error message.
Manifest manifestFromJson(std::string_view text, std::string_view origin);

// A fresh random UUID (version 4) for a scan id.
std::string newScanId();
bool isUuid(std::string_view text);

}  // namespace bodybooth::scan
