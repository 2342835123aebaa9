// The host's log of a streamed tracking run: rows in the track command's format as each
// frame arrives, malformed frames refused whole.
#include "host/server/tracking_log.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace bodybooth::server {
namespace {

namespace fs = std::filesystem;
namespace v1 = wire::v1;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

v1::TrackedFrame frame(uint32_t index) {
  v1::TrackedFrame f;
  f.set_index(index);
  f.set_sensor_timestamp_ns(1000 + index);
  for (const char* arm : {"left", "right"}) {
    for (const char* joint : {"shoulder", "elbow", "wrist"}) {
      v1::JointAngle* j = f.add_joints();
      j->set_arm(arm);
      j->set_joint(joint);
      j->set_tracked(std::string(joint) != "wrist");
      j->set_angle_deg(std::string(arm) == "left" ? 10.126 : -5.0);
    }
  }
  f.set_head_found(index == 0);
  f.set_head_tilt_deg(2.0);
  f.set_legs_found(index == 1);
  f.set_legs_shift_px(-1.25);
  return f;
}

TEST(TrackingLogTest, WritesEachFrameAsItArrives) {
  const fs::path dir =
      fs::temp_directory_path() / ("bodybooth-tracklog-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  TrackingLog log(dir / "run");
  log.add(frame(0));
  // Readable before the run ends.
  EXPECT_EQ(slurp(dir / "run/angles.csv"),
            "frame,arm,joint,angle_deg,state\n0,left,shoulder,10.13,tracked\n"
            "0,left,elbow,10.13,tracked\n0,left,wrist,,lost\n0,right,shoulder,-5.00,tracked\n"
            "0,right,elbow,-5.00,tracked\n0,right,wrist,,lost\n");
  log.add(frame(1));
  log.close();
  EXPECT_EQ(log.frames(), 2);
  EXPECT_EQ(log.lost(), 4);
  EXPECT_EQ(slurp(dir / "run/frames.csv"),
            "frame,sensor_timestamp_ns,head_tilt_deg,legs_shift_px\n0,1000,2.00,\n1,1001,,-1.25\n");

  v1::TrackedFrame short_frame = frame(2);
  short_frame.mutable_joints()->RemoveLast();
  EXPECT_THROW(log.add(short_frame), std::invalid_argument);
  v1::TrackedFrame swapped = frame(2);
  swapped.mutable_joints(0)->set_joint("elbow");
  EXPECT_THROW(log.add(swapped), std::invalid_argument);
  v1::TrackedFrame nan = frame(2);
  nan.mutable_joints(1)->set_angle_deg(std::nan(""));
  EXPECT_THROW(log.add(nan), std::invalid_argument);
  EXPECT_EQ(log.frames(), 2);  // nothing of a refused frame is written
  const std::string rows = slurp(dir / "run/angles.csv");
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 13);
  fs::remove_all(dir);
}

TEST(TrackingLogTest, AnUnwritableDirectoryIsNamed) {
  try {
    TrackingLog log("/proc/bodybooth-no/run");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/bodybooth-no/run"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bodybooth::server
