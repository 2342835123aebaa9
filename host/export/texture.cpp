#include "host/export/texture.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/stitching/detail/blenders.hpp>
#include <stdexcept>

namespace bodybooth::exporter {
namespace {

using Vec3 = Eigen::Vector3d;

// Bilinear colour at a sub-pixel position; false outside the image or the (eroded) mask.
bool sample(const TextureView& view, const cv::Mat& inner, const Eigen::Vector2d& p,
            cv::Vec3f& out) {
  const double x = p.x(), y = p.y();
  if (!(x >= 0 && y >= 0 && x < view.colour.cols - 1 && y < view.colour.rows - 1))
    return false;
  if (inner.at<uint8_t>(static_cast<int>(std::lround(y)), static_cast<int>(std::lround(x))) == 0)
    return false;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const auto at = [&](int yy, int xx) { return cv::Vec3f(view.colour.at<cv::Vec3b>(yy, xx)); };
  out = (1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x0 + 1)) +
        fy * ((1 - fx) * at(y0 + 1, x0) + fx * at(y0 + 1, x0 + 1));
  return true;
}

// Silhouette edges mix the subject with the curtain, and grazing views land on them.
constexpr double kMinCosine = 0.2;  // ≈ 78° from the viewing direction
constexpr int kEdgeMarginPx = 4;    // samples stay this far inside the silhouette

cv::Mat innerMask(const TextureView& v) {
  cv::Mat inner;
  const int size = 2 * kEdgeMarginPx + 1;
  cv::erode(v.mask, inner, cv::getStructuringElement(cv::MORPH_ELLIPSE, {size, size}));
  return inner;
}

}  // namespace

void TextureOptions::check() const {
  if (!(texel_mm == 0 || (texel_mm >= 0.5 && texel_mm <= 50)))
    throw std::invalid_argument("texture options: texel_mm must be 0 (automatic) or in [0.5, 50]");
  if (max_px < 8 || max_px > 8192)
    throw std::invalid_argument("texture options: max_px must be in [8, 8192]");
  if (bands < 1 || bands > 8)
    throw std::invalid_argument("texture options: bands must be in [1, 8]");
}

