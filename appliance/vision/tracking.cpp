#include "appliance/vision/tracking.hpp"

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <queue>
#include <stdexcept>

#include "common/geometry/lines.hpp"

namespace bodybooth::vision {
namespace {

// Dijkstra over the 8-connected pixels of `region` from `start`; `cost(p)` scales each
// step's length. Returns distances (∞ outside) and predecessors (flat indices, −1 = none).
void minimalPaths(const cv::Mat& region, cv::Point start, const cv::Mat& weight, cv::Mat& dist,
                  std::vector<int>& pred) {
  const int w = region.cols, h = region.rows;
  dist = cv::Mat(h, w, CV_64F, cv::Scalar(std::numeric_limits<double>::infinity()));
  pred.assign(static_cast<size_t>(w * h), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist.at<double>(start) = 0;
  queue.emplace(0.0, start.y * w + start.x);
  static const int dx[] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int dy[] = {0, 0, 1, -1, 1, -1, 1, -1};
  while (!queue.empty()) {
    const auto [d, idx] = queue.top();
    queue.pop();
    const int x = idx % w, y = idx / w;
    if (d > dist.at<double>(y, x))
      continue;
    for (int k = 0; k < 8; ++k) {
      const int nx = x + dx[k], ny = y + dy[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h || region.at<uint8_t>(ny, nx) == 0)
        continue;
      const double step =
          (k < 4 ? 1.0 : std::numbers::sqrt2) * static_cast<double>(weight.at<float>(ny, nx));
      const double nd = d + step;
      if (nd < dist.at<double>(ny, nx)) {
        dist.at<double>(ny, nx) = nd;
        pred[static_cast<size_t>(ny * w + nx)] = idx;
        queue.emplace(nd, ny * w + nx);
      }
    }
  }
}

// The first point along `path` at Euclidean distance `r` from `from`, interpolated between
// the two path points that bracket it, searching from index `begin`.
std::optional<Vec2> atDistance(const std::vector<cv::Point>& path, size_t begin, const Vec2& from,
                               double r) {
  for (size_t i = std::max<size_t>(begin, 1); i < path.size(); ++i) {
    const Vec2 a(path[i - 1].x, path[i - 1].y), b(path[i].x, path[i].y);
    const double da = (a - from).norm(), db = (b - from).norm();
    if (db >= r && da < r) {
      return a + (r - da) / std::max(db - da, 1e-9) * (b - a);
    }
  }
  return std::nullopt;
}

// The first elbow estimate E' on the arm's skeleton `path` (from the shoulder): the first point
// at distance L_up from the shoulder. Where the skeleton cuts a sharp bend's inner side so
// closely that it never gets that far, the farthest point within a path of 1.15 L_up (an
// 8-connected path is up to 8 % longer than the line it follows), if that is at least
// `min_fraction` × L_up away. Sets `index`; nullopt otherwise (the skeleton ends first, or
// turns back too short: a foreshortened or hidden upper arm).
std::optional<Vec2> firstElbow(const std::vector<cv::Point>& path, const Vec2& shoulder,
                               double upper_px, double min_fraction, size_t& index) {
  constexpr double kMaxPathFraction = 1.15;
  double farthest = 0, walked = 0;
  size_t farthest_at = 0;
  for (size_t i = 1; i < path.size(); ++i) {
    const Vec2 a(path[i - 1].x, path[i - 1].y), b(path[i].x, path[i].y);
    const double da = (a - shoulder).norm(), db = (b - shoulder).norm();
    if (db >= upper_px && da < upper_px) {
      index = i;
      return a + (upper_px - da) / std::max(db - da, 1e-9) * (b - a);
    }
    if (db > farthest) {
      farthest = db;
      farthest_at = i;
    }
    walked += (b - a).norm();
    if (walked > kMaxPathFraction * upper_px) {
      if (farthest < min_fraction * upper_px)
        return std::nullopt;
      index = farthest_at;
      return Vec2(path[farthest_at].x, path[farthest_at].y);
    }
  }
  return std::nullopt;
}

struct Axis {
  Vec2 point, direction;
};

// A line fitted to `points` (at least 3; in path order), directed from `from` along them.
std::optional<Axis> fitAxis(const std::vector<cv::Point2f>& points, const Vec2& from) {
  if (points.size() < 3)
    return std::nullopt;
  cv::Vec4f f;
  cv::fitLine(points, f, cv::DIST_L2, 0, 0.01, 0.01);
  Vec2 direction(f[0], f[1]);
  if (direction.dot(Vec2(points.back().x, points.back().y) - from) < 0)
    direction = -direction;
  return Axis{Vec2(f[2], f[3]), direction};
}

// The forearm's axis: a line fitted to the skeleton points after `elbow_at` whose distance
// from the elbow estimate `e1` lies within [from, to] × L_low and at least end_margin × L_low
// short of the farthest the skeleton gets (the medial axis veers towards the corners of an
// end the arm's piece cuts off), at least kMinAxisSpan × L_low of them, directed away from
// the elbow.
constexpr double kMinAxisSpan = 0.3;
std::optional<Axis> forearmAxis(const std::vector<cv::Point>& skeleton, size_t elbow_at,
                                const Vec2& e1, double lower_px, const TrackOptions& options) {
  double reach = 0;
  for (size_t i = elbow_at; i < skeleton.size(); ++i)
    reach = std::max(reach, (Vec2(skeleton[i].x, skeleton[i].y) - e1).norm());
  const double to =
      std::min(options.forearm_axis_to * lower_px, reach - options.forearm_end_margin * lower_px);
  std::vector<cv::Point2f> points;
  double last = 0;
  for (size_t i = elbow_at; i < skeleton.size(); ++i) {
    const double d = (Vec2(skeleton[i].x, skeleton[i].y) - e1).norm();
    if (d > to)
      break;
    if (d >= options.forearm_axis_from * lower_px) {
      points.emplace_back(skeleton[i]);
      last = d;
    }
  }
  // A forearm mostly out of view (cut off, or pointing at the camera) gives no axis.
  if (last < (options.forearm_axis_from + kMinAxisSpan) * lower_px)
    return std::nullopt;
  return fitAxis(points, e1);
}

// The upper arm's axis: a line fitted to the skeleton points before `elbow_at` whose distance
// from the shoulder lies within [0.2, 0.7] × L_up (past the shoulder's junction with the
// torso, before the elbow's bend), directed away from the shoulder.
std::optional<Axis> upperArmAxis(const std::vector<cv::Point>& skeleton, size_t elbow_at,
                                 const ArmModel& arm) {
  std::vector<cv::Point2f> points;
  for (size_t i = 0; i < elbow_at && i < skeleton.size(); ++i) {
    const double d = (Vec2(skeleton[i].x, skeleton[i].y) - arm.shoulder).norm();
    if (d >= 0.2 * arm.upper_px && d <= 0.7 * arm.upper_px)
      points.emplace_back(skeleton[i]);
  }
  return fitAxis(points, arm.shoulder);
}

// Where `axis` meets the circle of `radius` about `centre`, the crossing nearer `near`;
// nullopt when it misses the circle.
std::optional<Vec2> onCircle(const Axis& axis, const Vec2& centre, double radius,
                             const Vec2& near) {
  const Vec2 q = axis.point - centre;
  const double b = q.dot(axis.direction);
  const double disc = b * b - (q.squaredNorm() - radius * radius);
  if (disc < 0)
    return std::nullopt;
  const Vec2 c1 = axis.point + (-b - std::sqrt(disc)) * axis.direction;
  const Vec2 c2 = axis.point + (-b + std::sqrt(disc)) * axis.direction;
  return (c1 - near).norm() <= (c2 - near).norm() ? c1 : c2;
}

// The bone's line under a limb's centre-line `axis`, `offset` px to its extensor side: palms
// forward, the side away from the one the limb turns to as it is raised.
Axis boneUnder(const Axis& axis, double offset, int outward) {
  const Vec2& d = axis.direction;
  const Vec2 flexor = outward > 0 ? Vec2(d.y(), -d.x()) : Vec2(-d.y(), d.x());
  return {axis.point - offset * flexor, d};
}

// Where two axes cross (2D line intersection, thesis 2.1.12–13); nullopt when they are
// parallel.
std::optional<Vec2> crossing(const Axis& a, const Axis& b) {
  const auto x =
      geom::intersectLines(a.point, a.point + a.direction, b.point, b.point + b.direction);
  if (!x)
    return std::nullopt;
  return Vec2(x->point.x(), x->point.y());
}

TrackedJoint lost(const std::string& why) {
  return {JointState::Lost, 0, 0, why};
}

// The arm's end: the farthest end of the arm's region (plain geodesic distance from the
// shoulder) within reach of the arm's length. An end is a pixel that no pixel of the square a
// hand length around it beats, so that a strip of the torso's side the region runs on into (a
// flank under the shoulder, the legs below it) has no end within reach, and the hand's tip is
// one. Without an end within reach, the farthest point there.
struct ArmEnd {
  cv::Point tip;        // in the region's pixels
  double distance = 0;  // geodesic, px
  // The region runs on past the end, by the end or from beyond the elbow: the hand touches
  // something (the body, a shadow on the curtain), so its end need not be the fingertip.
  bool hand_touches = false;
};

ArmEnd findArmEnd(const cv::Mat& geodesic, const std::vector<int>& pred, const ArmModel& arm,
                  const TrackOptions& options) {
  cv::Mat distance;  // float, −1 outside the region
  geodesic.convertTo(distance, CV_32F);
  distance.setTo(-1.0f, geodesic == std::numeric_limits<double>::infinity());
  const int r = std::max(1, static_cast<int>(std::lround(arm.hand_px)));
  cv::Mat peak;
  cv::dilate(distance, peak, cv::getStructuringElement(cv::MORPH_RECT, {2 * r + 1, 2 * r + 1}));
  const float reach_limit =
      static_cast<float>(options.max_reach_fraction * (arm.upper_px + arm.lower_px + arm.hand_px));
  float best_end = 0, best_within = 0, farthest = 0;
  cv::Point end, within, beyond;
  for (int y = 0; y < distance.rows; ++y) {
    const float* d = distance.ptr<float>(y);
    const float* m = peak.ptr<float>(y);
    for (int x = 0; x < distance.cols; ++x) {
      if (d[x] > farthest) {
        farthest = d[x];
        beyond = {x, y};
      }
      if (d[x] > reach_limit)
        continue;
      if (d[x] > best_within) {
        best_within = d[x];
        within = {x, y};
      }
      if (d[x] == m[x] && d[x] > best_end) {
        best_end = d[x];
        end = {x, y};
      }
    }
  }
  ArmEnd out;
  out.tip = best_end > 0 ? end : within;
  out.distance = best_end > 0 ? best_end : best_within;
  if (beyond == out.tip)
    return out;
  // The region runs on to its farthest point: the hand touches something if that path
  // passes by the end (within its window) or leaves the path to the end beyond the elbow.
  const int w = geodesic.cols;
  cv::Mat on_path(geodesic.size(), CV_8U, cv::Scalar(0));
  for (int idx = beyond.y * w + beyond.x; idx >= 0; idx = pred[static_cast<size_t>(idx)]) {
    const cv::Point p(idx % w, idx / w);
    on_path.at<uint8_t>(p) = 1;
    if (std::abs(p.x - out.tip.x) <= r && std::abs(p.y - out.tip.y) <= r)
      out.hand_touches = true;
  }
  int idx = out.tip.y * w + out.tip.x;
  while (idx >= 0 && !on_path.at<uint8_t>(idx / w, idx % w))
    idx = pred[static_cast<size_t>(idx)];
  if (idx >= 0 && geodesic.at<double>(idx / w, idx % w) > arm.upper_px)
    out.hand_touches = true;
  return out;
}

}  // namespace

void TrackOptions::check() const {
  if (!(shoulder_margin_px >= 0 && shoulder_margin_px <= 50))
    throw std::invalid_argument("track options: shoulder_margin_px must be in [0, 50]");
  if (!(min_hand_fraction > 0 && min_hand_fraction <= 1))
    throw std::invalid_argument("track options: min_hand_fraction must be in (0, 1]");
  if (!(max_hand_fraction >= 1 && max_hand_fraction <= 5))
    throw std::invalid_argument("track options: max_hand_fraction must be in [1, 5]");
  if (!(max_reach_fraction >= 1 && max_reach_fraction <= 3))
    throw std::invalid_argument("track options: max_reach_fraction must be in [1, 3]");
  if (!(min_upper_fraction > 0 && min_upper_fraction <= 1))
    throw std::invalid_argument("track options: min_upper_fraction must be in (0, 1]");
  if (!(max_elbow_cross_cos >= 0 && max_elbow_cross_cos <= 1))
    throw std::invalid_argument("track options: max_elbow_cross_cos must be in [0, 1]");
  if (!(max_unrefined_turn_deg >= 0 && max_unrefined_turn_deg <= 180))
    throw std::invalid_argument("track options: max_unrefined_turn_deg must be in [0, 180]");
  if (!(forearm_axis_from >= 0 && forearm_axis_from < forearm_axis_to && forearm_axis_to <= 1)) {
    throw std::invalid_argument(
        "track options: forearm_axis_from and forearm_axis_to must satisfy 0 ≤ from < to ≤ 1");
  }
  if (!(forearm_end_margin >= 0 && forearm_end_margin <= 0.5))
    throw std::invalid_argument("track options: forearm_end_margin must be in [0, 0.5]");
  if (!(max_legs_width_change > 0 && max_legs_width_change <= 1))
    throw std::invalid_argument("track options: max_legs_width_change must be in (0, 1]");
}

double elevationDeg(const Vec2& a, const Vec2& b, int outward) {
  return std::atan2(-(b.y() - a.y()), outward * (b.x() - a.x())) * 180.0 / std::numbers::pi;
}

ArmTrack trackArm(const cv::Mat& silhouette, const ArmModel& arm, const TrackOptions& options) {
  options.check();
  ArmTrack out;
  out.shoulder = arm.shoulder;
  auto loseAll = [&](const std::string& why) {
    out.shoulder_joint = out.elbow_joint = out.wrist_joint = lost(why);
    return out;
  };
  if (silhouette.empty())
    return loseAll("no silhouette");
  const cv::Point shoulder_px(static_cast<int>(std::lround(arm.shoulder.x())),
                              static_cast<int>(std::lround(arm.shoulder.y())));
  if (shoulder_px.x < 0 || shoulder_px.y < 0 || shoulder_px.x >= silhouette.cols ||
      shoulder_px.y >= silhouette.rows || silhouette.at<uint8_t>(shoulder_px) == 0) {
    return loseAll("the shoulder is outside the silhouette");
  }
  // The arm: the piece of the silhouette outwards of the shoulder column that holds the
  // shoulder, cropped to its box (plus a background border) so that the paths stay small.
  const int cut = std::clamp(
      static_cast<int>(std::lround(arm.shoulder.x() - arm.outward * options.shoulder_margin_px)), 0,
      silhouette.cols - 1);
  const cv::Rect side = arm.outward > 0
                            ? cv::Rect(cut, 0, silhouette.cols - cut, silhouette.rows)
                            : cv::Rect(0, 0, std::max(cut, shoulder_px.x) + 1, silhouette.rows);
  cv::Mat half = silhouette(side).clone();
  const cv::Point in_half = shoulder_px - side.tl();
  half.at<uint8_t>(in_half) = 255;
  // The shoulder's 8-connected piece, marked by a flood fill (which visits only its pixels).
  cv::Rect box;
  cv::floodFill(half, in_half, cv::Scalar(128), &box, cv::Scalar(0), cv::Scalar(0), 8);
  cv::Mat region(box.height + 2, box.width + 2, CV_8UC1, cv::Scalar(0));
  cv::Mat(half(box) == 128).copyTo(region(cv::Rect(1, 1, box.width, box.height)));
  const cv::Point offset = side.tl() + box.tl() - cv::Point(1, 1);
  const cv::Point start = shoulder_px - offset;
  // The cut at the shoulder column leaves a strip of the flank below the armpit, as wide as
  // the margin, wherever the flank lies under the shoulder: an opening of the columns by the
  // cut removes it (the arm there is many times wider); the hand, farther out, is untouched.
  {
    const int reach = static_cast<int>(std::ceil(options.shoulder_margin_px)) + 2;
    const int x0 = std::max(0, start.x - reach), x1 = std::min(region.cols, start.x + reach + 1);
    const cv::Rect band(x0, 0, x1 - x0, region.rows);
    // A 3×3 opening reads 2 px around each pixel: open the band with that margin only.
    const cv::Rect window =
        cv::Rect(x0 - 2, 0, x1 - x0 + 4, region.rows) & cv::Rect(0, 0, region.cols, region.rows);
    cv::Mat opened;
    cv::morphologyEx(region(window), opened, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
    opened(band - window.tl()).copyTo(region(band));
    region.at<uint8_t>(start) = 255;
  }
  cv::Mat dt;
  cv::distanceTransform(region, dt, cv::DIST_L2, 3);
  cv::Mat unit(region.size(), CV_32F, cv::Scalar(1.0f)), ridge;
  cv::divide(1.0, dt + 1.0f, ridge, CV_32F);
  cv::Mat geodesic, centred;
  std::vector<int> pred_plain, pred;
  minimalPaths(region, start, unit, geodesic, pred_plain);
  const double expected = arm.upper_px + arm.lower_px + arm.hand_px;
  const ArmEnd arm_end = findArmEnd(geodesic, pred_plain, arm, options);
  cv::Point tip = arm_end.tip;
  const double far = arm_end.distance;
  // The skeleton: the ridge path to the arm's end.
  minimalPaths(region, start, ridge, centred, pred);
  for (int idx = tip.y * region.cols + tip.x; idx >= 0; idx = pred[static_cast<size_t>(idx)])
    out.skeleton.emplace_back(cv::Point(idx % region.cols, idx / region.cols) + offset);
  std::reverse(out.skeleton.begin(), out.skeleton.end());
  tip += offset;
  const double reach = (Vec2(tip.x, tip.y) - arm.shoulder).norm();
  const double coverage = std::clamp(far / expected, 0.0, 1.0);

  size_t elbow_at = 0;
  out.elbow =
      firstElbow(out.skeleton, arm.shoulder, arm.upper_px, options.min_upper_fraction, elbow_at);
  if (!out.elbow) {
    out.shoulder_joint = out.elbow_joint = out.wrist_joint = lost(
        "the arm's skeleton does not reach L_up from the shoulder (the upper arm is "
        "foreshortened, folded against the forearm or hidden)");
    return out;
  }
  const std::optional<Vec2> wrist_on_skeleton =
      atDistance(out.skeleton, elbow_at, *out.elbow, arm.lower_px);
  // The skeleton cuts the inner side of a bent elbow, so E' lies off the limbs' axes there
  // (the thesis's §5.5 moves it along the ray S → E', which keeps the shoulder's angle). The
  // forearm's skeleton between the bends is straight: the elbow is where its axis meets the
  // circle of L_up about the shoulder, nearest E'. That crossing is ill-conditioned where the
  // forearm runs across the circle's radius (flexion near 90°): there the elbow is where the
  // forearm's axis crosses the upper arm's (the skeleton's line from the shoulder to E', away
  // from both bends). The wrist lies on the forearm's axis at L_low. Without a forearm axis
  // (too little forearm in view) the elbow stays at E'.
  // The bones run on the extensor side of the centre lines (the scan's offsets): the elbow is
  // on the forearm bone's line, which meets its centre line at the wrist.
  const auto fore = forearmAxis(out.skeleton, elbow_at, *out.elbow, arm.lower_px, options);
  if (fore) {
    const Vec2 radial = (*out.elbow - arm.shoulder).normalized();
    const Axis fore_bone = boneUnder(*fore, arm.fore_offset_px, arm.outward);
    std::optional<Vec2> elbow;
    if (std::abs(fore->direction.dot(radial)) >= options.max_elbow_cross_cos) {
      elbow = onCircle(fore_bone, arm.shoulder, arm.upper_px, *out.elbow);
    } else if (const auto upper = upperArmAxis(out.skeleton, elbow_at, arm)) {
      elbow = crossing(boneUnder(*upper, arm.upper_offset_px, arm.outward), fore_bone);
    }
    if (elbow)
      out.elbow = elbow;
  } else {
    // Too little forearm for its axis: E' stands for the elbow only where the skeleton goes on
    // nearly straight from it; past a sharp bend E' lies deep inside the bend, and the upper
    // arm's angle is not known.
    const Vec2 on = Vec2(out.skeleton.back().x, out.skeleton.back().y) - *out.elbow;
    if (on.norm() >= 2.0) {
      const Vec2 along = (*out.elbow - arm.shoulder).normalized();
      const double turn =
          std::acos(std::clamp(on.normalized().dot(along), -1.0, 1.0)) * 180.0 / std::numbers::pi;
      if (turn > options.max_unrefined_turn_deg) {
        out.shoulder_joint = out.elbow_joint = out.wrist_joint =
            lost("the elbow bends sharply and too little forearm shows to place it");
        return out;
      }
    }
  }
  const double upper = elevationDeg(arm.shoulder, *out.elbow, arm.outward);
  out.shoulder_joint = {JointState::Tracked, upper, coverage, ""};
  if (!wrist_on_skeleton) {
    out.elbow_joint = out.wrist_joint = lost("the skeleton ends before the wrist");
    return out;
  }
  out.wrist = *wrist_on_skeleton;
  if (fore) {
    const Vec2 ahead = *out.elbow + arm.lower_px * fore->direction;
    out.wrist = onCircle(*fore, *out.elbow, arm.lower_px, ahead).value_or(ahead);
  }
  const double forearm = elevationDeg(*out.elbow, *out.wrist, arm.outward);
  out.elbow_joint = {JointState::Tracked, forearm - upper, coverage, ""};
  const Vec2 end(tip.x, tip.y);
  const double hand = (end - *out.wrist).norm();
  if (hand < options.min_hand_fraction * arm.hand_px || reach < arm.upper_px) {
    out.wrist_joint = lost("the hand is not seen beyond the wrist");
    return out;
  }
  // The arm's piece of the silhouette ends at the shoulder's column: a hand that reaches
  // inwards of it (towards the head) is cut off there, and its end is not the fingertip.
  const int inner_column = arm.outward > 0 ? side.x : side.x + side.width - 1;
  if (std::abs(tip.x - inner_column) <= 1) {
    out.wrist_joint = lost("the hand reaches inwards of the shoulder: its fingertip is not seen");
    return out;
  }
  if (hand > options.max_hand_fraction * arm.hand_px || arm_end.hand_touches) {
    out.wrist_joint =
        lost("the hand touches the body or a shadow: the arm's end is not the fingertip");
    return out;
  }
  out.fingertip = end;
  const double hand_elevation = elevationDeg(*out.wrist, end, arm.outward);
  out.wrist_joint = {JointState::Tracked, forearm - hand_elevation,
                     std::clamp(hand / arm.hand_px, 0.0, 1.0), ""};
  return out;
}

}  // namespace bodybooth::vision

namespace bodybooth::vision {

Vec2 TrackingModel::neckBase() const {
  return {neck.x(), 0.5 * (arms[0].shoulder.y() + arms[1].shoulder.y())};
}

TrackingModel TrackingModel::scaledTo(int frame_width) const {
  const double s = static_cast<double>(frame_width) / width;
  TrackingModel m = *this;
  for (ArmModel& a : m.arms) {
    a.shoulder *= s;
    a.upper_px *= s;
    a.lower_px *= s;
    a.hand_px *= s;
    a.upper_offset_px *= s;
    a.fore_offset_px *= s;
  }
  m.neck *= s;
  m.head_top *= s;
  if (legs) {
    // Rows and columns as pixel centres: the band covers the same stretch of the image.
    auto at = [s](double v) { return (v + 0.5) * s - 0.5; };
    m.legs->top_row = static_cast<int>(std::lround(at(legs->top_row)));
    m.legs->bottom_row =
        std::max(m.legs->top_row, static_cast<int>(std::lround(at(legs->bottom_row))));
    m.legs->middle_x = at(legs->middle_x);
    m.legs->width = legs->width * s;
  }
  m.width = frame_width;
  m.height = static_cast<int>(std::lround(height * s));
  return m;
}

TrackingModel TrackingModel::shiftedBy(double dx) const {
  TrackingModel m = *this;
  for (ArmModel& a : m.arms)
    a.shoulder.x() += dx;
  m.neck.x() += dx;
  m.head_top.x() += dx;
  if (m.legs)
    m.legs->middle_x += dx;
  return m;
}

BodyTracker::BodyTracker(cv::Mat plate_bgr, TrackingModel model, TrackOptions options,
                         SegmentationOptions segmentation, SilhouetteOptions silhouette)
    : plate_(std::move(plate_bgr)),
      scan_model_(model),
      options_(options),
      segmentation_(segmentation),
      silhouette_(silhouette) {
  options_.check();
  if (plate_.empty() || plate_.type() != CV_8UC3)
    throw std::invalid_argument("tracking: the background plate is not an 8-bit colour image");
  if (model.width <= 0 || model.height <= 0)
    throw std::invalid_argument("tracking: the scan model has no image size");
  const Vec2 up = model.head_top - model.neckBase();
  scan_tilt_ = std::atan2(up.x(), -up.y());
}

namespace {
std::string sizeText(int w, int h) {
  return std::to_string(w) + "×" + std::to_string(h);
}
bool sameShape(int w1, int h1, int w2, int h2) {
  const double s = static_cast<double>(w1) / w2;
  return std::abs(static_cast<double>(h1) / h2 - s) <= 0.01 * s;
}
}  // namespace

// The first frame fixes the resolution: the plate and the model are scaled to it.
void BodyTracker::prepare(const cv::Mat& frame) {
  if (!sameShape(frame.cols, frame.rows, scan_model_.width, scan_model_.height))
    throw std::invalid_argument("frames are " + sizeText(frame.cols, frame.rows) +
                                ", not the shape of the scan's " +
                                sizeText(scan_model_.width, scan_model_.height) + " front camera");
  if (!sameShape(frame.cols, frame.rows, plate_.cols, plate_.rows))
    throw std::invalid_argument("the background is " + sizeText(plate_.cols, plate_.rows) +
                                ", not the shape of the " + sizeText(frame.cols, frame.rows) +
                                " frames");
  cv::Mat plate = plate_;
  if (plate.size() != frame.size())
    cv::resize(plate_, plate, frame.size(), 0, 0, cv::INTER_AREA);
  background_ = BackgroundModel::fromPlate(plate, segmentation_);
  model_ = scan_model_.scaledTo(frame.cols);
}

BodyTrack BodyTracker::track(const cv::Mat& frame) {
  if (!background_)
    prepare(frame);
  if (frame.size() != background_->size())
    throw std::invalid_argument("a frame is " + sizeText(frame.cols, frame.rows) +
                                ", the first was " +
                                sizeText(background_->size().width, background_->size().height));
  BodyTrack out;
  const SilhouetteResult s = silhouetteOfFrame(*background_, frame, segmentation_, silhouette_);
  if (!s.silhouette) {
    const std::string why = "no subject: " + s.failure->step + ": " + s.failure->reason;
    for (ArmTrack& arm : out.arms)
      arm.shoulder_joint = arm.elbow_joint = arm.wrist_joint = {JointState::Lost, 0, 0, why};
    return out;
  }
  out.silhouette = s.silhouette->mask;
  const cv::Mat& mask = out.silhouette;
  if (options_.follow_body && model_.legs) {
    const RowBand& scan = *model_.legs;
    const auto band = rowBand(mask, scan.top_row, scan.bottom_row);
    if (band && std::abs(band->width / scan.width - 1) <= options_.max_legs_width_change) {
      out.legs_shift_px = band->middle_x - scan.middle_x;
      legs_shift_px_ = *out.legs_shift_px;
    }
  }
  const TrackingModel model = model_.shiftedBy(legs_shift_px_);
  for (size_t a = 0; a < 2; ++a)
    out.arms[a] = trackArm(mask, model.arms[a], options_);
  // Head: the top of the silhouette within a head's width of the neck's column, seen from the
  // neck's base.
  const Vec2 neck = model.neck;
  const Vec2 base = model.neckBase();
  const int half = static_cast<int>(std::lround(0.6 * (neck.y() - model.head_top.y())));
  const int x0 = std::max(0, static_cast<int>(neck.x()) - half);
  const int x1 = std::min(mask.cols - 1, static_cast<int>(neck.x()) + half);
  for (int y = 0; y < static_cast<int>(neck.y()) && !out.head_tilt_deg; ++y) {
    double sum = 0;
    int n = 0;
    for (int x = x0; x <= x1; ++x) {
      if (mask.at<uint8_t>(y, x)) {
        sum += x;
        ++n;
      }
    }
    if (n > 0) {
      const double tilt = std::atan2(sum / n - base.x(), base.y() - y) - scan_tilt_;
      out.head_tilt_deg = tilt * 180.0 / std::numbers::pi;
    }
  }
  return out;
}

}  // namespace bodybooth::vision
