// `bodybooth-host track`: joint tracking in a video (thesis §7.2): every frame segmented
// against the booth's background, both arms tracked with the shoulders and arm lengths of
// a scan (vision/tracking.hpp) and moved sideways with the legs, angles smoothed over time,
// and written as angles.csv, angles.json (with confidences, the 2D joints and the legs'
// shift) and an overlay PNG per frame.
//
// The frames, the background and the scan may come at different resolutions of the same
// camera (e.g. half-size video of a full-size scan): everything is scaled to the frames.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "appliance/vision/tracking.hpp"
#include "common/scan/manifest.hpp"

namespace bodybooth::motion {

class TrackError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TrackRequest {
  std::filesystem::path scan_dir;    // a scan package (front view joints, body parameters)
  std::filesystem::path background;  // the empty booth, front camera
  std::filesystem::path video;       // a video file or a directory of frames (sorted by name)
  std::filesystem::path out_dir;
  bool overlays = true;
  // Centred [1 2 1] smoothing of each angle over the neighbouring tracked frames.
  bool smooth = true;
};

struct FrameAngles {
  std::string frame;                     // frame file name, or the video's frame number
  std::array<vision::ArmTrack, 2> arms;  // left, right (the subject's)
  std::optional<double> head_tilt_deg;   // head top's sideways lean about the neck's base
  std::optional<double> legs_shift_px;   // the body's sideways shift since the scan
};

struct TrackResult {
  std::vector<FrameAngles> frames;
  int lost_joints = 0;  // joint × frame entries reported lost
};

// A scan package's manifest; throws TrackError naming the file and the problem.
scan::Manifest readScan(const std::filesystem::path& scan_dir);
// The front view's shoulders, arm lengths, neck joint and head top of a scan; throws
// TrackError naming the scan (`scan_dir`) and what it lacks.
vision::TrackingModel trackingModel(const scan::Manifest& manifest,
                                    const std::filesystem::path& scan_dir);

// Throws TrackError naming the file and the problem (unreadable video, background of
// another aspect ratio, a scan without the needed joints); a frame without a subject is
// not an error: its joints are lost.
TrackResult track(const TrackRequest& request, const vision::TrackOptions& options = {});

}  // namespace bodybooth::motion
