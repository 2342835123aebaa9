#include "appliance/pipeline/process_capture.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <optional>
#include <stdexcept>
#include <system_error>

#include "appliance/vision/overlay.hpp"
#include "common/image/chroma.hpp"
#include "common/image/image_file.hpp"
#include "common/log/log.hpp"
#include "common/scan/scan_dir.hpp"

namespace bodybooth::pipeline {
namespace fs = std::filesystem;
using scan::ViewId;

namespace {

// Per view: the label in messages and the image file in a capture directory.
struct ViewFiles {
  const char* label;
  const char* capture_file;
};
ViewFiles viewFiles(ViewId v) {
  switch (v) {
    case ViewId::Front:
      return {"front view", "tpose_front.jpg"};
    case ViewId::Side:
      return {"side view", "tpose_side.jpg"};
    case ViewId::Joint:
      return {"joint view", "joint_front.jpg"};
    case ViewId::ArmsSide:
      return {"arms-side view", "armsside_front.jpg"};
  }
  return {"view", ""};
}

std::string viewLabel(ViewId v) {
  return viewFiles(v).label;
}

image::ColourImage loadImage(const fs::path& path, const std::string& label,
                             std::vector<scan::StepError>& errors) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    errors.push_back({label + ": load", "missing image " + path.string()});
    return {};
  }
  try {
    return image::readColourImage(path);
  } catch (const image::ImageFileError& e) {
    errors.push_back({label + ": load", e.what()});
    return {};
  }
}

std::string utcNow() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

// Is the person off the booth's spot (SilhouetteOptions::max_off_spot)? What to say if so.
// The front camera sees the subject's left on the image right; the side camera sees the
// subject's right side, facing the image right.
std::optional<std::string> offTheSpot(const vision::Silhouette& s, ViewId v,
                                      const PipelineOptions& options) {
  const double limit = options.silhouette.max_off_spot * s.bbox.height;
  const auto legs = vision::legsBandOf(s, options.joints);
  if (limit <= 0 || !legs)
    return std::nullopt;
  const double off = legs->middle_x - 0.5 * (s.mask.cols - 1);
  if (std::abs(off) <= limit)
    return std::nullopt;
  const bool side = v == ViewId::Side;
  const char* where = side ? (off > 0 ? "in front of" : "behind")
                           : (off > 0 ? "to the left of" : "to the right of");
  const char* step = side ? (off > 0 ? "step back" : "step forward")
                          : (off > 0 ? "step to your right" : "step to your left");
  const long percent = std::lround(100.0 * std::abs(off) / s.bbox.height);
  return "off the marked spot: the legs are " + std::to_string(percent) +
         " % of the body's height " + where + " it (" + step + " onto it)";
}

struct ViewOutcome {
  std::optional<vision::Silhouette> silhouette;
  vision::ViewAnalysis analysis;
};

}  // namespace

void PipelineOptions::check() const {
  segmentation.check();
  silhouette.check();
  joints.check();
  legs.check();
}

fs::path captureImagePath(const fs::path& capture_dir, ViewId view) {
  return capture_dir / "images" / viewFiles(view).capture_file;
}

CaptureImages loadCapture(const fs::path& capture_dir, std::vector<scan::StepError>& errors) {
  CaptureImages c;
  c.background_front =
      loadImage(capture_dir / "images" / "background_front.jpg", "front background", errors).bgr;
  c.background_side =
      loadImage(capture_dir / "images" / "background_side.jpg", "side background", errors).bgr;
  for (const ViewId v : scan::kAllViews) {
    image::ColourImage view = loadImage(captureImagePath(capture_dir, v), viewLabel(v), errors);
    c.views[v] = std::move(view.bgr);
    if (view.chroma_subsampled)
      c.chroma_subsampled.insert(v);
  }
  return c;
}

void stamp(scan::Manifest& manifest, const Provenance& provenance) {
  manifest.appliance_id = provenance.appliance_id;
  manifest.calibration_id = provenance.calibration_id;
  manifest.config_digest = provenance.config_digest;
}

