#include "host/calib/marks.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace bodybooth::calib {

std::vector<DetectedMark> detectMarks(const cv::Mat& bgr, const MarkOptions& o,
                                      const std::string& image_name) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    throw CalibrationError(image_name + ": not an 8-bit colour image");
  }
  cv::Mat channels[3];
  cv::split(bgr, channels);
  cv::Mat lo = cv::min(cv::min(channels[0], channels[1]), channels[2]);
  cv::Mat hi = cv::max(cv::max(channels[0], channels[1]), channels[2]);
  cv::Mat white = (lo >= o.white_min) & ((hi - lo) <= o.neutral_spread_max);
  cv::morphologyEx(white, white, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(white, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  const cv::Rect inner(1, 1, bgr.cols - 2, bgr.rows - 2);
  int best = -1;
  double best_area = 0.0;
  for (size_t i = 0; i < contours.size(); ++i) {
    const cv::Rect box = cv::boundingRect(contours[i]);
    if ((box & inner) != box)
      continue;  // touches the border: the floor, not the cube
    const double area = cv::contourArea(contours[i]);
    if (area > best_area) {
      best_area = area;
      best = static_cast<int>(i);
    }
  }
  if (best < 0) {
    throw CalibrationError(image_name +
                           ": no calibration cube (no bright, colourless region "
                           "clear of the image border)");
  }
  cv::Mat cube = cv::Mat::zeros(bgr.size(), CV_8UC1);
  cv::drawContours(cube, contours, best, 255, cv::FILLED);
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  std::vector<uint8_t> values;
  for (int y = 0; y < gray.rows; ++y) {
    for (int x = 0; x < gray.cols; ++x) {
      if (cube.at<uint8_t>(y, x) && white.at<uint8_t>(y, x))
        values.push_back(gray.at<uint8_t>(y, x));
    }
  }
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  const double white_level = values[values.size() / 2];
  const cv::Mat dark = cube & (gray < o.dark_fraction * white_level);
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(dark, labels, stats, centroids, 8, CV_32S);
  std::vector<DetectedMark> marks;
  for (int k = 1; k < n; ++k) {
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < o.min_area_px)
      continue;
    const cv::Rect box =
        cv::Rect(stats.at<int>(k, cv::CC_STAT_LEFT) - 3, stats.at<int>(k, cv::CC_STAT_TOP) - 3,
                 stats.at<int>(k, cv::CC_STAT_WIDTH) + 6,
                 stats.at<int>(k, cv::CC_STAT_HEIGHT) + 6) &
        cv::Rect(0, 0, bgr.cols, bgr.rows);
    // Darkness-weighted centroid over the blob and a 2 px rim (its anti-aliased edge),
    // darkness measured against the face's own white around the mark (faces facing the
    // light at other angles are lit differently).
    cv::Mat blob = labels(box) == k;
    cv::dilate(blob, blob, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
    const cv::Rect outer_box = cv::Rect(box.x - 3, box.y - 3, box.width + 6, box.height + 6) &
                               cv::Rect(0, 0, bgr.cols, bgr.rows);
    cv::Mat ring = cv::Mat::zeros(outer_box.size(), CV_8UC1);
    blob.copyTo(ring(box - outer_box.tl()));
    cv::Mat grown;
    cv::dilate(ring, grown, cv::getStructuringElement(cv::MORPH_RECT, {7, 7}));
    ring = grown & ~ring & cube(outer_box) & white(outer_box);
    std::vector<uint8_t> around;
    for (int y = 0; y < ring.rows; ++y)
      for (int x = 0; x < ring.cols; ++x)
        if (ring.at<uint8_t>(y, x))
          around.push_back(gray.at<uint8_t>(outer_box.y + y, outer_box.x + x));
    double local_white = white_level;
    if (around.size() >= 8) {
      std::nth_element(around.begin(), around.begin() + around.size() / 2, around.end());
      local_white = around[around.size() / 2];
    }
    double sw = 0, sx = 0, sy = 0;
    for (int y = 0; y < box.height; ++y) {
      for (int x = 0; x < box.width; ++x) {
        if (!blob.at<uint8_t>(y, x))
          continue;
        const double w = std::max(0.0, local_white - gray.at<uint8_t>(box.y + y, box.x + x));
        sw += w;
        sx += w * (box.x + x);
        sy += w * (box.y + y);
      }
    }
    if (sw > 0)
      marks.push_back({{sx / sw, sy / sw}, static_cast<double>(area)});
  }
  return marks;
}

DltResult directLinearTransform(const std::vector<cv::Point3d>& world,
                                const std::vector<cv::Point2d>& pixels) {
  const size_t n = world.size();
  // Hartley normalisation of both point sets.
  Eigen::Vector3d wc = Eigen::Vector3d::Zero();
  Eigen::Vector2d pc = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < n; ++i) {
    wc += Eigen::Vector3d(world[i].x, world[i].y, world[i].z);
    pc += Eigen::Vector2d(pixels[i].x, pixels[i].y);
  }
  wc /= n;
  pc /= n;
  double ws = 0, ps = 0;
  for (size_t i = 0; i < n; ++i) {
    ws += (Eigen::Vector3d(world[i].x, world[i].y, world[i].z) - wc).norm();
    ps += (Eigen::Vector2d(pixels[i].x, pixels[i].y) - pc).norm();
  }
  ws = std::sqrt(3.0) * n / ws;
  ps = std::sqrt(2.0) * n / ps;
  Eigen::Matrix4d tw = Eigen::Matrix4d::Identity();
  tw.topLeftCorner<3, 3>() *= ws;
  tw.topRightCorner<3, 1>() = -ws * wc;
  Eigen::Matrix3d tp = Eigen::Matrix3d::Identity();
  tp.topLeftCorner<2, 2>() *= ps;
  tp.topRightCorner<2, 1>() = -ps * pc;
  Eigen::MatrixXd a(2 * n, 12);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector4d x = tw * Eigen::Vector4d(world[i].x, world[i].y, world[i].z, 1.0);
    const Eigen::Vector3d u = tp * Eigen::Vector3d(pixels[i].x, pixels[i].y, 1.0);
    a.row(2 * i) << x.transpose(), Eigen::RowVector4d::Zero(), -u.x() * x.transpose();
    a.row(2 * i + 1) << Eigen::RowVector4d::Zero(), x.transpose(), -u.y() * x.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::VectorXd v = svd.matrixV().col(11);
  Eigen::Matrix<double, 3, 4> pn;
  pn << v.segment<4>(0).transpose(), v.segment<4>(4).transpose(), v.segment<4>(8).transpose();
  const Eigen::Matrix<double, 3, 4> p = tp.inverse() * pn * tw;
  DltResult r;
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = p * Eigen::Vector4d(world[i].x, world[i].y, world[i].z, 1.0);
    sum += (q.head<2>() / q.z() - Eigen::Vector2d(pixels[i].x, pixels[i].y)).squaredNorm();
  }
  r.rms_px = std::sqrt(sum / n);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j)
      r.p(i, j) = p(i, j);
  return r;
}

