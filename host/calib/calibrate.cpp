#include "host/calib/calibrate.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/image/image_file.hpp"

namespace bodybooth::calib {
namespace {

Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) *= -1;
    r = u * svd.matrixV().transpose();
  }
  return r;
}

struct Refined {
  Eigen::Matrix3d k;
  std::vector<double> dist;
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  double rms;
};

Refined refine(const std::vector<cv::Point3d>& world, const std::vector<cv::Point2d>& pixels,
               cv::Size size, const cv::Matx33d& k_guess, int extra_flags) {
  std::vector<std::vector<cv::Point3f>> object(1);
  std::vector<std::vector<cv::Point2f>> image(1);
  for (size_t i = 0; i < world.size(); ++i) {
    object[0].emplace_back(cv::Point3d(world[i]));
    image[0].emplace_back(cv::Point2d(pixels[i]));
  }
  cv::Mat k(k_guess);
  cv::Mat dist = cv::Mat::zeros(1, 5, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  const int flags = cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_ASPECT_RATIO |
                    cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | extra_flags;
  const double rms = cv::calibrateCamera(
      object, image, size, k, dist, rvecs, tvecs, flags,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-12));
  Refined out;
  cv::Mat rm;
  cv::Rodrigues(rvecs[0], rm);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      out.k(i, j) = k.at<double>(i, j);
      out.r(i, j) = rm.at<double>(i, j);
    }
    out.t(i) = tvecs[0].at<double>(i);
  }
  for (int i = 0; i < 5; ++i)
    out.dist.push_back(dist.at<double>(i));
  out.rms = rms;
  return out;
}

}  // namespace

TsaiLinear tsaiLinear(const std::vector<cv::Point3d>& world, const std::vector<cv::Point2d>& pixels,
                      cv::Point2d principal) {
  const size_t n = world.size();
  if (n < 7) {
    throw CalibrationError("Tsai's linear stage needs at least 7 marks, got " + std::to_string(n));
  }
  // Radial alignment constraint: y_d (sx r1·X + sx Tx) = x_d (r2·X + Ty), divided by Ty:
  // seven unknowns a = (sx r1/Ty, sx Tx/Ty, r2/Ty).
  Eigen::MatrixXd a(n, 7);
  Eigen::VectorXd b(n);
  for (size_t i = 0; i < n; ++i) {
    const double xd = pixels[i].x - principal.x;
    const double yd = pixels[i].y - principal.y;
    const Eigen::Vector3d x(world[i].x, world[i].y, world[i].z);
    a.row(i) << yd * x.transpose(), yd, -xd * x.transpose();
    b(i) = xd;
  }
  const Eigen::VectorXd s = a.colPivHouseholderQr().solve(b);
  const double norm_r2 = s.segment<3>(4).norm();
  if (!(norm_r2 > 0) || !std::isfinite(norm_r2)) {
    throw CalibrationError("Tsai's linear stage: degenerate marks (coplanar or collinear?)");
  }
  double ty = 1.0 / norm_r2;
  const double sx = ty * s.segment<3>(0).norm();
  // The sign of Ty: the mark farthest from the principal point must project on its side.
  size_t far = 0;
  for (size_t i = 1; i < n; ++i) {
    if (std::hypot(pixels[i].x - principal.x, pixels[i].y - principal.y) >
        std::hypot(pixels[far].x - principal.x, pixels[far].y - principal.y)) {
      far = i;
    }
  }
  auto rows = [&](double ty_signed, Eigen::Vector3d& r1, Eigen::Vector3d& r2, double& tx) {
    r1 = s.segment<3>(0) * ty_signed / sx;
    tx = s(3) * ty_signed / sx;
    r2 = s.segment<3>(4) * ty_signed;
  };
  Eigen::Vector3d r1, r2;
  double tx = 0;
  rows(ty, r1, r2, tx);
  const Eigen::Vector3d xf(world[far].x, world[far].y, world[far].z);
  if ((r1.dot(xf) + tx) * (pixels[far].x - principal.x) < 0 ||
      (r2.dot(xf) + ty) * (pixels[far].y - principal.y) < 0) {
    ty = -ty;
    rows(ty, r1, r2, tx);
  }
  Eigen::Matrix3d r;
  r.row(0) = r1.transpose();
  r.row(1) = r2.transpose();
  r.row(2) = r1.cross(r2).transpose();
  r = nearestRotation(r);
  // f and Tz: y_d (r3·X + Tz) = f (r2·X + Ty).
  Eigen::MatrixXd m(n, 2);
  Eigen::VectorXd c(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d x(world[i].x, world[i].y, world[i].z);
    const double yd = pixels[i].y - principal.y;
    m.row(i) << r.row(1).dot(x) + ty, -yd;
    c(i) = yd * r.row(2).dot(x);
  }
  Eigen::Vector2d ft = m.colPivHouseholderQr().solve(c);
  TsaiLinear out;
  if (ft(0) < 0) {
    // Tsai: the other handedness; flip the third axis's couplings.
    r(0, 2) = -r(0, 2);
    r(1, 2) = -r(1, 2);
    r(2, 0) = -r(2, 0);
    r(2, 1) = -r(2, 1);
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d x(world[i].x, world[i].y, world[i].z);
      const double yd = pixels[i].y - principal.y;
      m.row(i) << r.row(1).dot(x) + ty, -yd;
      c(i) = yd * r.row(2).dot(x);
    }
    ft = m.colPivHouseholderQr().solve(c);
  }
  out.f_px = ft(0);
  out.sx = sx;
  out.r = r;
  out.t = {tx, ty, ft(1)};
  return out;
}