scan::Manifest processCapture(const CaptureImages& capture, const fs::path& out_dir,
                              const PipelineOptions& options,
                              std::vector<scan::StepError> load_errors) {
  options.check();
  fs::create_directories(out_dir);
  scan::Manifest manifest;
  manifest.scan_id = scan::newScanId();
  manifest.created_utc = utcNow();
  stamp(manifest, options.provenance);
  manifest.errors = std::move(load_errors);

  std::map<ViewId, ViewOutcome> outcomes;
  auto fail = [&](ViewId v, const std::string& step, const std::string& reason) {
    manifest.errors.push_back({viewLabel(v) + ": " + step, reason});
    manifest.views[v].error = manifest.errors.back();
  };

  // Segmentation of every view that has its images.
  for (const ViewId v : scan::kAllViews) {
    scan::View& record = manifest.views[v];
    record.camera = std::string(scan::cameraOf(v));
    const cv::Mat& image = capture.views.at(v);
    const cv::Mat& plate = v == ViewId::Side ? capture.background_side : capture.background_front;
    if (!image.empty()) {
      record.size = {image.cols, image.rows};
    }
    if (image.empty() || plate.empty()) {
      fail(v, "segmentation", image.empty() ? "no image" : "no background plate");
      continue;
    }
    if (image.size() != plate.size()) {
      fail(v, "segmentation",
           "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
               " but its background plate is " + std::to_string(plate.cols) + "x" +
               std::to_string(plate.rows));
      continue;
    }
    vision::SegmentationOptions segmentation = options.segmentation;
    if (capture.chroma_subsampled.contains(v)) {
      segmentation.shade_allowance = 0.f;
      record.quality.push_back("chroma_subsampled");
    }
    const auto model = vision::BackgroundModel::fromPlate(plate, segmentation);
    vision::SilhouetteResult sil =
        vision::silhouetteOfFrame(model, image, segmentation, options.silhouette);
    const cv::Vec3f& gain = sil.light.gain;
    record.light_drift = scan::LightDrift{{gain[2], gain[1], gain[0]}, sil.light.agreement};
    if (v == ViewId::Side && sil.silhouette) {
      sil.silhouette->cut_row.reset();  // the side camera sees no gap between the legs
    }
    if (sil.silhouette) {
      record.mask = std::string(scan::viewName(v)) + "_mask.png";
      scan::writePng(out_dir / record.mask, sil.silhouette->mask);
      if (sil.silhouette->cut_row)
        record.cut_row = *sil.silhouette->cut_row;
      if (v != ViewId::Side && sil.silhouette->cut == vision::Silhouette::Cut::kConfig)
        record.quality.push_back("cut_line_fixed_by_config");
      if (v != ViewId::Side && sil.silhouette->cut == vision::Silhouette::Cut::kStature)
        record.quality.push_back("no_leg_gap");
    }
    if (sil.failure) {
      fail(v, sil.failure->step, sil.failure->reason);
      outcomes[v].silhouette = std::move(sil.silhouette);
      outcomes[v].analysis.failure = sil.failure;
      continue;
    }
    outcomes[v].silhouette = std::move(sil.silhouette);
    if (const auto off = offTheSpot(*outcomes[v].silhouette, v, options)) {
      fail(v, "pose check", *off);
      outcomes[v].analysis.failure = vision::StepFailure{"pose check", *off};
    }
    if (options.keep_colour) {
      record.colour = std::string(scan::viewName(v)) + "_colour.jpg";
      scan::writeJpeg(out_dir / record.colour, image);
    }
  }

  auto ready = [&](ViewId v) {
    const auto it = outcomes.find(v);
    return it != outcomes.end() && it->second.silhouette && !it->second.analysis.failure;
  };
  auto recordFailure = [&](ViewId v) {
    const auto& failure = outcomes[v].analysis.failure;
    if (failure)
      fail(v, failure->step, failure->reason);
  };
  auto analyse = [&](ViewId v, auto&& fn) {
    if (!ready(v))
      return;
    outcomes[v].analysis = fn(*outcomes[v].silhouette);
    recordFailure(v);
  };

  // The T-pose views first (shoulders, neck, head), then the joint view (arm lengths), then
  // the arms of the T-pose views from those lengths, and the side view.
  for (const ViewId v : {ViewId::Front, ViewId::ArmsSide}) {
    analyse(v,
            [&](const vision::Silhouette& s) { return vision::analyseTPose(s, options.joints); });
  }
  // The arms-side view is the front camera's, of the same person standing in the same place:
  // only the arms have turned about their own axes, palms forward, and the shoulder joints
  // have not moved. They are the front view's, moved sideways as far as the legs' band moved
  // (a step aside between the shots). The front view's palms-down armpit is the better corner:
  // palms forward, the armpit rounds into a long arc where the opening angle is flat within
  // a degree, and which of its near-equal minima wins moved the shoulder by up to 14 px on
  // people 10 % larger than the sample.
  // The legs' band of a view with a silhouette; nullopt without one or when it is cut off.
  auto legsOf = [&](ViewId v) -> std::optional<vision::RowBand> {
    const auto it = outcomes.find(v);
    if (it == outcomes.end() || !it->second.silhouette)
      return std::nullopt;
    return vision::legsBandOf(*it->second.silhouette, options.joints);
  };
  const std::optional<vision::RowBand> front_legs = legsOf(ViewId::Front);
  std::optional<double> arms_side_step;  // how far the legs moved from the front view
  if (front_legs && ready(ViewId::Front) && ready(ViewId::ArmsSide)) {
    if (const auto arms_side_legs = legsOf(ViewId::ArmsSide)) {
      arms_side_step = arms_side_legs->middle_x - front_legs->middle_x;
      vision::ViewAnalysis& arms_side = outcomes[ViewId::ArmsSide].analysis;
      for (const char* joint : {"l_shoulder", "r_shoulder", "l_armpit", "r_armpit"}) {
        arms_side.joints[joint] =
            outcomes[ViewId::Front].analysis.joints.at(joint) + cv::Point2d(*arms_side_step, 0.0);
      }
      arms_side.quality.push_back("shoulders_from_front_view");
    }
  }
  vision::BodyParameters body;
  const vision::Joints2D* front_joints =
      ready(ViewId::Front) ? &outcomes[ViewId::Front].analysis.joints : nullptr;
  analyse(ViewId::Joint, [&](const vision::Silhouette& s) {
    return vision::analyseJointView(s, front_joints, options.joints, body);
  });
  auto addQuality = [&](ViewId v, const char* flag) {
    std::vector<std::string>& q = outcomes[v].analysis.quality;
    if (std::find(q.begin(), q.end(), flag) == q.end())
      q.emplace_back(flag);
  };
  // The arms of the T-pose views from the joint view's lengths.
  auto placeArms = [&] {
    for (const ViewId v : {ViewId::Front, ViewId::ArmsSide}) {
      if (!ready(v))
        continue;
      if (!body.left || !body.right) {
        fail(v, "arm joints", "no arm lengths (the joint view failed)");
        continue;
      }
      if (v == ViewId::ArmsSide && arms_side_step && ready(ViewId::Front)) {
        // The same holds for the elbows and wrists: the bones have not moved. Palms forward,
        // the muscles on the arm's front face up, and the silhouette's centre lines run above
        // the bones (on the sample 3 px at the forearm's end, 6 px at the upper arm's); palms
        // down they lie across the camera's view. This view measures those offsets; only its
        // hands are its own.
        vision::placeArmJointsAt(*outcomes[v].silhouette, outcomes[ViewId::Front].analysis.joints,
                                 cv::Point2d(*arms_side_step, 0.0), body, outcomes[v].analysis);
        addQuality(v, "elbows_and_wrists_from_front_view");
      } else {
        vision::locateArmJoints(*outcomes[v].silhouette, body, options.joints,
                                outcomes[v].analysis);
      }
      recordFailure(v);
    }
  };
  placeArms();
  // The joint view is palms forward too, its elbows bent in the image: with the offsets its
  // elbows are placed on the bones, and the arms again from the lengths that gives (the
  // offsets, measured near the elbows, move by a fraction of a pixel).
  const auto measured = [](const std::optional<vision::ArmLengths>& a) {
    return a && (a->upper_offset_px != 0.0 || a->fore_offset_px != 0.0);
  };
  if (ready(ViewId::Joint) && ready(ViewId::ArmsSide) && measured(body.left) &&
      measured(body.right)) {
    outcomes[ViewId::Joint].analysis = vision::analyseJointView(*outcomes[ViewId::Joint].silhouette,
                                                                front_joints, options.joints, body);
    addQuality(ViewId::Joint, "elbows_on_the_bones");
    recordFailure(ViewId::Joint);
    placeArms();
  }
  analyse(ViewId::Side,
          [&](const vision::Silhouette& s) { return vision::analyseSideView(s, options.joints); });
  // The lower body of the T-pose views: the front view parts the legs, the side view gives
  // their depth and the feet.
  if (ready(ViewId::Front)) {
    vision::locateLegJoints(*outcomes[ViewId::Front].silhouette, options.legs,
                            outcomes[ViewId::Front].analysis);
    recordFailure(ViewId::Front);
  }
  if (ready(ViewId::Side)) {
    vision::locateSideLegJoints(*outcomes[ViewId::Side].silhouette, options.legs,
                                outcomes[ViewId::Side].analysis);
    recordFailure(ViewId::Side);
  }

  for (const auto& [side, lengths] : {std::pair{"l_", body.left}, std::pair{"r_", body.right}}) {
    if (!lengths)
      continue;
    manifest.body[std::string(side) + "upper_arm_px"] = lengths->upper_px;
    manifest.body[std::string(side) + "lower_arm_px"] = lengths->lower_px;
    manifest.body[std::string(side) + "hand_px"] = lengths->hand_px;
    if (lengths->upper_offset_px != 0.0 || lengths->fore_offset_px != 0.0) {
      manifest.body[std::string(side) + "upper_arm_offset_px"] = lengths->upper_offset_px;
      manifest.body[std::string(side) + "forearm_offset_px"] = lengths->fore_offset_px;
    }
  }
  // The legs' band of the front T-pose: tracking follows the body's sideways steps with it.
  if (front_legs) {
    manifest.body["legs_top_row_px"] = front_legs->top_row;
    manifest.body["legs_bottom_row_px"] = front_legs->bottom_row;
    manifest.body["legs_middle_px"] = front_legs->middle_x;
    manifest.body["legs_width_px"] = front_legs->width;
  }

  for (const ViewId v : scan::kAllViews) {
    scan::View& record = manifest.views[v];
    const auto it = outcomes.find(v);
    if (it == outcomes.end())
      continue;
    const ViewOutcome& o = it->second;
    for (const auto& [name, p] : o.analysis.joints) {
      record.joints[name] = Eigen::Vector2d(p.x, p.y);
    }
    if (o.analysis.floor_row)
      record.floor_row = *o.analysis.floor_row;
    record.quality.insert(record.quality.end(), o.analysis.quality.begin(),
                          o.analysis.quality.end());
    const cv::Mat overlay = vision::drawOverlay(
        capture.views.at(v), o.silhouette ? &*o.silhouette : nullptr, o.analysis, viewLabel(v));
    // The overlay is a photograph with lines on it: a JPEG is a sixth of a PNG's size and
    // six times faster to write (it was most of the appliance's time and of the upload).
    record.overlay = std::string(scan::viewName(v)) + "_overlay.jpg";
    scan::writeJpeg(out_dir / record.overlay, overlay, 90);
  }
  const auto& front = manifest.views[ViewId::Front].joints;
  if (front.contains("l_fingertip") && front.contains("r_fingertip")) {
    manifest.body["arm_span_px"] = (front.at("l_fingertip") - front.at("r_fingertip")).norm();
  }
  if (front.contains("l_shoulder") && front.contains("r_shoulder")) {
    manifest.body["shoulder_breadth_px"] = (front.at("l_shoulder") - front.at("r_shoulder")).norm();
  }
  scan::writeManifest(out_dir, manifest);
  BB_LOG(Pipeline, Debug) << "scan " << manifest.scan_id << ": " << manifest.errors.size()
                          << " errors";
  return manifest;
}

