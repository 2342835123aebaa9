#include "host/motion/track.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "appliance/pipeline/process_capture.hpp"
#include "common/image/image_file.hpp"
#include "common/scan/scan_dir.hpp"
#include "host/motion/frame_source.hpp"

namespace bodybooth::motion {
namespace {

namespace fs = std::filesystem;
using vision::JointState;

using vision::kJointNames;

// [1 2 1] / 4 over the frame and its neighbours, where all three are tracked.
void smoothAngles(std::vector<FrameAngles>& frames) {
  for (int arm = 0; arm < 2; ++arm) {
    for (size_t j = 0; j < 3; ++j) {
      std::vector<double> raw;
      for (auto& f : frames)
        raw.push_back(f.arms[static_cast<size_t>(arm)].joint(j).angle_deg);
      for (size_t i = 1; i + 1 < frames.size(); ++i) {
        auto tracked = [&](size_t k) {
          return frames[k].arms[static_cast<size_t>(arm)].joint(j).state == JointState::Tracked;
        };
        if (tracked(i - 1) && tracked(i) && tracked(i + 1)) {
          frames[i].arms[static_cast<size_t>(arm)].joint(j).angle_deg =
              0.25 * (raw[i - 1] + 2 * raw[i] + raw[i + 1]);
        }
      }
    }
  }
}

cv::Mat overlay(const cv::Mat& frame, const cv::Mat& silhouette, const FrameAngles& f) {
  cv::Mat out = frame.clone();
  if (!silhouette.empty()) {
    std::vector<std::vector<cv::Point>> outline;
    cv::findContours(silhouette.clone(), outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::drawContours(out, outline, -1, cv::Scalar(0, 255, 255), 1);
  }
  for (const auto& arm : f.arms) {
    if (arm.skeleton.size() > 1)
      cv::polylines(out, arm.skeleton, false, cv::Scalar(255, 0, 255), 1);
    auto dot = [&](const std::optional<Eigen::Vector2d>& p, const vision::TrackedJoint& j) {
      if (!p)
        return;
      const cv::Scalar colour =
          j.state == JointState::Tracked ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 0, 255);
      cv::circle(out,
                 {static_cast<int>(std::lround(p->x())), static_cast<int>(std::lround(p->y()))}, 3,
                 colour, cv::FILLED);
    };
    dot(arm.shoulder, arm.shoulder_joint);
    dot(arm.elbow, arm.elbow_joint);
    dot(arm.wrist, arm.wrist_joint);
    dot(arm.fingertip, arm.wrist_joint);
  }
  int y = 16;
  for (int a = 0; a < 2; ++a) {
    std::ostringstream line;
    line << (a == 0 ? "left " : "right");
    for (size_t j = 0; j < 3; ++j) {
      const auto& joint = f.arms[static_cast<size_t>(a)].joint(j);
      char buf[48];
      if (joint.state == JointState::Tracked)
        std::snprintf(buf, sizeof buf, "  %s %+.0f", kJointNames[j], joint.angle_deg);
      else
        std::snprintf(buf, sizeof buf, "  %s lost", kJointNames[j]);
      line << buf;
    }
    cv::putText(out, line.str(), {8, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255),
                1);
    y += 18;
  }
  return out;
}

}  // namespace

scan::Manifest readScan(const fs::path& scan_dir) {
  try {
    return scan::readManifest(scan_dir);
  } catch (const scan::ScanFormatError& e) {
    throw TrackError(std::string("scan: ") + e.what());
  }
}

vision::TrackingModel trackingModel(const scan::Manifest& manifest, const fs::path& scan_dir) {
  try {
    return pipeline::trackingModelOf(manifest);
  } catch (const std::invalid_argument& e) {
    throw TrackError(scan_dir.string() + ": " + e.what());
  }
}

namespace {

TrackResult trackFrames(const TrackRequest& req, const vision::TrackOptions& options) {
  const vision::TrackingModel model = trackingModel(readScan(req.scan_dir), req.scan_dir);
  FrameSource source(req.video);
  cv::Mat frame;
  std::string name;
  if (!source.next(frame, name))
    throw TrackError(req.video.string() + ": no frames");
  cv::Mat background;
  try {
    background = image::readImage(req.background);
  } catch (const image::ImageFileError& e) {
    throw TrackError(std::string("the background image: ") + e.what());
  }
  // The first frame fixes the tracker's resolution and how it refines boundaries.
  vision::SegmentationOptions segmentation;
  if (source.chromaSubsampled())
    segmentation.shade_allowance = 0.f;
  vision::BodyTracker tracker(background, model, options, segmentation);
  TrackResult result;
  std::vector<cv::Mat> silhouettes;
  std::vector<cv::Mat> images;
  do {
    FrameAngles f;
    f.frame = name;
    vision::BodyTrack t;
    try {
      t = tracker.track(frame);
    } catch (const std::invalid_argument& e) {
      throw TrackError(req.video.string() + ": frame " + name + ": " + e.what());
    }
    f.arms = std::move(t.arms);
    f.head_tilt_deg = t.head_tilt_deg;
    f.legs_shift_px = t.legs_shift_px;
    const cv::Mat mask = t.silhouette;
    result.frames.push_back(std::move(f));
    if (req.overlays) {
      silhouettes.push_back(mask);
      images.push_back(frame.clone());
    }
  } while (source.next(frame, name));
  if (req.smooth)
    smoothAngles(result.frames);

  fs::create_directories(req.out_dir);
  std::ostringstream csv;
  csv << "frame,arm,joint,angle_deg,state\n";
  nlohmann::json js = nlohmann::json::array();
  for (auto& f : result.frames) {
    nlohmann::json jf;
    jf["frame"] = f.frame;
    auto optional = [](const std::optional<double>& v) {
      return v ? nlohmann::json(*v) : nlohmann::json();
    };
    jf["head_tilt_deg"] = optional(f.head_tilt_deg);
    jf["legs_shift_px"] = optional(f.legs_shift_px);
    for (int a = 0; a < 2; ++a) {
      vision::ArmTrack& arm = f.arms[static_cast<size_t>(a)];
      const char* arm_name = a == 0 ? "left" : "right";
      nlohmann::json ja;
      for (size_t j = 0; j < 3; ++j) {
        const vision::TrackedJoint& t = arm.joint(j);
        const bool ok = t.state == JointState::Tracked;
        result.lost_joints += ok ? 0 : 1;
        char angle[32] = "";
        if (ok)
          std::snprintf(angle, sizeof angle, "%.2f", t.angle_deg);
        csv << f.frame << "," << arm_name << "," << kJointNames[j] << "," << angle << ","
            << (ok ? "tracked" : "lost") << "\n";
        ja[kJointNames[j]] = {{"angle_deg", ok ? nlohmann::json(t.angle_deg) : nlohmann::json()},
                              {"state", ok ? "tracked" : "lost"},
                              {"confidence", t.confidence},
                              {"reason", t.reason}};
      }
      auto point = [](const std::optional<Eigen::Vector2d>& p) {
        return p ? nlohmann::json({p->x(), p->y()}) : nlohmann::json();
      };
      ja["points_px"] = {{"shoulder", point(arm.shoulder)},
                         {"elbow", point(arm.elbow)},
                         {"wrist", point(arm.wrist)},
                         {"fingertip", point(arm.fingertip)}};
      jf[arm_name] = ja;
    }
    js.push_back(jf);
  }
  scan::writeFileAtomic(req.out_dir / "angles.csv", csv.str());
  nlohmann::json doc = {{"schema", "bodybooth.angles/1"},
                        {"angles",
                         "frontal plane, degrees: shoulder = upper-arm elevation above the "
                         "horizontal, elbow = flexion (0 = straight), wrist = bend (positive = "
                         "hand turned down); measured outwards for either arm"},
                        {"frames", js}};
  scan::writeFileAtomic(req.out_dir / "angles.json", doc.dump(1) + "\n");
  if (req.overlays) {
    fs::create_directories(req.out_dir / "overlay");
    for (size_t i = 0; i < images.size(); ++i) {
      scan::writePng(req.out_dir / "overlay" / (result.frames[i].frame + ".png"),
                     overlay(images[i], silhouettes[i], result.frames[i]));
    }
  }
  return result;
}

}  // namespace

TrackResult track(const TrackRequest& req, const vision::TrackOptions& options) {
  options.check();
  try {
    return trackFrames(req, options);
  } catch (const FrameSourceError& e) {
    throw TrackError(e.what());
  }
}

}  // namespace bodybooth::motion