CameraCalibration calibrateCamera(const std::string& camera,
                                  const std::vector<IdentifiedMark>& marks, cv::Size image_size) {
  std::vector<cv::Point3d> world;
  std::vector<cv::Point2d> pixels;
  for (const IdentifiedMark& m : marks) {
    world.emplace_back(m.mark->centre.x(), m.mark->centre.y(), m.mark->centre.z());
    pixels.push_back(m.pixel);
  }
  const cv::Point2d principal((image_size.width - 1) / 2.0, (image_size.height - 1) / 2.0);
  CameraCalibration cal;
  cal.camera = camera;
  cal.image_size = image_size;
  cal.linear = tsaiLinear(world, pixels, principal);
  const cv::Matx33d k_linear(cal.linear.f_px, 0, principal.x, 0, cal.linear.f_px, principal.y, 0, 0,
                             1);
  // κ1 is fitted only where the marks support it: the fit with κ1 must explain significantly
  // more than the fit without (F-test of one extra parameter at about the 1 % level). With one
  // small cube, a free κ1 otherwise trades against the focal length and distance.
  const Refined without_k1 =
      refine(world, pixels, image_size, k_linear, cv::CALIB_FIX_PRINCIPAL_POINT | cv::CALIB_FIX_K1);
  const Refined with_k1 =
      refine(world, pixels, image_size, k_linear, cv::CALIB_FIX_PRINCIPAL_POINT);
  const double residuals = 2.0 * static_cast<double>(world.size());
  const double dof = residuals - 8.0;  // f, κ1 and six pose parameters
  const double rss0 = without_k1.rms * without_k1.rms * residuals;
  const double rss1 = with_k1.rms * with_k1.rms * residuals;
  constexpr double kFCritical = 7.5;  // F(1, 20…100) at 99 %
  cal.k1_significant = rss1 > 0 && (rss0 - rss1) / (rss1 / dof) > kFCritical;
  const Refined& refined = cal.k1_significant ? with_k1 : without_k1;
  cal.k = refined.k;
  cal.distortion = refined.dist;
  cal.r = refined.r;
  cal.t = refined.t;
  cal.p.leftCols<3>() = cal.r;
  cal.p.col(3) = cal.t;
  cal.p = cal.k * cal.p;
  cal.centre_world = -cal.r.transpose() * cal.t;
  cal.rms_px = refined.rms;
  // Per-mark residuals with the refined model (distortion included).
  std::vector<cv::Point3d> object(world.begin(), world.end());
  std::vector<cv::Point2d> projected;
  cv::Mat rvec;
  cv::Mat rm(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      rm.at<double>(i, j) = cal.r(i, j);
  cv::Rodrigues(rm, rvec);
  const cv::Vec3d tvec(cal.t.x(), cal.t.y(), cal.t.z());
  const cv::Matx33d kcv(cal.k(0, 0), cal.k(0, 1), cal.k(0, 2), cal.k(1, 0), cal.k(1, 1),
                        cal.k(1, 2), cal.k(2, 0), cal.k(2, 1), cal.k(2, 2));
  cv::projectPoints(object, rvec, tvec, kcv, cal.distortion, projected);
  for (size_t i = 0; i < marks.size(); ++i) {
    cal.residuals.push_back({marks[i].mark->id, marks[i].mark->name, pixels[i].x - projected[i].x,
                             pixels[i].y - projected[i].y, pixels[i]});
  }
  // Cross-check: OpenCV from its own linear start (DLT, decomposed), principal point free.
  const DltResult dlt = directLinearTransform(world, pixels);
  cv::Matx33d k_dlt, r_dlt;
  cv::Vec4d c_dlt;
  cv::decomposeProjectionMatrix(dlt.p, k_dlt, r_dlt, c_dlt);
  k_dlt *= 1.0 / k_dlt(2, 2);
  k_dlt(0, 1) = 0.0;
  const Refined check = refine(world, pixels, image_size, k_dlt, 0);
  cal.opencv_f_px = check.k(0, 0);
  cal.opencv_centre_world = -check.r.transpose() * check.t;
  cal.opencv_rms_px = check.rms;
  return cal;
}

CameraCalibration calibrateFromImage(const Cube& cube, const std::string& camera,
                                     const std::filesystem::path& image_path) {
  cv::Mat image;
  try {
    image = image::readImage(image_path);
  } catch (const image::ImageFileError& e) {
    throw CalibrationError(e.what());
  }
  const auto detected = detectMarks(image, MarkOptions{}, image_path.string());
  const auto marks = identifyMarks(detected, cube, camera, image_path.string());
  return calibrateCamera(camera, marks, image.size());
}

std::string camerasJson(const std::vector<CameraCalibration>& cameras) {
  using nlohmann::json;
  auto matrix = [](const auto& m) {
    json rows = json::array();
    for (int i = 0; i < m.rows(); ++i) {
      json row = json::array();
      for (int j = 0; j < m.cols(); ++j)
        row.push_back(m(i, j));
      rows.push_back(row);
    }
    return rows;
  };
  json out;
  out["schema"] = "bodybooth.cameras/1";
  out["frame"] =
      "world: metres, Z up, origin and axes from the cube marks; camera: x right, "
      "y down, z forward; s [u v 1] = K (R X + t)";
  json cams = json::object();
  for (const CameraCalibration& c : cameras) {
    json j;
    j["K"] = matrix(c.k);
    j["distortion"] = c.distortion;
    j["R"] = matrix(c.r);
    j["t"] = {c.t.x(), c.t.y(), c.t.z()};
    j["P"] = matrix(c.p);
    j["image_size"] = {c.image_size.width, c.image_size.height};
    j["centre_world"] = {c.centre_world.x(), c.centre_world.y(), c.centre_world.z()};
    j["rms_px"] = c.rms_px;
    j["k1_fitted"] = c.k1_significant;
    json residuals = json::array();
    for (const MarkResidual& r : c.residuals) {
      residuals.push_back({{"id", r.id},
                           {"name", r.name},
                           {"du", r.du},
                           {"dv", r.dv},
                           {"u", r.observed.x},
                           {"v", r.observed.y}});
    }
    j["residuals_px"] = residuals;
    j["linear_stage"] = {{"method",
                          "Tsai non-coplanar (radial alignment), principal point at "
                          "the image centre"},
                         {"f_px", c.linear.f_px},
                         {"sx", c.linear.sx},
                         {"t", {c.linear.t.x(), c.linear.t.y(), c.linear.t.z()}}};
    j["opencv_check"] = {
        {"method", "cv::calibrateCamera from a DLT start, principal point free"},
        {"f_px", c.opencv_f_px},
        {"centre_world",
         {c.opencv_centre_world.x(), c.opencv_centre_world.y(), c.opencv_centre_world.z()}},
        {"rms_px", c.opencv_rms_px}};
    cams[c.camera] = j;
  }
  out["cameras"] = cams;
  return out.dump(2) + "\n";
}

cv::Mat drawMarks(const cv::Mat& image, const CameraCalibration& c) {
  constexpr double kResidualScale = 100.0;
  constexpr double kGoodPx = 0.5;
  constexpr double kZoom = 2.0;
  // The cube's part of the image, with as much again around the marks, so they can be read.
  cv::Rect2d box;
  for (const MarkResidual& r : c.residuals) {
    const cv::Rect2d at(r.observed, cv::Size2d(1, 1));
    box = box.area() == 0 ? at : (box | at);
  }
  box = cv::Rect2d(box.x - box.width / 2, box.y - box.height / 2, 2 * box.width, 2 * box.height);
  cv::Rect crop = cv::Rect(box) & cv::Rect(0, 0, image.cols, image.rows);
  if (crop.area() == 0)
    crop = cv::Rect(0, 0, image.cols, image.rows);
  cv::Mat out;
  cv::resize(image(crop), out, {}, kZoom, kZoom, cv::INTER_CUBIC);
  const cv::Point2d origin(crop.tl());
  const double scale = std::max(1.0, out.cols / 960.0);  // lines and text readable when shrunk
  const int thick = static_cast<int>(std::lround(2 * scale));
  for (const MarkResidual& r : c.residuals) {
    const cv::Scalar colour =
        std::hypot(r.du, r.dv) < kGoodPx ? cv::Scalar(60, 200, 60) : cv::Scalar(40, 40, 230);
    const cv::Point2d at = (r.observed - origin) * kZoom;
    cv::circle(out, at, static_cast<int>(8 * scale), colour, thick, cv::LINE_AA);
    cv::line(out, at, at + cv::Point2d(r.du, r.dv) * kResidualScale * kZoom, colour, thick,
             cv::LINE_AA);
    cv::putText(out, r.name, at + cv::Point2d(10 * scale, -10 * scale), cv::FONT_HERSHEY_SIMPLEX,
                0.45 * scale, colour, std::max(1, thick / 2), cv::LINE_AA);
  }
  char caption[128];
  std::snprintf(caption, sizeof caption, "%s camera: %zu marks, RMS %.3f px (residuals x100)",
                c.camera.c_str(), c.residuals.size(), c.rms_px);
  cv::putText(out, caption, {static_cast<int>(12 * scale), static_cast<int>(30 * scale)},
              cv::FONT_HERSHEY_SIMPLEX, 0.7 * scale, cv::Scalar(255, 255, 255), std::max(1, thick),
              cv::LINE_AA);
  return out;
}

}  // namespace bodybooth::calib
