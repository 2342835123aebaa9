#include "appliance/vision/joints.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "appliance/vision/chain_code.hpp"
#include "appliance/vision/skeleton.hpp"
#include "common/geometry/lines.hpp"

namespace bodybooth::vision {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// The two arms as seen by the front camera: the subject's right arm is on the image left.
struct Side {
  const char* prefix;  // "l_" or "r_"
  const char* name;    // "left" or "right"
  int dir;             // image x direction from the body outwards
};
constexpr Side kLeft{"l_", "left", +1};
constexpr Side kRight{"r_", "right", -1};

std::string key(const Side& s, const char* joint) {
  return std::string(s.prefix) + joint;
}

bool inside(const cv::Mat& mask, int x, int y) {
  return x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<uint8_t>(y, x) != 0;
}

double norm(const cv::Point2d& p) {
  return std::sqrt(p.dot(p));
}

cv::Mat cutMask(const Silhouette& s) {
  cv::Mat m = s.mask.clone();
  if (s.cut_row && *s.cut_row < m.rows) {
    m.rowRange(std::max(*s.cut_row, 0), m.rows).setTo(0);
  }
  return m;
}

// The vertical run of subject pixels through (x, y); {top, bottom} inclusive, or nullopt.
std::optional<std::pair<int, int>> verticalRun(const cv::Mat& mask, int x, int y) {
  if (!inside(mask, x, y))
    return std::nullopt;
  int top = y;
  int bottom = y;
  while (inside(mask, x, top - 1))
    --top;
  while (inside(mask, x, bottom + 1))
    ++bottom;
  return std::pair{top, bottom};
}

// The horizontal run through (x, y); {left, right} inclusive, or nullopt.
std::optional<std::pair<int, int>> horizontalRun(const cv::Mat& mask, int x, int y) {
  if (!inside(mask, x, y))
    return std::nullopt;
  int left = x;
  int right = x;
  while (inside(mask, left - 1, y))
    --left;
  while (inside(mask, right + 1, y))
    ++right;
  return std::pair{left, right};
}

struct Contour {
  std::vector<cv::Point> pixels;
  std::vector<cv::Point2d> points;
  int orientation = 0;  // +1 counter-clockwise on the screen
};

// The boundary of the region inside `box` (which holds all of it); the contour is traced in
// the box only, so the cost follows the subject's size, not the frame's.
Contour boundary(const cv::Mat& mask, const cv::Rect& box) {
  const cv::Rect padded = cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) &
                          cv::Rect(0, 0, mask.cols, mask.rows);
  ChainCode chain = boundaryChain(mask(padded));
  chain.start += padded.tl();
  Contour c;
  c.pixels = decodeChain(chain);
  c.points = toDouble(c.pixels);
  c.orientation = signedAreaOnScreen(c.points) >= 0.0 ? +1 : -1;
  return c;
}

CornerOptions scaled(double t_arm, double t_d, double t_angle, double h) {
  CornerOptions o;
  o.t_arm = std::max(2.0, t_arm * h);
  o.t_d = std::max(1.0, t_d * h);
  o.t_angle_deg = t_angle;
  return o;
}

// Armpits (§5.4 step 1): the lowest concave boundary corners near the body's centre column
// and in the upper body (max_armpit_depth) that have the arm above them, one per side.
bool findShoulders(const cv::Mat& mask, const Contour& contour, const std::vector<Corner>& corners,
                   double h, double centre_x, int top_row, int bottom_row, const JointOptions& o,
                   ViewAnalysis& out) {
  const double above = std::max(3.0, 0.02 * h);
  for (const Side& side : {kLeft, kRight}) {
    const Corner* best = nullptr;
    for (const Corner& c : corners) {
      if (c.turn == contour.orientation)
        continue;  // convex
      const double dx = (c.point.x - centre_x) * side.dir;
      if (dx <= 0 || dx > o.torso_half_width * h)
        continue;
      if (c.point.y >= bottom_row - o.contour_t_arm * h)
        continue;  // on the bottom line
      // The armpit's background wedge opens downwards, between the arm and the torso; the
      // notches beside the neck open upwards.
      if (c.bisector.y < 0.3)
        continue;
      if (!inside(mask, static_cast<int>(c.point.x), static_cast<int>(c.point.y - above))) {
        continue;  // nothing above: no arm
      }
      // Armpits are in the upper body: the notch under a belly that overhangs slimmer thighs
      // opens downwards with the body above it too.
      if (c.point.y > top_row + o.max_armpit_depth * h)
        continue;
      if (!best || c.point.y > best->point.y)
        best = &c;
    }
    if (!best) {
      out.failure = StepFailure{"armpits", std::string("no armpit corner on the ") + side.name +
                                               " side (arms down? stretch both arms out sideways)"};
      return false;
    }
    const int x = static_cast<int>(best->point.x);
    const int y = static_cast<int>(best->point.y);
    const auto run = verticalRun(mask, x, y - static_cast<int>(above));
    const cv::Point2d upper(x, run->first);
    out.joints[key(side, "armpit")] = best->vertex;
    out.joints[key(side, "shoulder_top")] = upper;
    // The joint lies on the arm's axis above the armpit: fit a line to the middles of the
    // arm's vertical runs outside the armpit (beyond a sleeve) and evaluate it at the
    // armpit's column.
    std::vector<cv::Point2f> middles;
    const int k0 = std::max(static_cast<int>(std::lround(o.arm_axis_from * h)), 1);
    const int k1 = static_cast<int>(std::lround(o.arm_axis_to * h));
    // The first column's arm is its first subject pixel below the shoulder's top: the armpit
    // curves up to the arm, so the row halfway to the armpit can lie under it.
    double y_guess = upper.y;
    while (y_guess < best->point.y && !inside(mask, x + side.dir * k0, static_cast<int>(y_guess)))
      ++y_guess;
    for (int k = k0; k <= k1; ++k) {
      const auto arm = verticalRun(mask, x + side.dir * k, static_cast<int>(std::lround(y_guess)));
      if (!arm)
        break;
      y_guess = 0.5 * (arm->first + arm->second);
      middles.emplace_back(static_cast<float>(x + side.dir * k), static_cast<float>(y_guess));
    }
    double shoulder_y = 0.5 * (best->point.y + upper.y);
    if (middles.size() >= 3) {
      cv::Vec4f fit;
      cv::fitLine(middles, fit, cv::DIST_L2, 0, 0.01, 0.01);
      if (std::abs(fit[0]) > 1e-3f) {
        shoulder_y = fit[3] + (x - fit[2]) * fit[1] / fit[0];
      }
    }
    out.joints[key(side, "shoulder")] = {best->vertex.x, shoulder_y};
  }
  return true;
}

