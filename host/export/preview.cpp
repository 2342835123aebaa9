#include "host/export/preview.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace bodybooth::exporter {
namespace {

struct Projected {
  std::array<cv::Point, 3> pts;
  double depth = 0;
  double shade = 0;
};

// Sub-pixel vertices for fillConvexPoly (4 fractional bits), pixel centres at integers.
constexpr int kShift = 4;
cv::Point fixedPoint(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x() * (1 << kShift))),
          static_cast<int>(std::lround(p.y() * (1 << kShift)))};
}

std::vector<Projected> project(const std::vector<Mesh>& meshes, const HumanoidFrame& frame,
                               const camera::Camera& cam) {
  std::vector<Projected> out;
  const Eigen::Vector3d eye = cam.centre();
  for (const Mesh& m : meshes) {
    std::vector<Eigen::Vector3d> world(m.vertices.size());
    std::vector<Eigen::Vector2d> pix(m.vertices.size());
    for (size_t i = 0; i < m.vertices.size(); ++i) {
      world[i] = frame.toWorld(m.vertices[i]);
      pix[i] = cam.project(world[i]);
    }
    for (const auto& t : m.triangles) {
      const auto& a = world[static_cast<size_t>(t[0])];
      const auto& b = world[static_cast<size_t>(t[1])];
      const auto& c = world[static_cast<size_t>(t[2])];
      const Eigen::Vector3d centre = (a + b + c) / 3.0;
      const Eigen::Vector3d n = (b - a).cross(c - a);
      const double len = n.norm();
      Projected p;
      for (int j = 0; j < 3; ++j)
        p.pts[static_cast<size_t>(j)] = fixedPoint(pix[static_cast<size_t>(t[j])]);
      p.depth = cam.depth(centre);
      p.shade = len > 0 ? std::abs(n.dot((eye - centre).normalized())) / len : 0.0;
      out.push_back(p);
    }
  }
  return out;
}

}  // namespace

cv::Mat modelSilhouette(const std::vector<Mesh>& meshes, const HumanoidFrame& frame,
                        const camera::Camera& cam) {
  // Each band between two neighbouring rings of a tube of convex cross-sections projects
  // inside the convex hull of the two rings' images; the union of the hulls is the
  // silhouette (caps included: the apex joins its ring's hull).
  cv::Mat mask(cam.height, cam.width, CV_8UC1, cv::Scalar(0));
  std::vector<cv::Point> points, hull;
  for (const Mesh& m : meshes) {
    const int w = m.ring_size + 1;
    std::vector<cv::Point> pix(m.vertices.size());
    for (size_t i = 0; i < m.vertices.size(); ++i)
      pix[i] = fixedPoint(cam.project(frame.toWorld(m.vertices[i])));
    const bool has_apex = m.vertices.size() > static_cast<size_t>(m.rings * w);
    for (int i = 0; i + 1 < m.rings; ++i) {
      points.assign(pix.begin() + i * w, pix.begin() + (i + 2) * w);
      const bool first = i == 0, last = i + 2 == m.rings;
      if (has_apex && (first || last))
        points.push_back(pix.back());
      cv::convexHull(points, hull);
      cv::fillConvexPoly(mask, hull, cv::Scalar(255), cv::LINE_8, kShift);
    }
  }
  return mask;
}

cv::Mat renderModel(const std::vector<Mesh>& meshes, const HumanoidFrame& frame,
                    const camera::Camera& cam) {
  std::vector<Projected> tris = project(meshes, frame, cam);
  std::sort(tris.begin(), tris.end(),
            [](const Projected& a, const Projected& b) { return a.depth > b.depth; });
  cv::Mat image(cam.height, cam.width, CV_8UC3, cv::Scalar(0, 0, 0));
  for (const Projected& p : tris) {
    const double g = 40 + 200 * p.shade;
    cv::fillConvexPoly(image, p.pts.data(), 3, cv::Scalar(0.85 * g, 0.92 * g, g), cv::LINE_8,
                       kShift);
  }
  return image;
}

double silhouetteIoU(const cv::Mat& model, const cv::Mat& input, bool whole_body) {
  int last = whole_body ? model.rows - 1 : -1;
  for (int y = model.rows - 1; y >= 0 && last < 0; --y) {
    if (cv::countNonZero(model.row(y)) > 0)
      last = y;
  }
  if (last < 0)
    return 0.0;
  const cv::Rect rows(0, 0, model.cols, last + 1);
  cv::Mat a = model(rows) > 127, b = input(rows) > 127;
  const double inter = cv::countNonZero(a & b);
  const double uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 0.0;
}

cv::Mat overlaySilhouettes(const cv::Mat& model, const cv::Mat& input, const std::string& label) {
  cv::Mat out;
  cv::cvtColor(input / 2, out, cv::COLOR_GRAY2BGR);
  std::vector<std::vector<cv::Point>> outline;
  cv::findContours(model.clone(), outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(out, outline, -1, cv::Scalar(0, 0, 255), 1);
  cv::putText(out, label, {20, 40}, cv::FONT_HERSHEY_SIMPLEX, 1.0, cv::Scalar(255, 255, 255), 2);
  return out;
}

}  // namespace bodybooth::exporter
