#include "host/recon/slices.hpp"

#include <cmath>
#include <sstream>

namespace bodybooth::recon {
namespace {

using camera::Camera;

bool inside(const cv::Mat& mask, const Vec2& q) {
  const long x = std::lround(q.x());
  const long y = std::lround(q.y());
  if (x < 0 || y < 0 || x >= mask.cols || y >= mask.rows)
    return false;
  return mask.at<uint8_t>(static_cast<int>(y), static_cast<int>(x)) > 127;
}

// The control point of a front ray and the side ray through `q`: the middle of their
// shortest segment (2.1.15).
std::optional<Vec3> meet(const Camera::Ray& a, const Camera& cam, const Vec2& q) {
  const Camera::Ray b = cam.ray(q);
  const auto c = geom::closestPoints(a.origin, a.at(1.0), b.origin, b.at(1.0));
  if (!c)
    return std::nullopt;
  return c->midpoint();
}

// Walks a ray's image in another view (the epipolar line, lens distortion included) and
// finds where it enters and leaves that view's silhouette.
struct Crossing {
  double enter = 0;  // ray parameters, metres from the ray's origin
  double leave = 0;
};
std::optional<Crossing> crossSilhouette(const Camera::Ray& ray, const Camera& other,
                                        const cv::Mat& mask, double s0, double s1) {
  // About one pixel per step in the other view.
  const double pixels_per_m = (other.project(ray.at(0.5 * (s0 + s1)) + 0.01 * ray.direction) -
                               other.project(ray.at(0.5 * (s0 + s1))))
                                  .norm() /
                              0.01;
  if (!(pixels_per_m > 1e-3))
    return std::nullopt;  // the ray points at the other camera: its image is one point
  const double step = 1.0 / pixels_per_m;
  auto in = [&](double s) { return inside(mask, other.project(ray.at(s))); };
  auto refine = [&](double out_s, double in_s) {
    for (int i = 0; i < 24; ++i) {
      const double mid = 0.5 * (out_s + in_s);
      (in(mid) ? in_s : out_s) = mid;
    }
    return 0.5 * (out_s + in_s);
  };
  std::optional<double> enter;
  double leave = 0;
  bool was_in = in(s0);
  if (was_in)
    return std::nullopt;  // the silhouette reaches past the search range
  for (double s = s0 + step; s <= s1; s += step) {
    const bool now_in = in(s);
    if (now_in && !was_in && !enter)
      enter = refine(s - step, s);
    if (!now_in && was_in)
      leave = refine(s, s - step);
    was_in = now_in;
  }
  if (!enter || was_in)
    return std::nullopt;
  return Crossing{*enter, leave};
}

// The parameter of the ray point that the other camera sees in image column `column`.
std::optional<double> atColumn(const Camera::Ray& ray, const Camera& other, double column,
                               double s0, double s1) {
  auto f = [&](double s) { return other.project(ray.at(s)).x() - column; };
  double f0 = f(s0);
  const double f1 = f(s1);
  if (f0 * f1 > 0)
    return std::nullopt;
  for (int i = 0; i < 50; ++i) {
    const double mid = 0.5 * (s0 + s1);
    const double fm = f(mid);
    if ((fm < 0) == (f0 < 0)) {
      s0 = mid;
      f0 = fm;
    } else {
      s1 = mid;
    }
  }
  return 0.5 * (s0 + s1);
}

std::string where(const std::string& part, const char* kind, double coord) {
  std::ostringstream s;
  s << part << ": " << kind << " " << coord;
  return s.str();
}

Slice makeSlice(double coord, const std::array<Vec3, 4>& corners, const SectionOptions& section,
                double exponent) {
  return {coord, corners, crossSection(corners, section.model, exponent, section.points_per_ring)};
}

// Keeps the slices that worked; a run of failures wider than `max_gap` (or more than a
// quarter of all slices failing) fails the part, naming the first failure.
std::vector<Slice> accept(std::vector<Slice> good, const std::vector<std::string>& failures,
                          const std::vector<double>& failed_at, double max_gap, double step,
                          const std::string& part, size_t total) {
  if (good.size() < 2) {
    throw SliceError(part + ": fewer than two slices could be reconstructed" +
                     (failures.empty() ? std::string() : " (" + failures.front() + ")"));
  }
  if (failures.size() * 4 > total) {
    throw SliceError(part + ": " + std::to_string(failures.size()) + " of " +
                     std::to_string(total) + " slices failed; first: " + failures.front());
  }
  for (size_t i = 1; i < good.size(); ++i) {
    const double gap = std::abs(good[i].image_coord - good[i - 1].image_coord) - step;
    if (gap > max_gap) {
      for (size_t f = 0; f < failed_at.size(); ++f) {
        const double lo = std::min(good[i - 1].image_coord, good[i].image_coord);
        const double hi = std::max(good[i - 1].image_coord, good[i].image_coord);
        if (failed_at[f] > lo && failed_at[f] < hi) {
          throw SliceError(part + ": no slice for " + std::to_string(gap) +
                           " px; first failure: " + failures[f]);
        }
      }
    }
  }
  return good;
}

}  // namespace

std::optional<std::pair<double, double>> runEdges(const cv::Mat& mask, int line, double at,
                                                  bool column, double reach) {
  const int length = column ? mask.rows : mask.cols;
  if (line < 0 || line >= (column ? mask.cols : mask.rows))
    return std::nullopt;
  auto on = [&](int i) {
    return (column ? mask.at<uint8_t>(i, line) : mask.at<uint8_t>(line, i)) > 127;
  };
  const int centre = static_cast<int>(std::lround(at));
  int seed = -1;
  for (int d = 0; d <= static_cast<int>(reach) && seed < 0; ++d) {
    for (int i : {centre - d, centre + d}) {
      if (i >= 0 && i < length && on(i)) {
        seed = i;
        break;
      }
    }
  }
  if (seed < 0)
    return std::nullopt;
  int lo = seed, hi = seed;
  while (lo > 0 && on(lo - 1))
    --lo;
  while (hi + 1 < length && on(hi + 1))
    ++hi;
  return std::pair{lo - 0.5, hi + 0.5};
}

void smoothSlices(std::vector<Slice>& slices, int radius, const SectionOptions& section,
                  double exponent) {
  if (radius <= 0 || slices.size() < 3)
    return;
  const int n = static_cast<int>(slices.size());
  // The usual spacing: a larger step between two slices is a gap the average must not span.
  std::vector<double> steps;
  for (int i = 1; i < n; ++i)
    steps.push_back(std::abs(slices[static_cast<size_t>(i)].image_coord -
                             slices[static_cast<size_t>(i - 1)].image_coord));
  std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
  const double step = steps[steps.size() / 2];
  std::vector<std::array<Vec3, 4>> smoothed(slices.size());
  for (int i = 0; i < n; ++i) {
    std::array<Vec3, 4> sum{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
    double weights = 0;
    for (int d = -radius; d <= radius; ++d) {
      const int j = i + d;
      if (j < 0 || j >= n)
        continue;
      const double span = std::abs(slices[static_cast<size_t>(j)].image_coord -
                                   slices[static_cast<size_t>(i)].image_coord);
      if (span > 1.5 * step * std::abs(d))
        continue;
      const double w = radius + 1 - std::abs(d);
      for (int c = 0; c < 4; ++c)
        sum[static_cast<size_t>(c)] +=
            w * slices[static_cast<size_t>(j)].corners[static_cast<size_t>(c)];
      weights += w;
    }
    for (int c = 0; c < 4; ++c)
      smoothed[static_cast<size_t>(i)][static_cast<size_t>(c)] =
          sum[static_cast<size_t>(c)] / weights;
  }
  for (int i = 0; i < n; ++i) {
    Slice& s = slices[static_cast<size_t>(i)];
    s.corners = smoothed[static_cast<size_t>(i)];
    s.ring = crossSection(s.corners, section.model, exponent, section.points_per_ring);
  }
}

std::vector<Slice> sliceHorizontally(const HorizontalSlicing& in, const SectionOptions& section,
                                     double exponent, const std::string& part) {
  const Camera& front = *in.front;
  const Camera& side = *in.side;
  std::vector<Slice> good;
  std::vector<std::string> failures;
  std::vector<double> failed_at;
  size_t total = 0;
  for (double row = in.first_row; row <= in.last_row + 1e-9; row += in.step_px) {
    ++total;
    auto fail = [&](const std::string& reason) {
      failures.push_back(where(part, "row", row) + ": " + reason);
      failed_at.push_back(row);
    };
    auto edges =
        runEdges(*in.front_mask, static_cast<int>(std::lround(row)), in.centre_column, false);
    if (!edges) {
      fail("the front silhouette is empty at the body's centre column");
      continue;
    }
    if (in.clip_left && row < in.clip_left->until_row)
      edges->first = std::max(edges->first, in.clip_left->column);
    if (in.clip_right && row < in.clip_right->until_row)
      edges->second = std::min(edges->second, in.clip_right->column);
    if (edges->second - edges->first < 2) {
      fail("the front slice is narrower than 2 px");
      continue;
    }
    const Camera::Ray left = front.ray({edges->first, row});    // subject's right
    const Camera::Ray right = front.ray({edges->second, row});  // subject's left
    auto range = [&](const Camera::Ray& r) {
      const double s = (in.axis_point - r.origin).dot(r.direction);
      return std::pair{s - in.search_m, s + in.search_m};
    };
    const auto [l0, l1] = range(left);
    const auto [r0, r1] = range(right);
    // The edge nearer the side camera is the one whose corner the side camera always sees.
    const bool left_near = (left.at(0.5 * (l0 + l1)) - side.centre()).norm() <
                           (right.at(0.5 * (r0 + r1)) - side.centre()).norm();
    const Camera::Ray& near = left_near ? left : right;
    const Camera::Ray& far = left_near ? right : left;
    const auto [n0, n1] = left_near ? std::pair{l0, l1} : std::pair{r0, r1};
    const auto [f0, f1] = left_near ? std::pair{r0, r1} : std::pair{l0, l1};
    const auto near_cross = crossSilhouette(near, side, *in.side_mask, n0, n1);
    if (!near_cross) {
      fail("the epipolar line of the front edge does not cross the side silhouette");
      continue;
    }
    const Vec3 p_near_front = near.at(near_cross->enter);
    const Vec2 q_front = side.project(p_near_front);
    std::optional<Vec3> near_front, far_front, far_back, near_back;
    near_front = meet(near, side, q_front);
    if (in.correction) {
      const auto back = runEdges(*in.side_mask, static_cast<int>(std::lround(q_front.y())),
                                 q_front.x(), false, 2);
      if (!back) {
        fail("the side silhouette has no run where the epipolar line enters it");
        continue;
      }
      const double back_column =
          std::abs(back->first - q_front.x()) > std::abs(back->second - q_front.x()) ? back->first
                                                                                     : back->second;
      const auto s_far_front = atColumn(far, side, q_front.x(), f0, f1);
      const auto s_near_back = atColumn(near, side, back_column, n0, n1);
      const auto s_far_back = atColumn(far, side, back_column, f0, f1);
      if (!s_far_front || !s_near_back || !s_far_back) {
        fail("a front ray never reaches the side silhouette's tangent column");
        continue;
      }
      far_front = meet(far, side, side.project(far.at(*s_far_front)));
      near_back = meet(near, side, side.project(near.at(*s_near_back)));
      far_back = meet(far, side, side.project(far.at(*s_far_back)));
    } else {
      const auto far_cross = crossSilhouette(far, side, *in.side_mask, f0, f1);
      if (!far_cross) {
        fail("the epipolar line of the far front edge does not cross the side silhouette");
        continue;
      }
      far_front = meet(far, side, side.project(far.at(far_cross->enter)));
      near_back = meet(near, side, side.project(near.at(near_cross->leave)));
      far_back = meet(far, side, side.project(far.at(far_cross->leave)));
    }
    if (!near_front || !far_front || !near_back || !far_back) {
      fail("a front ray is parallel to its side ray");
      continue;
    }
    // Right-front, left-front, left-back, right-back.
    const Vec3 right_front = left_near ? *near_front : *far_front;
    const Vec3 left_front = left_near ? *far_front : *near_front;
    const Vec3 left_back = left_near ? *far_back : *near_back;
    const Vec3 right_back = left_near ? *near_back : *far_back;
    if ((left_front - right_front).norm() < 1e-4 || (right_back - right_front).norm() < 1e-4) {
      fail("the slice degenerates to a line");
      continue;
    }
    good.push_back(
        makeSlice(row, {right_front, left_front, left_back, right_back}, section, exponent));
  }
  return accept(std::move(good), failures, failed_at, in.max_gap_px, in.step_px, part, total);
}

std::vector<Slice> sliceVertically(const VerticalSlicing& in, const SectionOptions& section,
                                   double exponent, const std::string& part) {
  const Camera& cam = *in.camera;
  const geom::Plane& mid = in.mid_plane;
  auto axisRow = [](const Vec2& a, const Vec2& b, double x) {
    if (std::abs(b.x() - a.x()) < 1e-9)
      return a.y();
    return a.y() + (b.y() - a.y()) * (x - a.x()) / (b.x() - a.x());
  };
  auto onPlane = [&](const Vec2& pixel, const geom::Plane& plane) -> std::optional<Vec3> {
    const Camera::Ray r = cam.ray(pixel);
    const auto hit = geom::intersectLinePlane(plane, r.origin, r.at(1.0));
    if (!hit || hit->u <= 0)
      return std::nullopt;
    return hit->point;
  };
  std::vector<Slice> good;
  std::vector<std::string> failures;
  std::vector<double> failed_at;
  size_t total = 0;
  const double lo = std::min(in.first_column, in.last_column);
  const double hi = std::max(in.first_column, in.last_column);
  for (double col = lo; col <= hi + 1e-9; col += in.step_px) {
    ++total;
    auto fail = [&](const std::string& reason) {
      failures.push_back(where(part, "column", col) + ": " + reason);
      failed_at.push_back(col);
    };
    const auto top_bottom = runEdges(*in.front_mask, static_cast<int>(std::lround(col)),
                                     axisRow(in.front_root, in.front_tip, col), true);
    // 6.3.1–6.3.2: the arms-side column at the same distance from the fingertip.
    const double side_col = in.side_tip.x() + (col - in.front_tip.x());
    const auto depth = runEdges(*in.side_mask, static_cast<int>(std::lround(side_col)),
                                axisRow(in.side_root, in.side_tip, side_col), true);
    if (!top_bottom || !depth) {
      fail(!top_bottom ? "the front silhouette has no arm at this column"
                       : "the arms-side silhouette has no arm at the aligned column");
      continue;
    }
    const auto p3 = onPlane({side_col, depth->first}, mid);
    const auto p4 = onPlane({side_col, depth->second}, mid);
    const auto m = onPlane({side_col, 0.5 * (depth->first + depth->second)}, mid);
    if (!p3 || !p4 || !m) {
      fail("a viewing ray is parallel to the mid-plane");
      continue;
    }
    const geom::Plane forward{mid.n, mid.d + (*m - *p3).norm()};
    const geom::Plane backward{mid.n, mid.d - (*m - *p4).norm()};
    const Vec2 p1(col, top_bottom->first);
    const Vec2 p2(col, top_bottom->second);
    const auto c1 = onPlane(p1, forward);
    const auto c2 = onPlane(p1, backward);
    const auto c3 = onPlane(p2, backward);
    const auto c4 = onPlane(p2, forward);
    if (!c1 || !c2 || !c3 || !c4) {
      fail("a viewing ray is parallel to an offset plane");
      continue;
    }
    good.push_back(makeSlice(col, {*c1, *c2, *c3, *c4}, section, exponent));
  }
  return accept(std::move(good), failures, failed_at, in.max_gap_px, in.step_px, part, total);
}

namespace {

// The point of a polyline (ordered top to bottom) at height z; beyond its ends, the end's
// horizontal position at that height.
Vec3 axisAt(const std::vector<Vec3>& axis, double z) {
  if (z >= axis.front().z())
    return {axis.front().x(), axis.front().y(), z};
  for (size_t i = 1; i < axis.size(); ++i) {
    const Vec3& a = axis[i - 1];
    const Vec3& b = axis[i];
    if (z >= b.z()) {
      const double t = a.z() == b.z() ? 0.0 : (a.z() - z) / (a.z() - b.z());
      return a + t * (b - a);
    }
  }
  return {axis.back().x(), axis.back().y(), z};
}

// The horizontal unit vector from a camera towards a point.
Vec3 horizontalFrom(const Camera& cam, const Vec3& p) {
  Vec3 d = p - cam.centre();
  d.z() = 0;
  return d.normalized();
}

}  // namespace

std::vector<Slice> sliceLeg(const LegSlicing& in, const SectionOptions& section, double exponent,
                            const std::string& part) {
  if (in.axis.empty() || in.other_axis.empty() || !(in.top_z > in.bottom_z) || !(in.step_m > 0)) {
    throw SliceError(part + ": no leg axis or an empty height range");
  }
  const Camera& front = *in.front;
  const Camera& side = *in.side;
  std::vector<Slice> good;
  std::vector<std::string> failures;
  std::vector<double> failed_at;
  size_t total = 0;
  const int count = static_cast<int>(std::floor((in.top_z - in.bottom_z) / in.step_m + 1e-9));
  for (int i = 0; i <= count; ++i) {
    const double z = in.top_z - i * in.step_m;
    ++total;
    const double mm = 1000 * z;
    auto fail = [&](const std::string& reason) {
      failures.push_back(where(part, "height (mm)", mm) + ": " + reason);
      failed_at.push_back(mm);
    };
    const Vec3 c = axisAt(in.axis, z);
    const Vec3 along_front = horizontalFrom(front, c);  // the front camera's depth direction
    const Vec3 along_side = horizontalFrom(side, c);    // the side camera's
    // The front view: this leg's run in the row of its axis point, cut where the legs part.
    const Vec2 fc = front.project(c);
    const int front_row = static_cast<int>(std::lround(fc.y()));
    auto edges = runEdges(*in.front_mask, front_row, fc.x(), false);
    if (!edges) {
      fail("the front silhouette has no leg at the leg's axis");
      continue;
    }
    const double parting = front.project(0.5 * (c + axisAt(in.other_axis, z))).x();
    if (parting < fc.x())
      edges->first = std::max(edges->first, parting);
    else
      edges->second = std::min(edges->second, parting);
    // The side view. Its rows show the two legs at different heights (the farther leg's
    // point of a row is lower: at the knee about 7 cm in this booth), so a row's run may be
    // the other leg's calf behind this leg's knee. Both legs standing alike, each leg's cut
    // lies inside the outline's run in the row of its own axis point and inside the run in
    // the row where the other leg's axis point at the same height appears (each run taken on
    // the plane of the leg it shows there, as depths from that leg's axis): the tighter of
    // the two bounds each side.
    std::optional<double> front_t, back_t;  // along the front camera's depth, from the axis
    for (const Vec3& at : {c, axisAt(in.other_axis, z)}) {
      const Vec2 sc = side.project(at);
      const auto run =
          runEdges(*in.side_mask, static_cast<int>(std::lround(sc.y())), sc.x(), false);
      if (!run || run->second - run->first < 1)
        continue;
      const geom::Plane plane = geom::Plane::fromPointNormal(at, horizontalFrom(side, at));
      std::optional<double> t[2];
      for (int e = 0; e < 2; ++e) {
        const Camera::Ray r = side.ray({e == 0 ? run->first : run->second, sc.y()});
        if (const auto h = geom::intersectLinePlane(plane, r.origin, r.at(1.0)); h && h->u > 0)
          t[e] = (h->point - at).dot(along_front);
      }
      if (!t[0] || !t[1])
        continue;
      const double lo = std::min(*t[0], *t[1]), hi = std::max(*t[0], *t[1]);
      front_t = front_t ? std::max(*front_t, lo) : lo;
      back_t = back_t ? std::min(*back_t, hi) : hi;
    }
    if (!front_t || !back_t || *back_t - *front_t < 1e-3) {
      fail("the side silhouette has no leg at the leg's axis");
      continue;
    }
    if (edges->second - edges->first < 1) {
      fail("the front view's run is narrower than 1 px");
      continue;
    }
    // Each front edge's ray met with the vertical plane through the axis point that faces the
    // front camera: the tangent line's point there.
    auto hit = [&](const Vec2& pixel) -> std::optional<Vec3> {
      const Camera::Ray r = front.ray(pixel);
      const auto h = geom::intersectLinePlane(geom::Plane::fromPointNormal(c, along_front),
                                              r.origin, r.at(1.0));
      if (!h || h->u <= 0)
        return std::nullopt;
      return h->point;
    };
    const auto image_left = hit({edges->first, fc.y()});
    const auto image_right = hit({edges->second, fc.y()});
    if (!image_left || !image_right) {
      fail("a viewing ray is parallel to the leg's plane");
      continue;
    }
    // The four tangent lines in the plane z: the front view's along its depth direction, the
    // side view's along the side camera's. Corners where they cross.
    auto cross = [&](const Vec3& p, const Vec3& q) -> std::optional<Vec3> {
      // p + s·along_front = q + t·along_side in x, y.
      const double det = along_front.x() * -along_side.y() - along_front.y() * -along_side.x();
      if (std::abs(det) < 1e-6)
        return std::nullopt;
      const Vec3 d = q - p;
      const double s = (d.x() * -along_side.y() - d.y() * -along_side.x()) / det;
      const Vec3 corner = p + s * along_front;
      return Vec3(corner.x(), corner.y(), z);
    };
    // The subject faces the front camera: the image's left edge is the subject's right.
    const Vec3 leg_front = c + *front_t * along_front;
    const Vec3 leg_back = c + *back_t * along_front;
    const auto right_front = cross(*image_left, leg_front);
    const auto left_front = cross(*image_right, leg_front);
    const auto left_back = cross(*image_right, leg_back);
    const auto right_back = cross(*image_left, leg_back);
    if (!right_front || !left_front || !left_back || !right_back) {
      fail("the two cameras' directions are parallel at the leg");
      continue;
    }
    good.push_back(
        makeSlice(mm, {*right_front, *left_front, *left_back, *right_back}, section, exponent));
  }
  return accept(std::move(good), failures, failed_at, 1000 * in.max_gap_m, 1000 * in.step_m, part,
                total);
}

}  // namespace bodybooth::recon