// Neck (§5.4 step 2) and head top: the narrowest horizontal slice of the central run between
// the head's widest row and `lowest_row`, then the top of the head above it.
bool findNeckAndHead(const cv::Mat& mask, int start_x, int start_y, int lowest_row, double h,
                     const JointOptions& o, ViewAnalysis& out, const std::string& view) {
  // Walk up the central run from (start_x, start_y) to the top, recording each row's run.
  struct Slice {
    int y;
    int left;
    int right;
    int width() const { return right - left + 1; }
  };
  std::vector<Slice> slices;
  int x = start_x;
  for (int y = start_y; y >= 0; --y) {
    auto run = horizontalRun(mask, x, y);
    if (!run) {
      // Follow the run if the centre drifted off it by a pixel or two.
      for (int dx : {-1, 1, -2, 2}) {
        run = horizontalRun(mask, x + dx, y);
        if (run)
          break;
      }
      if (!run)
        break;
    }
    slices.push_back({y, run->first, run->second});
    x = (run->first + run->second) / 2;
  }
  if (slices.empty()) {
    out.failure = StepFailure{"neck", "no silhouette above the " + view};
    return false;
  }
  const int top = slices.back().y;
  // The head's widest row lies above the shoulders' line, however far head_height reaches.
  const int head_limit = std::min(top + static_cast<int>(o.head_height * h), lowest_row - 1);
  // Widest row of the head, from the top down until the neck has begun (a row a sixth
  // narrower than the widest so far), then the narrowest row below it (above lowest_row).
  // Square, heavy shoulders under a short neck reach into head_height: without the stop, a
  // shoulders' row was the head's widest.
  constexpr double kNeckNarrowing = 5.0 / 6.0;
  const Slice* widest = nullptr;
  for (auto it = slices.rbegin(); it != slices.rend() && it->y <= head_limit; ++it) {
    if (!widest || it->width() > widest->width())
      widest = &*it;
    else if (it->width() < kNeckNarrowing * widest->width())
      break;
  }
  if (!widest) {
    out.failure = StepFailure{"neck", "the silhouette above the " + view + " ends at row " +
                                          std::to_string(top) + ", below the head's rows"};
    return false;
  }
  const Slice* narrowest = nullptr;
  for (const Slice& s : slices) {
    if (s.y <= widest->y || s.y > lowest_row)
      continue;
    if (!narrowest || s.width() < narrowest->width())
      narrowest = &s;
  }
  if (!narrowest) {
    out.failure = StepFailure{"neck", "no slice between the head and the " + view};
    return false;
  }
  const double neck_x = 0.5 * (narrowest->left + narrowest->right);
  out.joints["skullbase"] = {neck_x, static_cast<double>(narrowest->y)};
  out.joints["l_neck_side"] = {static_cast<double>(narrowest->right), 1.0 * narrowest->y};
  out.joints["r_neck_side"] = {static_cast<double>(narrowest->left), 1.0 * narrowest->y};
  // Head top: the topmost subject row within a neck width either side of the neck column
  // that two neighbouring columns reach (a column's top, the median of it and its two
  // neighbours' tops): a lone boundary pixel above the hair is not the head's top. Its
  // column is the mean of that row's and the next row's subject pixels: the top row alone
  // is a few pixels of the hair's edge, its two rows are the crown.
  const int half = narrowest->width();
  const int x0 = std::max(0, static_cast<int>(neck_x) - half);
  const int x1 = std::min(mask.cols - 1, static_cast<int>(neck_x) + half);
  std::vector<int> tops;
  for (int xx = x0; xx <= x1; ++xx) {
    int y = 0;
    while (y < narrowest->y && !mask.at<uint8_t>(y, xx))
      ++y;
    tops.push_back(y);
  }
  std::vector<int> reached(tops.size(), narrowest->y);
  for (size_t i = 1; i + 1 < tops.size(); ++i) {
    std::array<int, 3> t{tops[i - 1], tops[i], tops[i + 1]};
    std::sort(t.begin(), t.end());
    reached[i] = t[1];
  }
  const int head_row = *std::min_element(reached.begin(), reached.end());
  if (head_row >= narrowest->y) {
    out.failure = StepFailure{"head top", "no head above the neck"};
    return false;
  }
  double sum = 0;
  int n = 0;
  for (int y = head_row; y <= std::min(head_row + 1, mask.rows - 1); ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    for (int xx = x0; xx <= x1; ++xx) {
      if (row[xx]) {
        sum += xx;
        ++n;
      }
    }
  }
  out.joints["head_top"] = {sum / n, static_cast<double>(head_row)};
  return true;
}