std::vector<IdentifiedMark> identifyMarks(const std::vector<DetectedMark>& detected,
                                          const Cube& cube, const std::string& camera,
                                          const std::string& image_name) {
  const std::vector<const CubeMark*> visible = cube.visibleIn(camera);
  const std::vector<std::string> faces = cube.facesSeenBy(camera);
  if (faces.size() != 2) {
    throw CalibrationError("the cube file says camera '" + camera + "' sees " +
                           std::to_string(faces.size()) + " faces; identification needs 2");
  }
  if (detected.size() != visible.size()) {
    throw CalibrationError(image_name + ": found " + std::to_string(detected.size()) +
                           " marks, but the cube shows " + std::to_string(visible.size()) +
                           " to the " + camera + " camera (too few lit, or covered?)");
  }
  // The two faces side by side: split at the widest horizontal gap into two equal halves.
  std::vector<cv::Point2d> points;
  for (const DetectedMark& d : detected)
    points.push_back(d.centre);
  std::sort(points.begin(), points.end(),
            [](const cv::Point2d& a, const cv::Point2d& b) { return a.x < b.x; });
  const size_t half = points.size() / 2;
  if (points[half].x - points[half - 1].x <= 0.0) {
    throw CalibrationError(image_name +
                           ": the two cube faces' marks overlap in x; cannot tell "
                           "the faces apart");
  }
  // Within a face: rows by y, columns by x.
  auto grid = [&](std::vector<cv::Point2d> face_points, const std::string& face) {
    std::vector<const CubeMark*> marks;
    for (const CubeMark* m : visible) {
      if (m->face == face)
        marks.push_back(m);
    }
    int rows = 0, cols = 0;
    for (const CubeMark* m : marks) {
      rows = std::max(rows, m->row + 1);
      cols = std::max(cols, m->col + 1);
    }
    std::vector<IdentifiedMark> out;
    if (static_cast<int>(face_points.size()) != rows * cols)
      return out;
    std::sort(face_points.begin(), face_points.end(),
              [](const cv::Point2d& a, const cv::Point2d& b) { return a.y < b.y; });
    for (int r = 0; r < rows; ++r) {
      std::sort(face_points.begin() + r * cols, face_points.begin() + (r + 1) * cols,
                [](const cv::Point2d& a, const cv::Point2d& b) { return a.x < b.x; });
      for (int c = 0; c < cols; ++c) {
        for (const CubeMark* m : marks) {
          if (m->row == r && m->col == c)
            out.push_back({m, face_points[r * cols + c]});
        }
      }
    }
    return out;
  };
  const std::vector<cv::Point2d> left(points.begin(), points.begin() + half);
  const std::vector<cv::Point2d> right(points.begin() + half, points.end());
  std::vector<IdentifiedMark> best;
  double best_rms = 1e18;
  double other_rms = 1e18;
  for (int order = 0; order < 2; ++order) {
    std::vector<IdentifiedMark> ids = grid(left, faces[order]);
    const std::vector<IdentifiedMark> more = grid(right, faces[1 - order]);
    ids.insert(ids.end(), more.begin(), more.end());
    if (ids.size() != visible.size())
      continue;
    std::vector<cv::Point3d> world;
    std::vector<cv::Point2d> pixels;
    for (const IdentifiedMark& m : ids) {
      world.emplace_back(m.mark->centre.x(), m.mark->centre.y(), m.mark->centre.z());
      pixels.push_back(m.pixel);
    }
    const double rms = directLinearTransform(world, pixels).rms_px;
    if (rms < best_rms) {
      other_rms = best_rms;
      best_rms = rms;
      best = ids;
    } else {
      other_rms = std::min(other_rms, rms);
    }
  }
  if (best.empty()) {
    throw CalibrationError(image_name + ": the marks do not form the cube's grids of " + faces[0] +
                           " and " + faces[1]);
  }
  constexpr double kMaxRms = 2.0;  // px: a projective camera fits correct marks far better
  if (best_rms > kMaxRms || other_rms < 3.0 * best_rms) {
    throw CalibrationError(image_name + ": ambiguous identification of faces " + faces[0] +
                           " and " + faces[1] + " (fit " + std::to_string(best_rms) +
                           " px, other assignment " + std::to_string(other_rms) + " px)");
  }
  return best;
}

}  // namespace bodybooth::calib
