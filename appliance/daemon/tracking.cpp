#include "appliance/daemon/tracking.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace bodybooth::daemon {
namespace v1 = wire::v1;

namespace {

void need(bool ok, const std::string& field, const std::string& what) {
  if (!ok)
    throw std::invalid_argument("tracking model: " + field + " " + what);
}

vision::ArmModel armOf(const v1::TrackedArm& a, const std::string& name,
                       const v1::TrackingModel& m) {
  need(std::isfinite(a.shoulder_x()) && std::isfinite(a.shoulder_y()) && a.shoulder_x() >= 0 &&
           a.shoulder_y() >= 0 && a.shoulder_x() < m.width() && a.shoulder_y() < m.height(),
       name + ".shoulder", "must be inside the image");
  for (const auto& [field, v] :
       {std::pair{"upper_px", a.upper_px()}, {"lower_px", a.lower_px()}, {"hand_px", a.hand_px()}})
    need(std::isfinite(v) && v > 0 && v < m.width(), name + "." + field,
         "must be a length in pixels");
  need(a.outward() == 1 || a.outward() == -1, name + ".outward", "must be 1 or -1");
  for (const auto& [field, v] :
       {std::pair{"upper_offset_px", a.upper_offset_px()}, {"fore_offset_px", a.fore_offset_px()}})
    need(std::isfinite(v) && std::abs(v) < 0.5 * a.lower_px(), name + "." + field,
         "must be an offset within the arm");
  vision::ArmModel arm{
      {a.shoulder_x(), a.shoulder_y()}, a.upper_px(), a.lower_px(), a.hand_px(), a.outward()};
  arm.upper_offset_px = a.upper_offset_px();
  arm.fore_offset_px = a.fore_offset_px();
  return arm;
}

}  // namespace

vision::TrackingModel trackingModelOf(const v1::TrackingModel& m) {
  need(m.width() > 0 && m.height() > 0 && m.width() <= 16384 && m.height() <= 16384, "width/height",
       "must be an image size");
  need(m.has_left() && m.has_right(), "left/right", "are both required");
  vision::TrackingModel out;
  out.arms = {armOf(m.left(), "left", m), armOf(m.right(), "right", m)};
  need(out.arms[0].outward != out.arms[1].outward, "outward", "must differ between the arms");
  need(std::isfinite(m.neck_x()) && std::isfinite(m.neck_y()) && std::isfinite(m.head_top_x()) &&
           std::isfinite(m.head_top_y()) && m.head_top_y() < m.neck_y(),
       "head_top", "must be above the neck");
  out.neck = {m.neck_x(), m.neck_y()};
  out.head_top = {m.head_top_x(), m.head_top_y()};
  out.width = static_cast<int>(m.width());
  out.height = static_cast<int>(m.height());
  if (m.has_legs()) {
    const v1::LegsBand& l = m.legs();
    need(l.top_row() <= l.bottom_row() && l.bottom_row() < m.height(), "legs.top_row/bottom_row",
         "must be rows of the image, top first");
    need(std::isfinite(l.middle_x()) && l.middle_x() >= 0 && l.middle_x() < m.width(),
         "legs.middle_x", "must be inside the image");
    need(std::isfinite(l.width()) && l.width() > 0 && l.width() <= m.width(), "legs.width",
         "must be a width in pixels");
    out.legs = vision::RowBand{static_cast<int>(l.top_row()), static_cast<int>(l.bottom_row()),
                               l.middle_x(), l.width()};
  }
  return out;
}

booth::TrackingLimits trackingLimitsOf(const v1::StartTracking& start) {
  need(start.max_frames() > 0 || start.duration_ms() > 0, "limits",
       "are missing: give max_frames or duration_ms");
  need(start.max_frames() <= 1'000'000 && start.duration_ms() <= 24u * 3600 * 1000, "limits",
       "are out of range (at most 1000000 frames and 24 h)");
  return {static_cast<int>(start.max_frames()), booth::Millis(start.duration_ms())};
}

v1::TrackedFrame trackedFrameOf(uint64_t request_id, int index, int64_t sensor_timestamp_ns,
                                const vision::BodyTrack& track) {
  v1::TrackedFrame f;
  f.set_request_id(request_id);
  f.set_index(static_cast<uint32_t>(index));
  f.set_sensor_timestamp_ns(sensor_timestamp_ns);
  for (size_t a = 0; a < 2; ++a) {
    for (size_t j = 0; j < 3; ++j) {
      const vision::TrackedJoint& joint = track.arms[a].joint(j);
      v1::JointAngle* out = f.add_joints();
      out->set_arm(a == 0 ? "left" : "right");
      out->set_joint(vision::kJointNames[j]);
      out->set_tracked(joint.state == vision::JointState::Tracked);
      out->set_angle_deg(out->tracked() ? joint.angle_deg : 0.0);
      out->set_confidence(joint.confidence);
      out->set_reason(joint.reason);
    }
  }
  f.set_head_found(track.head_tilt_deg.has_value());
  f.set_head_tilt_deg(track.head_tilt_deg.value_or(0.0));
  f.set_legs_found(track.legs_shift_px.has_value());
  f.set_legs_shift_px(track.legs_shift_px.value_or(0.0));
  return f;
}

}  // namespace bodybooth::daemon