vision::TrackingModel trackingModelOf(const scan::Manifest& m) {
  const auto fv = m.views.find(scan::ViewId::Front);
  if (fv == m.views.end() || fv->second.size.width <= 0)
    throw std::invalid_argument("the scan has no front view");
  const scan::View& front = fv->second;
  auto need = [&](const std::string& name) {
    const auto it = front.joints.find(name);
    if (it == front.joints.end() || !it->second.allFinite())
      throw std::invalid_argument("the front view has no joint \"" + name + "\"");
    return it->second;
  };
  auto length = [&](const std::string& name) {
    const auto it = m.body.find(name);
    if (it == m.body.end() || !std::isfinite(it->second) || it->second <= 0)
      throw std::invalid_argument("the scan has no body parameter \"" + name + "\"");
    return it->second;
  };
  vision::TrackingModel model;
  for (int a = 0; a < 2; ++a) {
    const std::string p = a == 0 ? "l_" : "r_";
    model.arms[static_cast<size_t>(a)] = {need(p + "shoulder"), length(p + "upper_arm_px"),
                                          length(p + "lower_arm_px"), length(p + "hand_px"),
                                          a == 0 ? 1 : -1};
    // The centre lines' offsets are optional (older scans, or no arms-side view): the bones
    // are then taken to run along the centre lines.
    for (auto [name, value] :
         {std::pair{p + "upper_arm_offset_px", &model.arms[static_cast<size_t>(a)].upper_offset_px},
          std::pair{p + "forearm_offset_px", &model.arms[static_cast<size_t>(a)].fore_offset_px}}) {
      const auto it = m.body.find(name);
      if (it == m.body.end())
        continue;
      if (!std::isfinite(it->second) || std::abs(it->second) > 0.5 * length(p + "lower_arm_px"))
        throw std::invalid_argument("the body parameter \"" + name +
                                    "\" is not an offset within the arm");
      *value = it->second;
    }
  }
  // Left/right: the subject's left arm appears on the image side its shoulder is on.
  if (model.arms[0].shoulder.x() < model.arms[1].shoulder.x()) {
    model.arms[0].outward = -1;
    model.arms[1].outward = 1;
  }
  model.neck = need("skullbase");
  model.head_top = need("head_top");
  model.width = front.size.width;
  model.height = front.size.height;
  // The legs' band is optional (scans made before it was measured track without it), but a
  // band that is there must be whole and inside the image.
  const std::array<std::string, 4> legs = {"legs_top_row_px", "legs_bottom_row_px",
                                           "legs_middle_px", "legs_width_px"};
  if (std::ranges::any_of(legs, [&](const std::string& k) { return m.body.contains(k); })) {
    const double top = length(legs[0]), bottom = length(legs[1]);
    if (!(top <= bottom && bottom < model.height && top == std::floor(top) &&
          bottom == std::floor(bottom)))
      throw std::invalid_argument(
          "the body parameters legs_top_row_px and legs_bottom_row_px are not rows of the front "
          "view");
    model.legs = vision::RowBand{static_cast<int>(top), static_cast<int>(bottom), length(legs[2]),
                                 length(legs[3])};
  }
  return model;
}

}  // namespace bodybooth::pipeline