// The arm's centre line from the shoulder outwards (T-pose): the middle of each column's
// vertical run, following the run from column to column.
std::vector<cv::Point2d> armCentreLine(const cv::Mat& mask, cv::Point2d shoulder,
                                       cv::Point2d armpit, int dir) {
  std::vector<cv::Point2d> line{shoulder};
  double y = shoulder.y;
  for (int x = static_cast<int>(std::lround(armpit.x)) + dir; x >= 0 && x < mask.cols; x += dir) {
    std::optional<std::pair<int, int>> run;
    for (int dy : {0, -1, 1, -2, 2}) {
      run = verticalRun(mask, x, static_cast<int>(std::lround(y)) + dy);
      if (run)
        break;
    }
    if (!run)
      break;
    y = 0.5 * (run->first + run->second);
    line.emplace_back(x, y);
  }
  return line;
}

// The point at distance `length` from `from` along a polyline (first crossing), linearly
// interpolated; nullopt when the polyline never gets that far.
std::optional<cv::Point2d> alongPolyline(const std::vector<cv::Point2d>& line, size_t start,
                                         cv::Point2d from, double length, size_t* index) {
  for (size_t i = start + 1; i < line.size(); ++i) {
    const double d1 = norm(line[i] - from);
    if (d1 < length)
      continue;
    const double d0 = norm(line[i - 1] - from);
    const double t = d1 > d0 ? std::clamp((length - d0) / (d1 - d0), 0.0, 1.0) : 1.0;
    if (index)
      *index = i;
    return line[i - 1] + t * (line[i] - line[i - 1]);
  }
  return std::nullopt;
}

// A line fitted to chain points [first, last] as two points on it; nullopt if too few.
std::optional<std::pair<geom::Vec2, geom::Vec2>> fitAxis(const std::vector<cv::Point>& chain,
                                                         int first, int last) {
  first = std::max(first, 0);
  last = std::min(last, static_cast<int>(chain.size()) - 1);
  if (last - first < 4)
    return std::nullopt;
  std::vector<cv::Point2f> points;
  for (int i = first; i <= last; ++i)
    points.emplace_back(chain[i]);
  cv::Vec4f f;
  cv::fitLine(points, f, cv::DIST_HUBER, 0, 0.01, 0.01);
  const geom::Vec2 p(f[2], f[3]);
  return std::pair{p, p + geom::Vec2(f[0], f[1])};
}

// The index reached by walking `chain` from `from` in steps of `step` (±1) until the path
// length walked is at least `length` (px), or the chain's end. Chain points are not evenly
// spaced (the modified chain code bridges gaps), so margins along it are path lengths.
int walkAlong(const std::vector<cv::Point>& chain, int from, int step, double length) {
  int i = from;
  double walked = 0.0;
  while (walked < length && i + step >= 0 && i + step < static_cast<int>(chain.size())) {
    walked +=
        norm(cv::Point2d(chain[static_cast<size_t>(i + step)] - chain[static_cast<size_t>(i)]));
    i += step;
  }
  return i;
}

// The boundary above the cut line and its corners, recorded in `out` for the overlay.
Contour boundaryWithCorners(const cv::Mat& mask, const cv::Rect& box, double h,
                            const JointOptions& o, ViewAnalysis& out) {
  Contour contour = boundary(mask, box);
  out.contour = contour.pixels;
  out.corners = detectCorners(smoothClosedCurve(contour.points, o.contour_smoothing_px), true,
                              scaled(o.contour_t_arm, o.contour_t_d, o.contour_t_angle_deg, h));
  return contour;
}

double silhouetteHeight(const Silhouette& s) {
  return static_cast<double>(s.bbox.height);
}

// How far the silhouette reaches from p along the unit direction n: the last of the points
// p + k n, k = 0.25, 0.5, … that is inside with every one before it (0 when none is); nullopt
// when they are all inside up to `limit` px.
std::optional<double> reachAlong(const cv::Mat& mask, cv::Point2d p, cv::Point2d n, double limit) {
  for (double k = 0.0; k < limit; k += 0.25) {
    const cv::Point2d q = p + (k + 0.25) * n;
    if (!inside(mask, static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y))))
      return k;
  }
  return std::nullopt;
}

// The width of the silhouette across the line through p with unit direction d (px), each
// side counted up to `limit`.
double widthAcross(const cv::Mat& mask, cv::Point2d p, cv::Point2d d, double limit) {
  const cv::Point2d n(-d.y, d.x);
  return reachAlong(mask, p, n, limit).value_or(limit) +
         reachAlong(mask, p, -n, limit).value_or(limit);
}

