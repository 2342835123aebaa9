#include "host/server/tracking_log.hpp"

#include <unistd.h>

#include <array>
#include <cmath>
#include <stdexcept>

#include "appliance/vision/tracking.hpp"
#include "common/scan/scan_dir.hpp"

namespace bodybooth::server {
namespace fs = std::filesystem;

namespace {

std::FILE* openFile(const fs::path& p, const char* header) {
  std::FILE* f = std::fopen(p.c_str(), "w");
  if (!f || std::fputs(header, f) < 0) {
    if (f)
      std::fclose(f);
    throw std::runtime_error(p.string() + ": cannot write");
  }
  return f;
}

void syncFile(std::FILE* f, const fs::path& p) {
  if (std::fflush(f) != 0 || ::fsync(fileno(f)) != 0)
    throw std::runtime_error(p.string() + ": cannot write");
}

}  // namespace

TrackingLog::TrackingLog(fs::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec)
    throw std::runtime_error(dir_.string() + ": " + ec.message());
  angles_ = openFile(dir_ / "angles.csv", "frame,arm,joint,angle_deg,state\n");
  try {
    times_ =
        openFile(dir_ / "frames.csv", "frame,sensor_timestamp_ns,head_tilt_deg,legs_shift_px\n");
  } catch (...) {
    std::fclose(angles_);
    throw;
  }
}

TrackingLog::~TrackingLog() {
  if (angles_)
    std::fclose(angles_);
  if (times_)
    std::fclose(times_);
}

void TrackingLog::add(const wire::v1::TrackedFrame& frame) {
  static const std::array<const char*, 2> kArms = {"left", "right"};
  if (frame.joints_size() != 6)
    throw std::invalid_argument("tracked frame " + std::to_string(frame.index()) + ": " +
                                std::to_string(frame.joints_size()) + " joints, not 6");
  std::string rows;
  int lost = 0;
  for (int i = 0; i < 6; ++i) {
    const auto& j = frame.joints(i);
    if (j.arm() != kArms[static_cast<size_t>(i / 3)] ||
        j.joint() != vision::kJointNames[static_cast<size_t>(i % 3)])
      throw std::invalid_argument("tracked frame " + std::to_string(frame.index()) + ": joint " +
                                  std::to_string(i) + " is " + j.arm() + " " + j.joint() +
                                  ", not " + kArms[static_cast<size_t>(i / 3)] + " " +
                                  vision::kJointNames[static_cast<size_t>(i % 3)]);
    if (j.tracked() && !std::isfinite(j.angle_deg()))
      throw std::invalid_argument("tracked frame " + std::to_string(frame.index()) + ": " +
                                  j.arm() + " " + j.joint() + ": the angle is not a number");
    char line[96];
    if (j.tracked())
      std::snprintf(line, sizeof line, "%u,%s,%s,%.2f,tracked\n", frame.index(), j.arm().c_str(),
                    j.joint().c_str(), j.angle_deg());
    else
      std::snprintf(line, sizeof line, "%u,%s,%s,,lost\n", frame.index(), j.arm().c_str(),
                    j.joint().c_str());
    rows += line;
    lost += j.tracked() ? 0 : 1;
  }
  // Optional figures: empty when the frame did not measure them.
  auto figure = [](bool found, double v) {
    char text[32] = "";
    if (found && std::isfinite(v))
      std::snprintf(text, sizeof text, "%.2f", v);
    return std::string(text);
  };
  char times[128];
  std::snprintf(times, sizeof times, "%u,%lld,%s,%s\n", frame.index(),
                static_cast<long long>(frame.sensor_timestamp_ns()),
                figure(frame.head_found(), frame.head_tilt_deg()).c_str(),
                figure(frame.legs_found(), frame.legs_shift_px()).c_str());
  if (std::fputs(rows.c_str(), angles_) < 0 || std::fputs(times, times_) < 0 ||
      std::fflush(angles_) != 0 || std::fflush(times_) != 0)
    throw std::runtime_error(dir_.string() + ": cannot write");
  ++frames_;
  lost_ += lost;
}

void TrackingLog::close() {
  syncFile(angles_, dir_ / "angles.csv");
  syncFile(times_, dir_ / "frames.csv");
  scan::syncDirectory(dir_);
}

}  // namespace bodybooth::server
