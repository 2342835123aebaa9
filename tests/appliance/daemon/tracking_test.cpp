// The tracking mode's wire side on the booth: the host's tracking model validated field by
// field, and each tracked frame laid out as the host's log reads it.
#include "appliance/daemon/tracking.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bodybooth::daemon {
namespace {

namespace v1 = wire::v1;

v1::TrackingModel goodModel() {
  v1::TrackingModel m;
  m.set_width(1280);
  m.set_height(960);
  for (v1::TrackedArm* a : {m.mutable_left(), m.mutable_right()}) {
    a->set_shoulder_x(a == m.mutable_left() ? 700 : 580);
    a->set_shoulder_y(300);
    a->set_upper_px(150);
    a->set_lower_px(140);
    a->set_hand_px(90);
    a->set_outward(a == m.mutable_left() ? 1 : -1);
  }
  m.set_neck_x(640);
  m.set_neck_y(250);
  m.set_head_top_x(641);
  m.set_head_top_y(120);
  return m;
}

std::string refusal(const v1::TrackingModel& m) {
  try {
    trackingModelOf(m);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(TrackingWireTest, TheModelIsReadAndEachBadFieldNamed) {
  const vision::TrackingModel m = trackingModelOf(goodModel());
  EXPECT_EQ(m.width, 1280);
  EXPECT_EQ(m.arms[0].outward, 1);
  EXPECT_DOUBLE_EQ(m.arms[1].shoulder.x(), 580);
  EXPECT_DOUBLE_EQ(m.arms[0].hand_px, 90);
  EXPECT_DOUBLE_EQ(m.head_top.y(), 120);
  EXPECT_DOUBLE_EQ(m.arms[0].fore_offset_px, 0);  // none sent: the bones on the centre lines
  v1::TrackingModel offsets = goodModel();
  offsets.mutable_left()->set_upper_offset_px(6.5);
  offsets.mutable_left()->set_fore_offset_px(3.2);
  EXPECT_DOUBLE_EQ(trackingModelOf(offsets).arms[0].upper_offset_px, 6.5);
  EXPECT_DOUBLE_EQ(trackingModelOf(offsets).arms[0].fore_offset_px, 3.2);

  v1::TrackingModel bad = goodModel();
  bad.set_width(0);
  EXPECT_EQ(refusal(bad), "tracking model: width/height must be an image size");
  bad = goodModel();
  bad.clear_right();
  EXPECT_EQ(refusal(bad), "tracking model: left/right are both required");
  bad = goodModel();
  bad.mutable_left()->set_shoulder_x(2000);
  EXPECT_EQ(refusal(bad), "tracking model: left.shoulder must be inside the image");
  bad = goodModel();
  bad.mutable_right()->set_lower_px(std::nan(""));
  EXPECT_EQ(refusal(bad), "tracking model: right.lower_px must be a length in pixels");
  bad = goodModel();
  bad.mutable_right()->set_outward(1);
  EXPECT_EQ(refusal(bad), "tracking model: outward must differ between the arms");
  bad = goodModel();
  bad.mutable_left()->set_fore_offset_px(std::nan(""));
  EXPECT_EQ(refusal(bad), "tracking model: left.fore_offset_px must be an offset within the arm");
  bad = goodModel();
  bad.mutable_right()->set_upper_offset_px(-80);
  EXPECT_EQ(refusal(bad), "tracking model: right.upper_offset_px must be an offset within the arm");
  bad = goodModel();
  bad.set_head_top_y(400);
  EXPECT_EQ(refusal(bad), "tracking model: head_top must be above the neck");
}

TEST(TrackingWireTest, TheLegsBandIsOptionalAndChecked) {
  EXPECT_FALSE(trackingModelOf(goodModel()).legs);
  v1::TrackingModel m = goodModel();
  v1::LegsBand* legs = m.mutable_legs();
  legs->set_top_row(760);
  legs->set_bottom_row(800);
  legs->set_middle_x(639.5);
  legs->set_width(140);
  const auto band = trackingModelOf(m).legs;
  ASSERT_TRUE(band);
  EXPECT_EQ(band->top_row, 760);
  EXPECT_EQ(band->bottom_row, 800);
  EXPECT_DOUBLE_EQ(band->middle_x, 639.5);
  EXPECT_DOUBLE_EQ(band->width, 140);

  legs->set_bottom_row(960);
  EXPECT_EQ(refusal(m),
            "tracking model: legs.top_row/bottom_row must be rows of the image, top first");
  legs->set_bottom_row(700);
  EXPECT_EQ(refusal(m),
            "tracking model: legs.top_row/bottom_row must be rows of the image, top first");
  legs->set_bottom_row(800);
  legs->set_middle_x(std::nan(""));
  EXPECT_EQ(refusal(m), "tracking model: legs.middle_x must be inside the image");
  legs->set_middle_x(639.5);
  legs->set_width(0);
  EXPECT_EQ(refusal(m), "tracking model: legs.width must be a width in pixels");
}

TEST(TrackingWireTest, LimitsAreRequired) {
  v1::StartTracking start;
  EXPECT_THROW(trackingLimitsOf(start), std::invalid_argument);
  start.set_duration_ms(5000);
  const booth::TrackingLimits l = trackingLimitsOf(start);
  EXPECT_EQ(l.max_frames, 0);
  EXPECT_EQ(l.duration.count(), 5000);
  start.set_max_frames(2'000'000);
  EXPECT_THROW(trackingLimitsOf(start), std::invalid_argument);
}

TEST(TrackingWireTest, AFrameCarriesSixJointsInOrder) {
  vision::BodyTrack t;
  t.arms[0].shoulder_joint = {vision::JointState::Tracked, -40.5, 0.9, ""};
  t.arms[0].elbow_joint = {vision::JointState::Tracked, 12.0, 0.8, ""};
  t.arms[1].wrist_joint = {vision::JointState::Lost, 0, 0, "hand against the body"};
  t.head_tilt_deg = 3.5;
  t.legs_shift_px = -2.25;
  const v1::TrackedFrame f = trackedFrameOf(7, 3, 123456789, t);
  EXPECT_EQ(f.request_id(), 7u);
  EXPECT_EQ(f.index(), 3u);
  EXPECT_EQ(f.sensor_timestamp_ns(), 123456789);
  ASSERT_EQ(f.joints_size(), 6);
  const char* arms[] = {"left", "left", "left", "right", "right", "right"};
  const char* joints[] = {"shoulder", "elbow", "wrist", "shoulder", "elbow", "wrist"};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(f.joints(i).arm(), arms[i]);
    EXPECT_EQ(f.joints(i).joint(), joints[i]);
  }
  EXPECT_TRUE(f.joints(0).tracked());
  EXPECT_DOUBLE_EQ(f.joints(0).angle_deg(), -40.5);
  EXPECT_FALSE(f.joints(5).tracked());
  EXPECT_EQ(f.joints(5).reason(), "hand against the body");
  EXPECT_TRUE(f.head_found());
  EXPECT_DOUBLE_EQ(f.head_tilt_deg(), 3.5);
  EXPECT_TRUE(f.legs_found());
  EXPECT_DOUBLE_EQ(f.legs_shift_px(), -2.25);
  t.legs_shift_px.reset();
  EXPECT_FALSE(trackedFrameOf(7, 4, 123456790, t).legs_found());
}

}  // namespace
}  // namespace bodybooth::daemon