// How far the silhouette's centre line runs on the flexor side of the bone a→b (side `dir`):
// palms forward, the flexor side is up. The centre line's offset is measured across the
// bone between fractions t0 and t1 of its length, and a straight line through those offsets
// gives it at fraction `at`. nullopt with fewer than 5 whole crossings.
std::optional<double> centreLineOffset(const cv::Mat& mask, cv::Point2d a, cv::Point2d b, int dir,
                                       double t0, double t1, double at) {
  const double length = norm(b - a);
  if (length < 1.0)
    return std::nullopt;
  const cv::Point2d u = (b - a) / length;
  const cv::Point2d flexor = dir > 0 ? cv::Point2d(u.y, -u.x) : cv::Point2d(-u.y, u.x);
  std::vector<cv::Point2d> samples;  // (t, offset)
  for (double t = t0 * length; t <= t1 * length; t += 1.0) {
    const cv::Point2d p = a + t * u;
    if (!inside(mask, static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))))
      continue;
    const auto up = reachAlong(mask, p, flexor, length);
    const auto down = reachAlong(mask, p, -flexor, length);
    if (up && down)
      samples.emplace_back(t, 0.5 * (*up - *down));
  }
  if (samples.size() < 5)
    return std::nullopt;
  double st = 0, so = 0, stt = 0, sto = 0;
  for (const cv::Point2d& q : samples) {
    st += q.x;
    so += q.y;
    stt += q.x * q.x;
    sto += q.x * q.y;
  }
  const double n = static_cast<double>(samples.size());
  const double slope = (n * sto - st * so) / std::max(n * stt - st * st, 1e-9);
  return (so - slope * st) / n + slope * at * length;
}

// The forearm's end near the wrist corner `w`: the skeleton turns into the hand where the hand
// has flared, a little beyond the wrist. From w's place on the forearm's axis, back towards
// the elbow `c` by up to `reach` px, to where the limb is no wider than the forearm's middle
// (0.3–0.7 of the way, its median width) by more than `flare` of it. nullopt when the forearm
// is too short to measure.
std::optional<cv::Point2d> forearmEnd(const cv::Mat& mask,
                                      const std::pair<geom::Vec2, geom::Vec2>& axis, cv::Point2d c,
                                      cv::Point2d w, double reach, double flare) {
  const cv::Point2d p0(axis.first.x(), axis.first.y());
  cv::Point2d d(axis.second.x() - axis.first.x(), axis.second.y() - axis.first.y());
  d /= std::max(norm(d), 1e-9);
  if ((w - c).dot(d) < 0)
    d = -d;
  const double tc = (c - p0).dot(d);
  const double tw = (w - p0).dot(d);
  const double length = tw - tc;
  if (length <= 2.0 * reach)
    return std::nullopt;
  std::vector<double> widths;
  for (double t = tc + 0.3 * length; t <= tc + 0.7 * length; t += 1.0)
    widths.push_back(widthAcross(mask, p0 + t * d, d, length));
  std::nth_element(widths.begin(), widths.begin() + static_cast<long>(widths.size() / 2),
                   widths.end());
  const double forearm = widths[widths.size() / 2];
  double t = tw;
  while (t > tw - reach && widthAcross(mask, p0 + t * d, d, length) > (1.0 + flare) * forearm)
    t -= 0.5;
  return p0 + t * d;
}

}  // namespace

void JointOptions::check() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("joint options: ") + name + " must be > 0");
    }
  };
  positive(contour_t_arm, "contour_t_arm");
  positive(contour_t_d, "contour_t_d");
  positive(skeleton_t_arm, "skeleton_t_arm");
  positive(skeleton_t_d, "skeleton_t_d");
  positive(torso_half_width, "torso_half_width");
  positive(max_armpit_depth, "max_armpit_depth");
  positive(head_height, "head_height");
  positive(neck_search, "neck_search");
  positive(wrist_window, "wrist_window");
  positive(max_arm_tilt_deg, "max_arm_tilt_deg");
  if (!(min_elbow_flexion_deg >= 0.0 && min_elbow_flexion_deg < 90.0))
    throw std::invalid_argument("joint options: min_elbow_flexion_deg must be in [0, 90), got " +
                                std::to_string(min_elbow_flexion_deg));
  positive(min_skeleton_px, "min_skeleton_px");
  positive(skeleton_gap, "skeleton_gap");
  positive(skeleton_suppression, "skeleton_suppression");
  if (!(wrist_flare > 0.0 && wrist_flare < 1.0))
    throw std::invalid_argument("joint options: wrist_flare must be in (0, 1)");
  if (!(contour_smoothing_px >= 0.0 && contour_smoothing_px <= 5.0)) {
    throw std::invalid_argument(
        "joint options: contour_smoothing_px must be in [0, 5] (a corner's arm is ~20 px)");
  }
  for (double a : {contour_t_angle_deg, skeleton_t_angle_deg}) {
    if (!(a > 0.0 && a < 180.0)) {
      throw std::invalid_argument("joint options: corner angles must be in (0, 180) degrees");
    }
  }
  if (!(legs_band_from > 0 && legs_band_from < legs_band_to && legs_band_to <= 0.35)) {
    throw std::invalid_argument(
        "joint options: legs_band_from and legs_band_to must satisfy 0 < from < to ≤ 0.35");
  }
}

std::optional<RowBand> legsBandOf(const Silhouette& standing, const JointOptions& options) {
  const int feet = standing.bbox.y + standing.bbox.height - 1;
  const double h = standing.bbox.height;
  return rowBand(standing.mask, feet - static_cast<int>(std::lround(options.legs_band_to * h)),
                 feet - static_cast<int>(std::lround(options.legs_band_from * h)));
}

