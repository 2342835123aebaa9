#include "appliance/vision/legs.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "appliance/vision/runs.hpp"

namespace bodybooth::vision {
namespace {

// One leg's outline in one view: per row from its top down to the floor, the first subject
// column and one past the last (image pixels).
struct LegOutline {
  int top_row = 0;
  std::vector<int> begin;
  std::vector<int> end;
  int bottom_row() const { return top_row + static_cast<int>(begin.size()) - 1; }
  // Each row's outline as a closed polygon (down the first columns, up the last ones).
  std::vector<cv::Point> polygon() const {
    std::vector<cv::Point> p;
    p.reserve(2 * begin.size());
    for (size_t i = 0; i < begin.size(); ++i)
      p.emplace_back(begin[i], top_row + static_cast<int>(i));
    for (size_t i = end.size(); i-- > 0;)
      p.emplace_back(end[i] - 1, top_row + static_cast<int>(i));
    return p;
  }
};

// A standing silhouette's box: its height H, top and lowest rows, first column and one past
// its last.
struct Box {
  double h;
  int top, floor, x0, x1;
};
Box boxOf(const Silhouette& s) {
  return {static_cast<double>(s.bbox.height), s.bbox.y, s.bbox.y + s.bbox.height - 1, s.bbox.x,
          s.bbox.x + s.bbox.width};
}

int rowAt(double row) {
  return static_cast<int>(std::lround(row));
}

double middle(const LegOutline& leg, int y) {
  const auto i = static_cast<size_t>(y - leg.top_row);
  return 0.5 * (leg.begin[i] + leg.end[i] - 1);
}

int width(const LegOutline& leg, int y) {
  const auto i = static_cast<size_t>(y - leg.top_row);
  return leg.end[i] - leg.begin[i];
}

// The leg's middle column at row y, averaged over the rows within ±2 of it that the outline
// has (pixel centres); y is one of its rows.
double middleNear(const LegOutline& leg, int y) {
  const int from = std::max(y - 2, leg.top_row), to = std::min(y + 2, leg.bottom_row());
  double sum = 0;
  for (int r = from; r <= to; ++r)
    sum += middle(leg, r);
  return sum / (to - from + 1);
}

// The ankle's row: the lowest of the band's narrowest rows: a shank narrows down to just
// above the malleoli, which widen it again at the joint.
std::optional<int> narrowestRow(const LegOutline& leg, int from, int to) {
  from = std::max(from, leg.top_row);
  to = std::min(to, leg.bottom_row());
  if (from > to)
    return std::nullopt;
  int row = from;
  for (int y = from; y <= to; ++y) {
    if (width(leg, y) <= width(leg, row))
      row = y;
  }
  return row;
}

// The leg's axis through its middles on rows from…to (a least-squares line): the column it
// reaches at `row`; nullopt with fewer than five rows.
std::optional<double> axisAt(const LegOutline& leg, int from, int to, int row) {
  from = std::max(from, leg.top_row);
  to = std::min(to, leg.bottom_row());
  if (to - from < 4)
    return std::nullopt;
  std::vector<cv::Point2f> middles;
  for (int y = from; y <= to; ++y)
    middles.emplace_back(static_cast<float>(middle(leg, y)), static_cast<float>(y));
  cv::Vec4f f;  // direction (vx, vy), a point (x0, y0)
  cv::fitLine(middles, f, cv::DIST_L2, 0, 0.01, 0.01);
  return f[2] + f[0] / f[1] * (row - f[3]);
}

}  // namespace

void LegOptions::check() const {
  auto fraction = [](double v, double lo, double hi, const char* name) {
    if (!(v > lo && v < hi)) {
      throw std::invalid_argument("leg options: " + std::string(name) + " must be in (" +
                                  std::to_string(lo) + ", " + std::to_string(hi) + ")");
    }
  };
  fraction(hip_from_top, 0.3, 0.6, "hip_from_top");
  fraction(knee_ratio, 0.2, 0.8, "knee_ratio");
  fraction(ankle_from, 0.0, 0.2, "ankle_from");
  fraction(ankle_to, 0.0, 0.2, "ankle_to");
  if (!(ankle_from < ankle_to))
    throw std::invalid_argument("leg options: ankle_from must be below ankle_to");
  fraction(axis_margin, 0.0, 0.1, "axis_margin");
  fraction(min_crotch_height, 0.2, 0.5, "min_crotch_height");
  fraction(sole_band, 0.0, 0.05, "sole_band");
}

void locateLegJoints(const Silhouette& s, const LegOptions& o, ViewAnalysis& a) {
  const cv::Mat& mask = s.mask;
  const auto [h, top, floor, x0, x1] = boxOf(s);
  a.floor_row = floor;
  auto fail = [&](const std::string& reason) { a.failure = StepFailure{"leg joints", reason}; };

  const std::optional<int> gap_top =
      s.cut == Silhouette::Cut::kLegGap && s.cut_row ? s.cut_row : findLegGapTop(mask, s.bbox);
  const bool crotch = gap_top && floor - *gap_top >= o.min_crotch_height * h;
  if (gap_top && !crotch)
    a.quality.emplace_back("leg_gap_below_crotch");
  const int hip_row = top + rowAt(o.hip_from_top * h);
  // Without a crotch the lower body is one part from the hips down, parted at its middle
  // until a gap between the legs opens (below a skirt, or where touching legs part).
  const int start = crotch ? *gap_top : hip_row + 1;
  if (start >= floor)
    return fail("the cut line is at the feet: no legs below it");

  // The column that parts the legs: the gap between them where there is one, nearest to
  // where it was a row above; where they touch, the last gap's middle goes on.
  const double body_middle = x0 + 0.5 * (s.bbox.width - 1);
  double split = body_middle;
  {
    const std::vector<Run> runs = runsOfRow(mask, start, x0, x1);
    double best = 1e9;
    for (size_t i = 0; i + 1 < runs.size() && crotch; ++i) {
      const double mid = 0.5 * (runs[i].end + runs[i + 1].begin - 1);
      if (std::abs(mid - body_middle) < best) {
        best = std::abs(mid - body_middle);
        split = mid;
      }
    }
    if (!crotch) {
      for (const Run& r : runs) {
        if (r.begin <= body_middle && body_middle < r.end)
          split = 0.5 * (r.begin + r.end - 1);
      }
    }
  }
  if (crotch)
    a.joints["crotch"] = {split, *gap_top - 0.5};
  const double tolerance = std::max(3.0, 0.03 * h);
  const int seam = std::max(2, rowAt(0.01 * h));
  LegOutline right{start, {}, {}};  // the subject's right leg: image left
  LegOutline left{start, {}, {}};
  int touching = 0;
  for (int y = start; y <= floor; ++y) {
    const std::vector<Run> runs = runsOfRow(mask, y, x0, x1);
    std::optional<size_t> gap;
    double best = tolerance;
    for (size_t i = 0; i + 1 < runs.size(); ++i) {
      const double mid = 0.5 * (runs[i].end + runs[i + 1].begin - 1);
      if (std::abs(mid - split) <= best) {
        best = std::abs(mid - split);
        gap = i;
      }
    }
    // Each leg is the run beside the parting, and the runs beyond it across gaps narrower
    // than `seam` (between a foot's toes, or a shoe's parts).
    auto outwards = [&](size_t i, int dir) {
      Run r = runs[i];
      for (size_t j = i; dir < 0 ? j > 0 : j + 1 < runs.size(); dir < 0 ? --j : ++j) {
        const Run& next = runs[dir < 0 ? j - 1 : j + 1];
        if ((dir < 0 ? r.begin - next.end : next.begin - r.end) > seam)
          break;
        r = dir < 0 ? Run{next.begin, r.end} : Run{r.begin, next.end};
      }
      return r;
    };
    Run r_leg{}, l_leg{};
    if (gap) {
      r_leg = outwards(*gap, -1);
      l_leg = outwards(*gap + 1, +1);
      split = 0.5 * (runs[*gap].end + runs[*gap + 1].begin - 1);
    } else {
      const int cut = static_cast<int>(std::lround(split));
      const auto it = std::find_if(runs.begin(), runs.end(),
                                   [&](const Run& r) { return r.begin < cut && cut < r.end; });
      if (it == runs.end())
        break;
      const auto i = static_cast<size_t>(it - runs.begin());
      r_leg = {outwards(i, -1).begin, cut};
      l_leg = {cut, outwards(i, +1).end};
      ++touching;
    }
    right.begin.push_back(r_leg.begin);
    right.end.push_back(r_leg.end);
    left.begin.push_back(l_leg.begin);
    left.end.push_back(l_leg.end);
  }
  const int rows = static_cast<int>(left.begin.size());
  if (left.bottom_row() < floor - rowAt(o.ankle_from * h)) {
    return fail("the legs cannot be followed below row " + std::to_string(start + rows) +
                " (the floor is at row " + std::to_string(floor) + ")");
  }
  if (touching > rows / 10)
    a.quality.emplace_back(crotch ? "legs_touching" : "lower_body_one_part");

  for (auto [leg, prefix] : {std::pair{&right, "r_"}, std::pair{&left, "l_"}}) {
    const std::string p(prefix);
    const auto ankle =
        narrowestRow(*leg, floor - rowAt(o.ankle_to * h), floor - rowAt(o.ankle_from * h));
    if (!ankle)
      return fail("no " + std::string(p == "l_" ? "left" : "right") + " ankle above the foot");
    const int knee = rowAt(hip_row + o.knee_ratio * (*ankle - hip_row));
    const auto hip_x =
        axisAt(*leg, start + rowAt(o.axis_margin * h), knee - rowAt(o.axis_margin * h), hip_row);
    if (!hip_x || knee <= start) {
      return fail("the " + std::string(p == "l_" ? "left" : "right") +
                  " thigh is too short for its axis (the crotch at row " + std::to_string(start) +
                  ", the knee at row " + std::to_string(knee) + ")");
    }
    a.joints[p + "hip"] = {*hip_x, static_cast<double>(hip_row)};
    a.joints[p + "knee"] = {middleNear(*leg, knee), static_cast<double>(knee)};
    a.joints[p + "ankle"] = {middleNear(*leg, *ankle), static_cast<double>(*ankle)};
  }
  a.leg_outlines = {right.polygon(), left.polygon()};
}

void locateSideLegJoints(const Silhouette& s, const LegOptions& o, ViewAnalysis& a) {
  const cv::Mat& mask = s.mask;
  const auto [h, top, floor, x0, x1] = boxOf(s);
  a.floor_row = floor;
  auto fail = [&](const std::string& reason) { a.failure = StepFailure{"leg joints", reason}; };
  // The legs overlap in this view: the outline is both legs' together, its front the
  // foremost leg's and its back the rearmost's. Both feet stand on the booth's spot, side by
  // side across the camera's view, so the far leg's joints are taken at the near leg's depth;
  // their heights come from the front view, which sees the legs apart.
  const int hip_row = top + rowAt(o.hip_from_top * h);
  LegOutline body{hip_row, {}, {}};
  int lo = x0, hi = x1;
  {
    const std::vector<Run> runs = runsOfRow(mask, hip_row, x0, x1);
    if (runs.empty())
      return fail("no lower body at row " + std::to_string(hip_row));
    const auto widest = std::max_element(runs.begin(), runs.end(), [](const Run& p, const Run& q) {
      return p.end - p.begin < q.end - q.begin;
    });
    lo = widest->begin;
    hi = widest->end;
  }
  for (int y = hip_row; y <= floor; ++y) {
    int b = x1, e = x0;
    for (const Run& r : runsOfRow(mask, y, x0, x1)) {
      if (r.end > lo && r.begin < hi) {  // overlaps the row above's extent
        b = std::min(b, r.begin);
        e = std::max(e, r.end);
      }
    }
    if (b >= e)
      break;
    body.begin.push_back(b);
    body.end.push_back(e);
    lo = b;
    hi = e;
  }
  if (body.bottom_row() < floor)
    return fail("the lower body cannot be followed below row " +
                std::to_string(body.bottom_row() + 1));
  const auto ankle =
      narrowestRow(body, floor - rowAt(o.ankle_to * h), floor - rowAt(o.ankle_from * h));
  if (!ankle)
    return fail("no ankle above the feet");
  const int knee = rowAt(hip_row + o.knee_ratio * (*ankle - hip_row));
  const double knee_x = middleNear(body, knee);
  const double ankle_x = middleNear(body, *ankle);
  for (const char* p : {"l_", "r_"}) {
    a.joints[std::string(p) + "knee"] = {knee_x, static_cast<double>(knee)};
    a.joints[std::string(p) + "ankle"] = {ankle_x, static_cast<double>(*ankle)};
  }
  // The near foot's heel and toe: the soles' rearmost and foremost pixels; the toe is the end
  // farther from the ankle (a foot reaches about three times as far forward of the ankle as
  // behind it).
  cv::Point2d first{1e9, 0}, last{-1e9, 0};
  for (int y = floor - std::max(1, rowAt(o.sole_band * h)); y <= floor; ++y) {
    const auto i = static_cast<size_t>(y - body.top_row);
    if (body.begin[i] < first.x)
      first = {static_cast<double>(body.begin[i]), static_cast<double>(y)};
    if (body.end[i] - 1 > last.x)
      last = {static_cast<double>(body.end[i] - 1), static_cast<double>(y)};
  }
  const bool toe_last = last.x - ankle_x > ankle_x - first.x;
  a.joints["r_heel"] = toe_last ? first : last;
  a.joints["r_toe"] = toe_last ? last : first;
  a.leg_outlines = {body.polygon()};
}

}  // namespace bodybooth::vision
