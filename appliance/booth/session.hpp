// The scan state machine (DESIGN.md "The booth and one scan"): idle with background
// refreshes; on a press, the T-pose on both cameras from one trigger, the joint view, the
// arms-side view; on-device processing whose pose checks re-prompt a failed step (bounded);
// the scan package spooled atomically for the uplink. A long press cancels; every wait has a
// timeout; a failed scan is spooled with its partial outputs and raw captures.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "appliance/booth/hardware.hpp"
#include "appliance/pipeline/process_capture.hpp"
#include "appliance/vision/tracking.hpp"

namespace bodybooth::booth {

struct SessionConfig {
  Millis long_press{1500};       // a press held this long cancels
  Millis countdown{3000};        // after a prompt, before the trigger (the subject settles)
  Millis capture_timeout{2000};  // for the frames of one trigger
  std::chrono::microseconds trigger_pulse{1000};
  double max_skew_ms = 5.0;  // front/side sensor timestamps of the T-pose
  int max_retries = 2;       // re-prompts of one step, for a failed capture or pose check
  std::filesystem::path spool_dir;
  // The host's certificate (PEM): each scan is spooled sealed to it (SPOOL/<id>.sealed) and
  // its plain files removed, so that the booth cannot read back what it spooled. Empty: the
  // scan directories are spooled as they are.
  std::filesystem::path seal_to;
  pipeline::PipelineOptions pipeline;
  void check() const;  // throws std::invalid_argument naming the field
};

enum class Outcome { NoPress, Spooled, Failed, Cancelled };

struct SessionResult {
  Outcome outcome = Outcome::NoPress;
  std::filesystem::path scan_dir;  // the spooled package (Spooled and Failed)
  std::string error;               // "<step>: <reason>" for Failed
  std::vector<std::string> log;    // what happened, in order
};

// A tracking run's limits (at least one) and how it went.
struct TrackingLimits {
  int max_frames = 0;  // 0 = none
  Millis duration{0};  // 0 = none
};
struct TrackingResult {
  int frames = 0;       // tracked frames handed on
  int lost_joints = 0;  // joint × frame entries lost
  std::string ended;    // why it stopped: the limit, a press, the camera's frames ended
  std::string error;    // set when it could not run or a frame could not be tracked
};
// Called with each frame's index, its sensor timestamp and its tracking, as it is measured.
using TrackedFrameSink = std::function<void(int, int64_t, const vision::BodyTrack&)>;

class ScanSession {
 public:
  ScanSession(Cameras& cameras, Lines& lines, Prompter& prompter, SessionConfig config);

  // Background plates from both cameras, taken with auto controls which are then locked.
  // Call while the booth is empty (idle refresh). False, with the reason, on failure.
  bool refreshPlates(std::string& error);
  bool hasPlates() const { return !plate_front_.empty() && !plate_side_.empty(); }
  // The plates and the views of the latest scan (what is there of it), for the tuning
  // preview; the images are shared, not copied.
  pipeline::CaptureImages lastCapture() const { return {plate_front_, plate_side_, views_, {}}; }

  // Idle: waits up to `idle` for a short press (returns NoPress on timeout, so the caller
  // can refresh the plates), then runs the whole scan.
  SessionResult runOnce(Millis idle);
  // The whole scan at once, as after a press (a scan the host asked for); `result` carries
  // the log so far.
  SessionResult runScan(SessionResult result = {});
  // Joint tracking (§7.2) on the front camera in video mode: each frame tracked against the
  // front plate with a scan's model and handed to `sink` at once. Ends at a limit, at a
  // press of the button or when the camera gives no more frames; busy LED meanwhile.
  TrackingResult track(const vision::TrackingModel& model, TrackingLimits limits,
                       const TrackedFrameSink& sink);

 private:
  enum class Wait { Elapsed, Cancelled };
  Wait waitCancellable(Millis duration, SessionResult& result);
  // Prompts `step` (saying `why` when it is taken again) and captures it, retrying a failed
  // capture; false with `error` when it still fails.
  bool captureStep(scan::ViewId step, const std::string& why, SessionResult& result,
                   std::string& error);
  std::filesystem::path spool(const std::filesystem::path& work, const std::string& scan_id);

  Cameras& cameras_;
  Lines& lines_;
  Prompter& prompter_;
  SessionConfig config_;
  cv::Mat plate_front_, plate_side_;
  LedPattern idle_leds_ = LedPattern::Ready;  // Error after a failed scan
  std::map<scan::ViewId, cv::Mat> views_;
};

// Scans a crash or kill -9 interrupted leave as .incoming-<id> in the spool: moved to
// spool_dir/interrupted/ (kept for inspection, never uploaded), or removed when `keep` is
// false (a booth that seals its spool keeps no one's images in the clear). Returns where
// they went (or what was removed).
std::vector<std::filesystem::path> setAsideInterrupted(const std::filesystem::path& spool_dir,
                                                       bool keep = true);

// The step that takes a view: "tpose" for the front and side views, "joint", "arms_side".
std::string stepOf(scan::ViewId view);

}  // namespace bodybooth::booth
