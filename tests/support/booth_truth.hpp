// A photoreal booth's ground truth (tests/data/booth-s*: exact masks, projected joints) against
// a scan package: the silhouettes' IoU and the 2D joints' distances, as the end-to-end tests
// measure them.
#pragma once

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <utility>
#include <vector>

#include "common/scan/manifest.hpp"
#include "common/scan/scan_dir.hpp"

namespace bodybooth::testing_support {

inline nlohmann::json readJson(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// The four views and the masks that are their truth.
inline constexpr std::pair<scan::ViewId, const char*> kTruthMasks[] = {
    {scan::ViewId::Front, "tpose_front"},
    {scan::ViewId::Side, "tpose_side"},
    {scan::ViewId::Joint, "joint_front"},
    {scan::ViewId::ArmsSide, "armsside_front"}};

inline double iou(const cv::Mat& ours, const cv::Mat& truth) {
  return static_cast<double>(cv::countNonZero(ours & truth)) /
         static_cast<double>(cv::countNonZero(ours | truth));
}

// The IoU of a view's mask in `scan_dir` against the booth's exact mask; 0 without a mask.
inline double viewIoU(const std::filesystem::path& booth, const std::filesystem::path& scan_dir,
                      const scan::Manifest& m, scan::ViewId view, const char* truth_name) {
  const scan::View& record = m.views.at(view);
  if (record.mask.empty())
    return 0;
  const cv::Mat truth = cv::imread((booth / "masks" / (std::string(truth_name) + ".png")).string(),
                                   cv::IMREAD_GRAYSCALE);
  return iou(scan::readMask(scan_dir, view, record), truth);
}

struct JointError {
  std::string view, joint;
  double px = 0;  // a missing joint counts as 1e9 px
};

// The arm joints and head tops of the front, joint and arms-side views against their
// projections (26 joints), each printed when `print`.
inline std::vector<JointError> jointErrors(const std::filesystem::path& booth,
                                           const scan::Manifest& m, bool print) {
  static const std::pair<const char*, const char*> arm_joints[] = {
      {"l_shoulder", "left_shoulder"},   {"r_shoulder", "right_shoulder"},
      {"l_elbow", "left_elbow"},         {"r_elbow", "right_elbow"},
      {"l_wrist", "left_wrist"},         {"r_wrist", "right_wrist"},
      {"l_fingertip", "left_fingertip"}, {"r_fingertip", "right_fingertip"}};
  static const std::pair<scan::ViewId, const char*> views[] = {
      {scan::ViewId::Front, "gt_tpose.json"},
      {scan::ViewId::Joint, "gt_joint.json"},
      {scan::ViewId::ArmsSide, "gt_armsside.json"}};
  std::vector<JointError> out;
  for (const auto& [view, file] : views) {
    const nlohmann::json gt = readJson(booth / file);
    const auto& joints = m.views.at(view).joints;
    const std::string name(scan::viewName(view));
    auto add = [&](const char* ours, const nlohmann::json& t) {
      const auto it = joints.find(ours);
      const double e = it == joints.end() ? 1e9 : (it->second - Eigen::Vector2d(t[0], t[1])).norm();
      if (print)
        std::printf("joint %-9s %-12s %5.1f px\n", name.c_str(), ours, e);
      out.push_back({name, ours, e});
    };
    for (const auto& [ours, truth] : arm_joints)
      add(ours, gt["joints_2d"]["front"][truth]);
    if (view != scan::ViewId::Joint)
      add("head_top", gt["silhouette_2d"]["front"]["head_top"]);
  }
  return out;
}

inline std::pair<double, double> medianAndMax(const std::vector<JointError>& errors) {
  std::vector<double> px;
  for (const JointError& e : errors)
    px.push_back(e.px);
  std::sort(px.begin(), px.end());
  return {px[px.size() / 2], px.back()};
}

}  // namespace bodybooth::testing_support
