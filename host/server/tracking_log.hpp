// A tracking run's angles on the host, written as a booth streams them (the booth's tracking
// mode): DIR/angles.csv in the format of `bodybooth-host track` (frame,arm,joint,angle_deg,
// state) and DIR/frames.csv (frame,sensor_timestamp_ns,head_tilt_deg,legs_shift_px; a figure
// the frame did not measure is empty). Each frame is flushed as it arrives, so the files can
// be followed while the run goes on; close() syncs them.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "common/wire/frame.hpp"

namespace bodybooth::server {

class TrackingLog {
 public:
  // Creates `dir` and both files; throws std::runtime_error naming what cannot be written.
  explicit TrackingLog(std::filesystem::path dir);
  ~TrackingLog();
  TrackingLog(const TrackingLog&) = delete;
  TrackingLog& operator=(const TrackingLog&) = delete;

  // Appends one frame; a malformed one (not the six joints, an angle that is not finite) is
  // refused with std::invalid_argument naming what is wrong, and nothing of it is written.
  void add(const wire::v1::TrackedFrame& frame);
  void close();  // flushes and fsyncs both files and the directory

  const std::filesystem::path& dir() const { return dir_; }
  int frames() const { return frames_; }
  int lost() const { return lost_; }

 private:
  std::filesystem::path dir_;
  std::FILE* angles_ = nullptr;
  std::FILE* times_ = nullptr;
  int frames_ = 0, lost_ = 0;
};

}  // namespace bodybooth::server