cv::Point2d narrowestSlice(const cv::Mat& mask, cv::Point2d wrist, int dir, double window) {
  // Slice heights over the window and one column beyond each end.
  const int w = std::max(1, static_cast<int>(std::lround(window)));
  const int x0 = static_cast<int>(std::lround(wrist.x));
  const int y0 = static_cast<int>(std::lround(wrist.y));
  std::vector<int> heights;
  std::vector<double> middles;
  for (int k = -w - 1; k <= w + 1; ++k) {
    const auto run = verticalRun(mask, x0 + dir * k, y0);
    heights.push_back(run ? run->second - run->first + 1 : -1);
    middles.push_back(run ? 0.5 * (run->first + run->second) : 0.0);
  }
  // A waist: a run of equal slices with thicker slices on both sides. A hand seen edge-on
  // is thinner than the wrist all the way out, so it is no waist.
  cv::Point2d best = wrist;
  int best_height = 1 << 30;
  const int n = static_cast<int>(heights.size());
  for (int i = 1; i + 1 < n; ++i) {
    const int h = heights[static_cast<size_t>(i)];
    if (h < 0 || heights[static_cast<size_t>(i - 1)] <= h)
      continue;
    int j = i;
    while (j + 1 < n && heights[static_cast<size_t>(j + 1)] == h)
      ++j;
    if (j + 1 >= n || heights[static_cast<size_t>(j + 1)] <= h)
      continue;
    if (h <= best_height) {
      best_height = h;
      const int mid = (i + j) / 2;
      best = {static_cast<double>(x0 + dir * (mid - w - 1)), middles[static_cast<size_t>(mid)]};
    }
  }
  return best;
}

std::optional<cv::Point2d> findFingertip(const cv::Mat& mask, cv::Point2d elbow, cv::Point2d wrist,
                                         double reach_px) {
  const cv::Point2d axis = wrist - elbow;
  const double len = norm(axis);
  if (len <= 0.0)
    return std::nullopt;
  const cv::Point2d d = axis / len;
  const cv::Rect box = cv::Rect(cv::Point(static_cast<int>(wrist.x - reach_px),
                                          static_cast<int>(wrist.y - reach_px)),
                                cv::Point(static_cast<int>(wrist.x + reach_px) + 1,
                                          static_cast<int>(wrist.y + reach_px) + 1)) &
                       cv::Rect(0, 0, mask.cols, mask.rows);
  auto hand = [&](const cv::Point& p) {  // silhouette, beyond the cutting line, within reach
    return box.contains(p) && mask.at<uint8_t>(p) && (cv::Point2d(p) - wrist).dot(d) > 0.0;
  };
  // Where the forearm's axis leaves the wrist: the first silhouette pixel beyond the line.
  std::optional<cv::Point> seed;
  for (double k = 0.5; k <= reach_px && !seed; k += 0.5) {
    const cv::Point2d q = wrist + k * d;
    const cv::Point p(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
    if (hand(p))
      seed = p;
  }
  if (!seed)
    return std::nullopt;
  // The hand: the 8-connected piece around the seed; the tip its pixel farthest from the wrist.
  std::vector<uint8_t> seen(box.area(), 0);
  auto visit = [&](const cv::Point& p) {
    uint8_t& v = seen[static_cast<size_t>(p.y - box.y) * static_cast<size_t>(box.width) +
                      static_cast<size_t>(p.x - box.x)];
    const bool fresh = v == 0;
    v = 1;
    return fresh;
  };
  std::vector<cv::Point> stack{*seed};
  visit(*seed);
  double best = -1.0;
  std::optional<cv::Point2d> tip;
  while (!stack.empty()) {
    const cv::Point p = stack.back();
    stack.pop_back();
    if (const double dist = norm(cv::Point2d(p) - wrist); dist > best) {
      best = dist;
      tip = cv::Point2d(p);
    }
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const cv::Point q(p.x + dx, p.y + dy);
        if ((dx != 0 || dy != 0) && hand(q) && visit(q))
          stack.push_back(q);
      }
    }
  }
  return tip;
}

ViewAnalysis analyseTPose(const Silhouette& silhouette, const JointOptions& o) {
  ViewAnalysis out;
  const double h = silhouetteHeight(silhouette);
  const cv::Mat mask = cutMask(silhouette);
  const Contour contour = boundaryWithCorners(mask, silhouette.bbox, h, o, out);
  const int bottom = silhouette.cut_row.value_or(silhouette.bbox.y + silhouette.bbox.height);
  if (!findShoulders(mask, contour, out.corners, h, silhouette.centroid.x, silhouette.bbox.y,
                     bottom, o, out)) {
    return out;
  }
  const cv::Point2d ls = out.joints["l_shoulder"];
  const cv::Point2d rs = out.joints["r_shoulder"];
  const int shoulder_line =
      static_cast<int>(std::min(out.joints["l_shoulder_top"].y, out.joints["r_shoulder_top"].y));
  if (!findNeckAndHead(mask, static_cast<int>(std::lround(0.5 * (ls.x + rs.x))), shoulder_line,
                       shoulder_line, h, o, out, "shoulders")) {
    return out;
  }
  return out;
}