std::vector<SegmentTexture> textureMeshes(const std::vector<Mesh>& meshes,
                                          const HumanoidFrame& frame, const TextureInput& in,
                                          const TextureOptions& options) {
  options.check();
  const cv::Mat inner_front = innerMask(in.front);
  const cv::Mat inner_side = innerMask(in.side);
  const cv::Mat inner_arms = innerMask(in.arms_side);
  // The front camera's pixel footprint at the humanoid root.
  const Vec3 root = frame.toWorld(Vec3(0, 1.0, 0));
  const double texel_m = options.texel_mm > 0
                             ? options.texel_mm / 1000
                             : in.front.camera->depth(root) / in.front.camera->k(0, 0);
  std::vector<SegmentTexture> out;
  for (const Mesh& m : meshes) {
    const bool arm = m.segment.ends_with("_upperarm") || m.segment.ends_with("_forearm") ||
                     m.segment.ends_with("_hand");
    const Eigen::Affine3d moved =
        arm ? in.arms_side_pose.at(m.segment.substr(0, 1)) : Eigen::Affine3d::Identity();
    const int w = m.ring_size + 1;
    auto vertex = [&](int i, int k) -> const Vec3& {
      return m.vertices[static_cast<size_t>(i * w + k)];
    };
    auto normal = [&](int i, int k) -> const Vec3& {
      return m.normals[static_cast<size_t>(i * w + k)];
    };
    // Texture height from the patch's proportions: length over circumference.
    double length = 0, around = 0;
    for (int i = 1; i < m.rings; ++i)
      length += (vertex(i, 0) - vertex(i - 1, 0)).norm();
    for (int k = 0; k < m.ring_size; ++k)
      around += (vertex(m.rings / 2, k + 1) - vertex(m.rings / 2, k)).norm();
    const int width =
        std::clamp(static_cast<int>(std::lround(around / texel_m)), 8, options.max_px);
    const int height =
        std::clamp(static_cast<int>(std::lround(length / texel_m)), 8, options.max_px);
    // Candidates: (view, its eroded mask, where the texel's point is for that view).
    struct Candidate {
      const TextureView* view;
      const cv::Mat* inner;
      Eigen::Affine3d to_view;
      bool first;  // belongs to the first texture image (the front view)
    };
    std::vector<Candidate> candidates;
    const Eigen::Affine3d id = Eigen::Affine3d::Identity();
    if (arm) {
      const std::string side_key = m.segment.substr(0, 1);
      candidates = {{&in.front, &inner_front, id, true},
                    {&in.front, &inner_front, in.coronal_mirror, true},
                    {&in.arms_side, &inner_arms, moved, false},
                    {&in.arms_side, &inner_arms, moved * in.arm_mirror.at(side_key), false}};
    } else {
      candidates = {{&in.front, &inner_front, id, true},
                    {&in.side, &inner_side, id, false},
                    {&in.side, &inner_side, in.sagittal_mirror, false}};
    }
    cv::Mat a(height, width, CV_8UC3, cv::Scalar::all(0)), b = a.clone();
    cv::Mat valid_a(height, width, CV_8UC1, cv::Scalar(0)), valid_b = valid_a.clone();
    cv::Mat take_a(height, width, CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < height; ++y) {
      const double gi = (m.rings - 1) * (y + 0.5) / height;
      const int i0 = std::min(static_cast<int>(gi), m.rings - 2);
      const double fi = gi - i0;
      for (int x = 0; x < width; ++x) {
        const double gk = m.ring_size * (x + 0.5) / width;
        const int k0 = std::min(static_cast<int>(gk), m.ring_size - 1);
        const double fk = gk - k0;
        const Vec3 ph = (1 - fi) * ((1 - fk) * vertex(i0, k0) + fk * vertex(i0, k0 + 1)) +
                        fi * ((1 - fk) * vertex(i0 + 1, k0) + fk * vertex(i0 + 1, k0 + 1));
        const Vec3 nh = ((1 - fi) * ((1 - fk) * normal(i0, k0) + fk * normal(i0, k0 + 1)) +
                         fi * ((1 - fk) * normal(i0 + 1, k0) + fk * normal(i0 + 1, k0 + 1)))
                            .normalized();
        const Vec3 p = frame.toWorld(ph);
        const Vec3 n = frame.r * nh;
        double best[2] = {-2, -2};
        for (const Candidate& c : candidates) {
          const Vec3 q = c.to_view * p;
          const Vec3 nq = (c.to_view.linear() * n).normalized();
          const double cosine = nq.dot((c.view->camera->centre() - q).normalized());
          const int slot = c.first ? 0 : 1;
          // A surface turned away from the camera (or seen at a grazing angle) is not seen.
          if (cosine <= std::max(best[slot], kMinCosine))
            continue;
          cv::Vec3f colour;
          if (!sample(*c.view, *c.inner, c.view->camera->project(q), colour))
            continue;
          best[slot] = cosine;
          (c.first ? a : b).at<cv::Vec3b>(y, x) = cv::Vec3b(colour);
          (c.first ? valid_a : valid_b).at<uint8_t>(y, x) = 255;
        }
        if (best[0] > -2 && best[0] >= best[1])
          take_a.at<uint8_t>(y, x) = 255;
      }
    }
    // Complete both images before blending, so that the pyramids see colour everywhere:
    // each from the other where it has nothing, then what neither has by inpainting.
    b.copyTo(a, valid_a == 0);
    a.copyTo(b, valid_b == 0);
    // What no view sees (the back) takes the mean colour of its ring's seen texels.
    const cv::Mat hole = (valid_a == 0) & (valid_b == 0);
    // A ring nobody sees at all (a fingertip edge-on) copies the nearest ring that is seen.
    if (cv::countNonZero(hole) > 0) {
      std::vector<int> seen_rows;
      for (int y = 0; y < height; ++y) {
        const cv::Mat seen = hole.row(y) == 0;
        if (cv::countNonZero(seen) == 0)
          continue;
        seen_rows.push_back(y);
        const cv::Scalar mean = cv::mean(a.row(y), seen);
        a.row(y).setTo(mean, hole.row(y));
        b.row(y).setTo(mean, hole.row(y));
      }
      for (int y = 0; y < height && !seen_rows.empty(); ++y) {
        const auto nearest =
            std::min_element(seen_rows.begin(), seen_rows.end(),
                             [&](int p, int q) { return std::abs(p - y) < std::abs(q - y); });
        if (*nearest != y && cv::countNonZero(hole.row(y)) == width) {
          a.row(*nearest).copyTo(a.row(y));
          b.row(*nearest).copyTo(b.row(y));
        }
      }
    }
    cv::Mat fused = a;
    const cv::Mat mask_a = take_a, mask_b = take_a == 0;
    if (cv::countNonZero(mask_a) > 0 && cv::countNonZero(mask_b) > 0) {
      cv::Mat a16, b16, blended, blended_mask;
      a.convertTo(a16, CV_16SC3);
      b.convertTo(b16, CV_16SC3);
      cv::detail::MultiBandBlender blender(false, options.bands);
      blender.prepare(cv::Rect(0, 0, width, height));
      blender.feed(a16, mask_a, {0, 0});
      blender.feed(b16, mask_b, {0, 0});
      blender.blend(blended, blended_mask);
      blended.convertTo(fused, CV_8UC3);
    } else if (cv::countNonZero(mask_b) > 0) {
      fused = b;
    }
    out.push_back({m.segment, fused});
  }
  return out;
}

}  // namespace bodybooth::exporter
