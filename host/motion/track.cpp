#include "host/motion/track.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "appliance/vision/segmentation.hpp"
#include "appliance/vision/silhouette.hpp"
#include "common/scan/scan_dir.hpp"
#include "host/motion/frame_source.hpp"

namespace bodybooth::motion {
namespace {

namespace fs = std::filesystem;
using vision::JointState;

const char* kJointNames[3] = {"shoulder", "elbow", "wrist"};
vision::TrackedJoint& jointOf(vision::ArmTrack& a, int j) {
  return j == 0 ? a.shoulder_joint : j == 1 ? a.elbow_joint : a.wrist_joint;
}

// [1 2 1] / 4 over the frame and its neighbours, where all three are tracked.
void smoothAngles(std::vector<FrameAngles>& frames) {
  for (int arm = 0; arm < 2; ++arm) {
    for (int j = 0; j < 3; ++j) {
      std::vector<double> raw;
      for (auto& f : frames)
        raw.push_back(jointOf(f.arms[static_cast<size_t>(arm)], j).angle_deg);
      for (size_t i = 1; i + 1 < frames.size(); ++i) {
        auto tracked = [&](size_t k) {
          return jointOf(frames[k].arms[static_cast<size_t>(arm)], j).state == JointState::Tracked;
        };
        if (tracked(i - 1) && tracked(i) && tracked(i + 1)) {
          jointOf(frames[i].arms[static_cast<size_t>(arm)], j).angle_deg =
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
    for (int j = 0; j < 3; ++j) {
      const auto& joint = jointOf(const_cast<vision::ArmTrack&>(f.arms[static_cast<size_t>(a)]), j);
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

static TrackResult trackFrames(const TrackRequest& req, const vision::TrackOptions& options) {
  scan::Manifest m;
  try {
    m = scan::readManifest(req.scan_dir);
  } catch (const std::exception& e) {
    throw TrackError(std::string("scan: ") + e.what());
  }
  const auto fv = m.views.find(scan::ViewId::Front);
  if (fv == m.views.end() || fv->second.size.width <= 0)
    throw TrackError(req.scan_dir.string() + ": the scan has no front view");
  const scan::View& front = fv->second;
  auto need = [&](const std::string& name) {
    const auto it = front.joints.find(name);
    if (it == front.joints.end() || !it->second.allFinite())
      throw TrackError(req.scan_dir.string() + ": the front view has no joint \"" + name + "\"");
    return it->second;
  };
  auto length = [&](const std::string& name) {
    const auto it = m.body.find(name);
    if (it == m.body.end() || !std::isfinite(it->second) || it->second <= 0)
      throw TrackError(req.scan_dir.string() + ": the scan has no body parameter \"" + name + "\"");
    return it->second;
  };

  FrameSource source(req.video);
  cv::Mat frame;
  std::string name;
  if (!source.next(frame, name))
    throw TrackError(req.video.string() + ": no frames");
  const double scale = static_cast<double>(frame.cols) / front.size.width;
  if (std::abs(static_cast<double>(frame.rows) / front.size.height - scale) > 0.01 * scale) {
    throw TrackError(req.video.string() + ": frames are " + std::to_string(frame.cols) + "×" +
                     std::to_string(frame.rows) + ", not the shape of the scan's " +
                     std::to_string(front.size.width) + "×" + std::to_string(front.size.height) +
                     " front camera");
  }
  cv::Mat background = cv::imread(req.background.string(), cv::IMREAD_COLOR);
  if (background.empty())
    throw TrackError(req.background.string() + ": cannot read the background image");
  if (background.size() != frame.size()) {
    const double bs = static_cast<double>(frame.cols) / background.cols;
    if (std::abs(static_cast<double>(frame.rows) / background.rows - bs) > 0.01 * bs) {
      throw TrackError(req.background.string() + ": the background is " +
                       std::to_string(background.cols) + "×" + std::to_string(background.rows) +
                       ", not the shape of the " + std::to_string(frame.cols) + "×" +
                       std::to_string(frame.rows) + " frames");
    }
    cv::resize(background, background, frame.size(), 0, 0, cv::INTER_AREA);
  }
  const vision::SegmentationOptions seg;
  const vision::SilhouetteOptions sil;
  const vision::BackgroundModel model = vision::BackgroundModel::fromPlate(background, seg);
  std::array<vision::ArmModel, 2> arms;
  for (int a = 0; a < 2; ++a) {
    const std::string p = a == 0 ? "l_" : "r_";
    arms[static_cast<size_t>(a)] = {
        scale * need(p + "shoulder"), scale * length(p + "upper_arm_px"),
        scale * length(p + "lower_arm_px"), scale * length(p + "hand_px"), a == 0 ? 1 : -1};
  }
  // Left/right: the subject's left arm appears on the image side its shoulder is on.
  if (arms[0].shoulder.x() < arms[1].shoulder.x()) {
    arms[0].outward = -1;
    arms[1].outward = 1;
  }
  const Eigen::Vector2d neck = scale * need("skullbase");
  const Eigen::Vector2d top = scale * need("head_top");
  const double scan_tilt = std::atan2(top.x() - neck.x(), neck.y() - top.y());

  TrackResult result;
  std::vector<cv::Mat> silhouettes;
  std::vector<cv::Mat> images;
  do {
    if (frame.size() != background.size()) {
      throw TrackError(req.video.string() + ": frame " + name + " is " +
                       std::to_string(frame.cols) + "×" + std::to_string(frame.rows) +
                       ", the first frame was " + std::to_string(background.cols) + "×" +
                       std::to_string(background.rows));
    }
    FrameAngles f;
    f.frame = name;
    const vision::SilhouetteResult s = vision::silhouetteOfFrame(model, frame, seg, sil);
    cv::Mat mask;
    if (s.silhouette) {
      mask = s.silhouette->mask;
      for (int a = 0; a < 2; ++a)
        f.arms[static_cast<size_t>(a)] =
            vision::trackArm(mask, arms[static_cast<size_t>(a)], options);
      // Head: the top of the silhouette within a head's width of the neck's column.
      const int half = static_cast<int>(std::lround(0.6 * (neck.y() - top.y())));
      const int x0 = std::max(0, static_cast<int>(neck.x()) - half);
      const int x1 = std::min(mask.cols - 1, static_cast<int>(neck.x()) + half);
      for (int y = 0; y < static_cast<int>(neck.y()) && !f.head_tilt_deg; ++y) {
        double sum = 0;
        int n = 0;
        for (int x = x0; x <= x1; ++x) {
          if (mask.at<uint8_t>(y, x)) {
            sum += x;
            ++n;
          }
        }
        if (n > 0) {
          const double tilt = std::atan2(sum / n - neck.x(), neck.y() - y) - scan_tilt;
          f.head_tilt_deg = tilt * 180.0 / std::numbers::pi;
        }
      }
    } else {
      const std::string why = "no subject: " + s.failure->step + ": " + s.failure->reason;
      for (auto& arm : f.arms) {
        arm.shoulder_joint = arm.elbow_joint = arm.wrist_joint = {JointState::Lost, 0, 0, why};
      }
    }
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
    jf["head_tilt_deg"] = f.head_tilt_deg ? nlohmann::json(*f.head_tilt_deg) : nlohmann::json();
    for (int a = 0; a < 2; ++a) {
      vision::ArmTrack& arm = f.arms[static_cast<size_t>(a)];
      const char* arm_name = a == 0 ? "left" : "right";
      nlohmann::json ja;
      for (int j = 0; j < 3; ++j) {
        const vision::TrackedJoint& t = jointOf(arm, j);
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

TrackResult track(const TrackRequest& req, const vision::TrackOptions& options) {
  options.check();
  try {
    return trackFrames(req, options);
  } catch (const FrameSourceError& e) {
    throw TrackError(e.what());
  }
}

}  // namespace bodybooth::motion