void locateArmJoints(const Silhouette& silhouette, const BodyParameters& body,
                     const JointOptions& o, ViewAnalysis& out) {
  const cv::Mat mask = cutMask(silhouette);
  for (const Side& side : {kLeft, kRight}) {
    const std::optional<ArmLengths>& lengths = side.dir > 0 ? body.left : body.right;
    if (!lengths) {
      out.failure = StepFailure{
          "arm joints", std::string("no ") + side.name + " arm lengths from the joint view"};
      return;
    }
    if (!out.joints.contains(key(side, "shoulder")) || !out.joints.contains(key(side, "armpit"))) {
      out.failure = StepFailure{"arm joints", std::string("no ") + side.name + " shoulder"};
      return;
    }
    const cv::Point2d s = out.joints[key(side, "shoulder")];
    const std::vector<cv::Point2d> line =
        armCentreLine(mask, s, out.joints[key(side, "armpit")], side.dir);
    size_t elbow_index = 0;
    const auto elbow = alongPolyline(line, 0, s, lengths->upper_px, &elbow_index);
    if (!elbow) {
      out.failure = StepFailure{"arm joints", std::string("the ") + side.name +
                                                  " arm is shorter than its upper arm length"};
      return;
    }
    const double tilt = std::atan2(elbow->y - s.y, std::abs(elbow->x - s.x)) * kDeg;
    if (std::abs(tilt) > o.max_arm_tilt_deg) {
      out.failure = StepFailure{"pose check",
                                std::string("the ") + side.name + " upper arm is " +
                                    std::to_string(static_cast<int>(std::lround(std::abs(tilt)))) +
                                    (tilt > 0 ? "° below" : "° above") +
                                    " horizontal (stretch both arms out horizontally)"};
      return;
    }
    out.joints[key(side, "elbow")] = *elbow;
    const auto wrist = alongPolyline(line, elbow_index - 1, *elbow, lengths->lower_px, nullptr);
    if (!wrist) {
      out.failure =
          StepFailure{"arm joints", std::string("the ") + side.name + " arm ends before its wrist"};
      return;
    }
    const cv::Point2d refined =
        o.wrist_narrowest_slice
            ? narrowestSlice(mask, *wrist, side.dir, o.wrist_window * lengths->lower_px)
            : *wrist;
    out.joints[key(side, "wrist")] = refined;
    const auto tip = findFingertip(mask, *elbow, refined, 2.0 * lengths->lower_px);
    if (!tip) {
      out.failure =
          StepFailure{"fingertip", std::string("no hand beyond the ") + side.name + " wrist"};
      return;
    }
    out.joints[key(side, "fingertip")] = *tip;
  }
}

void placeArmJointsAt(const Silhouette& silhouette, const Joints2D& joints, cv::Point2d shift,
                      BodyParameters& body, ViewAnalysis& out) {
  const cv::Mat mask = cutMask(silhouette);
  for (const Side& side : {kLeft, kRight}) {
    std::optional<ArmLengths>& lengths = side.dir > 0 ? body.left : body.right;
    const auto elbow = joints.find(key(side, "elbow"));
    const auto wrist = joints.find(key(side, "wrist"));
    if (!lengths || elbow == joints.end() || wrist == joints.end()) {
      out.failure =
          StepFailure{"arm joints", std::string("no ") + side.name + " elbow and wrist to place"};
      return;
    }
    const cv::Point2d e = elbow->second + shift;
    const cv::Point2d w = wrist->second + shift;
    for (const cv::Point2d& p : {e, w}) {
      if (!inside(mask, static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)))) {
        out.failure = StepFailure{"arm joints", std::string("the ") + side.name +
                                                    " arm is not where it was in the front view "
                                                    "(keep the arms still between the shots)"};
        return;
      }
    }
    out.joints[key(side, "elbow")] = e;
    out.joints[key(side, "wrist")] = w;
    // The upper arm from past the armpit and the sleeve's end, the forearm between the bends;
    // both extrapolated to the elbow.
    if (const auto s = joints.find(key(side, "shoulder")); s != joints.end()) {
      lengths->upper_offset_px =
          centreLineOffset(mask, s->second + shift, e, side.dir, 0.45, 0.85, 1.0).value_or(0.0);
    }
    lengths->fore_offset_px = centreLineOffset(mask, e, w, side.dir, 0.3, 0.8, 0.0).value_or(0.0);
    const auto tip = findFingertip(mask, e, w, 2.0 * lengths->lower_px);
    if (!tip) {
      out.failure =
          StepFailure{"fingertip", std::string("no hand beyond the ") + side.name + " wrist"};
      return;
    }
    out.joints[key(side, "fingertip")] = *tip;
  }
}

ViewAnalysis analyseJointView(const Silhouette& silhouette, const Joints2D* front_shoulders,
                              const JointOptions& o, BodyParameters& body) {
  ViewAnalysis out;
  const double h = silhouetteHeight(silhouette);
  const cv::Mat mask = cutMask(silhouette);
  // The subject stands on the same spot as in the front view a few seconds earlier, and the
  // front view's armpits are the clearer ones (arms horizontal): its shoulders serve here.
  // Only without them are the joint view's own boundary corners needed.
  if (front_shoulders && front_shoulders->contains("l_shoulder") &&
      front_shoulders->contains("r_shoulder")) {
    out.contour = boundary(mask, silhouette.bbox).pixels;
    out.joints["l_shoulder"] = front_shoulders->at("l_shoulder");
    out.joints["r_shoulder"] = front_shoulders->at("r_shoulder");
    out.quality.push_back("shoulders_from_front_view");
  } else {
    const Contour contour = boundaryWithCorners(mask, silhouette.bbox, h, o, out);
    const int bottom = silhouette.cut_row.value_or(silhouette.bbox.y + silhouette.bbox.height);
    if (!findShoulders(mask, contour, out.corners, h, silhouette.centroid.x, silhouette.bbox.y,
                       bottom, o, out)) {
      return out;
    }
  }
  // Skeleton (§5.1) of the upper body only: the work stays where the person is.
  const cv::Rect roi = cv::boundingRect(mask);
  const cv::Mat distance = chamferDistance34(mask(roi));
  const cv::Mat local = localMaxima(distance, static_cast<int>(std::lround(3 * o.min_skeleton_px)));
  out.skeleton = cv::Mat::zeros(mask.size(), CV_8UC1);
  local.copyTo(out.skeleton(roi));

  CornerOptions skeleton_corners =
      scaled(o.skeleton_t_arm, o.skeleton_t_d, o.skeleton_t_angle_deg, h);
  // The wrist bend and the hand's own corners are close along the chain: a sharper corner in
  // the hand must not hide the wrist.
  skeleton_corners.suppression_px = o.skeleton_suppression * skeleton_corners.t_arm;
  for (const Side& side : {kLeft, kRight}) {
    const ArmLengths offsets = (side.dir > 0 ? body.left : body.right).value_or(ArmLengths{});
    const cv::Point2d s = out.joints[key(side, "shoulder")];
    const cv::Point shoulder(static_cast<int>(std::lround(s.x)),
                             static_cast<int>(std::lround(s.y)));
    // M: the outermost skeleton pixel on this side.
    cv::Point outer(-1, -1);
    for (int y = roi.y; y < roi.y + roi.height; ++y) {
      const uint8_t* row = out.skeleton.ptr<uint8_t>(y);
      for (int x = roi.x; x < roi.x + roi.width; ++x) {
        if (!row[x] || (x - shoulder.x) * side.dir <= 0)
          continue;
        if (outer.x < 0 || (x - outer.x) * side.dir > 0)
          outer = {x, y};
      }
    }
    if (outer.x < 0) {
      out.failure =
          StepFailure{"arm skeleton", std::string("no skeleton on the ") + side.name + " arm"};
      return out;
    }
    // Traced in the upper body's box, then moved back to image coordinates.
    std::vector<cv::Point> chain =
        modifiedChainCode(local, distance, outer - roi.tl(), shoulder - roi.tl(),
                          static_cast<int>(std::lround(o.skeleton_gap * h)));
    for (cv::Point& p : chain)
      p += roi.tl();
    out.arm_chains.push_back(chain);
    const std::vector<cv::Point2d> points = toDouble(chain);
    const std::vector<Corner> corners = detectCorners(points, false, skeleton_corners);
    out.arm_corners.insert(out.arm_corners.end(), corners.begin(), corners.end());
    // Elbow: the lowermost corner (§5.4), lowest across the arm: below the line from the
    // shoulder to M. A nearly horizontal upper arm bends in a flat-bottomed curve with a
    // corner at either end, equally low within T_d; the sharper of them is the bend. The
    // wrist is chosen below.
    const cv::Point2d to_outer = cv::Point2d(outer) - s;
    const cv::Point2d down =
        cv::Point2d(-side.dir * to_outer.y, side.dir * to_outer.x) / std::max(norm(to_outer), 1e-9);
    double deepest = 0.0;
    for (const Corner& c : corners)
      deepest = std::max(deepest, (c.point - s).dot(down));
    const Corner* elbow = nullptr;
    for (const Corner& c : corners) {
      if (deepest > 0.0 && (c.point - s).dot(down) >= deepest - skeleton_corners.t_d &&
          (!elbow || c.angle_deg < elbow->angle_deg)) {
        elbow = &c;
      }
    }
    if (!elbow) {
      out.failure = StepFailure{"arm corners", std::string("no elbow corner on the ") + side.name +
                                                   " arm skeleton (zig-zag the arms: elbows down, "
                                                   "forearms up, hands out)"};
      return out;
    }
    // Wrist: the corner farthest out beyond the elbow up to which the forearm is straight
    // (every chain point within T_d of the segment elbow–corner). Corners from noise on the
    // forearm are passed over; the hand's corners lie beyond the bend and fail the test.
    const Corner* wrist = nullptr;
    for (const Corner& c : corners) {
      if (c.index >= elbow->index || (wrist && c.index > wrist->index))
        continue;
      bool straight = true;
      for (int i = c.index + 1; i < elbow->index && straight; ++i) {
        straight = distanceToSegment(points[static_cast<size_t>(i)], c.point, elbow->point) <=
                   skeleton_corners.t_d;
      }
      if (straight)
        wrist = &c;
    }
    // A rounded wrist bends in two corners within T_arm along the chain, the forearm's end
    // and the hand's start: the wrist is the forearm's end.
    if (wrist) {
      const int bend_end = walkAlong(chain, wrist->index, 1, skeleton_corners.t_arm);
      for (const Corner& c : corners) {
        if (c.index > wrist->index && c.index <= bend_end && c.index < elbow->index)
          wrist = &c;
      }
    }
    if (!wrist || wrist->point.y >= elbow->point.y) {
      out.failure =
          StepFailure{"arm corners", std::string("no wrist corner above the ") + side.name +
                                         " elbow on the arm skeleton (raise the forearms)"};
      return out;
    }
    // Pose check: a zig-zag arm bends about its middle and the forearm rises.
    const double reach = norm(to_outer);
    const double to_elbow = norm(elbow->point - s);
    if (to_elbow < 0.25 * reach || to_elbow > 0.6 * reach ||
        elbow->point.y - wrist->point.y <
            std::sin(15.0 / kDeg) * norm(wrist->point - elbow->point)) {
      out.failure = StepFailure{"pose check", std::string("the ") + side.name +
                                                  " arm is not in the zig-zag (elbows down, "
                                                  "forearms up, hands out)"};
      return out;
    }
    const cv::Point2d e1 = elbow->point;
    cv::Point2d c = e1;
    cv::Point2d w = wrist->vertex;
    if (o.elbow_refinement == ElbowRefinement::kThesisMidpoint) {
      // §5.5: extend S→E' to the boundary at B; C is the middle of E'B.
      const cv::Point2d dir = (e1 - s) / std::max(norm(e1 - s), 1e-9);
      cv::Point2d b = e1;
      for (double t = 1.0; t < h; t += 0.5) {
        const cv::Point2d p = e1 + t * dir;
        if (!inside(mask, static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)))) {
          break;
        }
        b = p;
      }
      c = 0.5 * (e1 + b);
    } else {
      // The corner of a bent tube's medial axis lies inside the bend; the joint is where the
      // axes of the two straight segments meet (2D line intersection, 2.1.12–13). The wrist
      // stays at its corner: beyond it the hand's skeleton branches into the fingers, so there
      // is no straight axis to intersect.
      // The chain runs from the hand to the shoulder; each axis is fitted to its segment
      // without T_arm of path at either end (the bends).
      const double margin = skeleton_corners.t_arm;
      const int last = static_cast<int>(chain.size()) - 1;
      const auto upper = fitAxis(chain, walkAlong(chain, elbow->index, 1, margin),
                                 walkAlong(chain, last, -1, margin));
      const auto fore = fitAxis(chain, walkAlong(chain, wrist->index, 1, margin),
                                walkAlong(chain, elbow->index, -1, margin));
      if (upper && fore) {
        // Palms forward the bones run on the extensor side of the centre lines, by the
        // offsets the arms-side view measured (none yet: along them).
        auto bone = [&](const std::pair<geom::Vec2, geom::Vec2>& axis, cv::Point2d outwards,
                        double offset) {
          geom::Vec2 d = (axis.second - axis.first).normalized();
          if (d.x() * outwards.x + d.y() * outwards.y < 0)
            d = -d;
          const geom::Vec2 flexor = side.dir * geom::Vec2(d.y(), -d.x());
          const geom::Vec2 p = axis.first - offset * flexor;
          return std::pair<geom::Vec2, geom::Vec2>(p, p + d);
        };
        const auto ub = bone(*upper, e1 - s, offsets.upper_offset_px);
        const auto fb = bone(*fore, w - e1, offsets.fore_offset_px);
        if (const auto x = geom::intersectLines(ub.first, ub.second, fb.first, fb.second)) {
          c = {x->point.x(), x->point.y()};
        }
      }
      if (norm(c - e1) > skeleton_corners.t_arm)
        c = e1;  // nearly straight: keep the corner
      if (fore && norm(w - c) > 0.0) {
        if (const auto end = forearmEnd(mask, *fore, c, w, skeleton_corners.t_arm, o.wrist_flare))
          w = *end;
      }
    }
    const cv::Point2d upper_dir = c - s;
    const cv::Point2d fore_dir = w - c;
    const double flexion =
        std::acos(
            std::clamp(upper_dir.dot(fore_dir) / std::max(norm(upper_dir) * norm(fore_dir), 1e-9),
                       -1.0, 1.0)) *
        kDeg;
    if (flexion < o.min_elbow_flexion_deg) {
      out.failure = StepFailure{
          "pose check", std::string("the ") + side.name + " elbow is bent " +
                            std::to_string(static_cast<int>(std::lround(flexion))) +
                            "°, the joint view needs " +
                            std::to_string(static_cast<int>(std::lround(o.min_elbow_flexion_deg))) +
                            "° or more (bend both elbows more: upper arms down, forearms up)"};
      return out;
    }
    out.joints[key(side, "elbow_skeleton")] = e1;
    out.joints[key(side, "elbow")] = c;
    out.joints[key(side, "wrist")] = w;
    ArmLengths lengths = offsets;
    lengths.upper_px = norm(c - s);
    lengths.lower_px = norm(w - c);
    const auto tip = findFingertip(mask, c, w, 2.0 * lengths.lower_px);
    if (!tip) {
      out.failure =
          StepFailure{"fingertip", std::string("no hand beyond the ") + side.name + " wrist"};
      return out;
    }
    out.joints[key(side, "fingertip")] = *tip;
    lengths.hand_px = norm(*tip - w);
    (side.dir > 0 ? body.left : body.right) = lengths;
  }
  return out;
}

ViewAnalysis analyseSideView(const Silhouette& silhouette, const JointOptions& o) {
  ViewAnalysis out;
  const double h = silhouetteHeight(silhouette);
  const cv::Mat& mask = silhouette.mask;
  const Contour contour = boundary(mask, silhouette.bbox);
  out.contour = contour.pixels;
  // Start the neck search below the head: the lowest row of the search band, on the column
  // of the body's top.
  const int top = silhouette.bbox.y;
  int top_x = -1;
  {
    const uint8_t* row = mask.ptr<uint8_t>(top);
    double sum = 0;
    int n = 0;
    for (int x = 0; x < mask.cols; ++x) {
      if (row[x]) {
        sum += x;
        ++n;
      }
    }
    top_x = static_cast<int>(std::lround(sum / std::max(n, 1)));
  }
  const int lowest = top + static_cast<int>(o.neck_search * h);
  // Find the column of the body at the bottom of the band by following the run down.
  int x = top_x;
  for (int y = top; y <= lowest; ++y) {
    const auto run = horizontalRun(mask, x, y);
    if (!run)
      break;
    x = (run->first + run->second) / 2;
  }
  findNeckAndHead(mask, x, lowest, lowest, h, o, out, "chest");
  out.joints.erase("l_neck_side");
  out.joints.erase("r_neck_side");
  return out;
}

}  // namespace bodybooth::vision
