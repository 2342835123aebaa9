#include "appliance/booth/session.hpp"

#include <cmath>
#include <optional>
#include <set>
#include <stdexcept>

#include "appliance/uplink/uplink.hpp"
#include "common/scan/scan_dir.hpp"
#include "common/seal/seal.hpp"
#include "common/wire/package.hpp"

namespace bodybooth::booth {
namespace {

namespace fs = std::filesystem;
using scan::ViewId;

// The views a step takes, and with which cameras.
struct StepViews {
  bool front = false, side = false;
  ViewId front_view = ViewId::Front;
};
StepViews viewsOf(ViewId step) {
  if (step == ViewId::Front || step == ViewId::Side)
    return {true, true, ViewId::Front};
  return {true, false, step};
}

}  // namespace

std::string stepOf(ViewId view) {
  return view == ViewId::Front || view == ViewId::Side ? "tpose"
                                                       : std::string(scan::viewName(view));
}

void SessionConfig::check() const {
  auto positive = [](Millis v, const char* name) {
    if (v.count() <= 0 || v.count() > 600000)
      throw std::invalid_argument(std::string("booth config: ") + name +
                                  " must be in (0, 600000] ms");
  };
  positive(long_press, "long_press_ms");
  positive(capture_timeout, "capture_timeout_ms");
  if (countdown.count() < 0 || countdown.count() > 60000)
    throw std::invalid_argument("booth config: countdown_ms must be in [0, 60000]");
  if (trigger_pulse.count() <= 0 || trigger_pulse.count() > 100000)
    throw std::invalid_argument("booth config: trigger_pulse_us must be in (0, 100000]");
  if (!(max_skew_ms > 0 && max_skew_ms <= 1000))
    throw std::invalid_argument("booth config: max_skew_ms must be in (0, 1000]");
  if (max_retries < 0 || max_retries > 10)
    throw std::invalid_argument("booth config: max_retries must be in [0, 10]");
  if (spool_dir.empty())
    throw std::invalid_argument("booth config: spool_dir is not set");
  pipeline.check();
}

ScanSession::ScanSession(Cameras& cameras, Lines& lines, Prompter& prompter, SessionConfig config)
    : cameras_(cameras), lines_(lines), prompter_(prompter), config_(std::move(config)) {
  config_.check();
}

bool ScanSession::refreshPlates(std::string& error) {
  cameras_.unlockControls();
  cameras_.arm(true, true);
  lines_.pulseTriggers(config_.trigger_pulse);
  const Cameras::Pair pair = cameras_.collect(config_.capture_timeout);
  if (!pair.front || !pair.side) {
    error = "background plates: " + (pair.error.empty() ? "a camera gave no frame" : pair.error);
    return false;
  }
  cameras_.lockControls();
  plate_front_ = pair.front->image;
  plate_side_ = pair.side->image;
  return true;
}

TrackingResult ScanSession::track(const vision::TrackingModel& model, TrackingLimits limits,
                                  const TrackedFrameSink& sink) {
  TrackingResult out;
  if (limits.max_frames < 0 || limits.duration.count() < 0 ||
      (limits.max_frames == 0 && limits.duration.count() == 0)) {
    out.error = "tracking needs a frame limit or a duration";
    return out;
  }
  if (!hasPlates() && !refreshPlates(out.error))
    return out;
  std::optional<vision::BodyTracker> tracker;
  try {
    tracker.emplace(plate_front_, model, vision::TrackOptions{}, config_.pipeline.segmentation,
                    config_.pipeline.silhouette);
  } catch (const std::invalid_argument& e) {
    out.error = std::string("tracking: ") + e.what();
    return out;
  }
  lines_.setLeds(LedPattern::Busy);
  cameras_.setVideoMode(true);
  const auto start = std::chrono::steady_clock::now();
  while (true) {
    if (limits.max_frames > 0 && out.frames >= limits.max_frames) {
      out.ended = std::to_string(out.frames) + " frames";
      break;
    }
    if (limits.duration.count() > 0 &&
        std::chrono::steady_clock::now() - start >= limits.duration) {
      out.ended = std::to_string(limits.duration.count()) + " ms";
      break;
    }
    if (const auto ev = lines_.waitButton(Millis(0)); ev && ev->pressed) {
      out.ended = "the button was pressed";
      break;
    }
    cameras_.arm(true, false);
    lines_.pulseTriggers(config_.trigger_pulse);
    const Cameras::Pair pair = cameras_.collect(config_.capture_timeout);
    if (!pair.front) {
      out.ended = "no frame: " + (pair.error.empty() ? "the front camera gave none" : pair.error);
      break;
    }
    vision::BodyTrack t;
    try {
      t = tracker->track(pair.front->image);
    } catch (const std::invalid_argument& e) {
      out.error = "tracking: frame " + std::to_string(out.frames) + ": " + e.what();
      break;
    }
    for (const vision::ArmTrack& arm : t.arms) {
      for (size_t j = 0; j < 3; ++j)
        out.lost_joints += arm.joint(j).state == vision::JointState::Lost ? 1 : 0;
    }
    sink(out.frames, pair.front->sensor_timestamp_ns, t);
    ++out.frames;
  }
  cameras_.setVideoMode(false);
  lines_.setLeds(idle_leds_);
  return out;
}

ScanSession::Wait ScanSession::waitCancellable(Millis duration, SessionResult& result) {
  Millis left = duration;
  while (left.count() > 0) {
    const auto start = std::chrono::steady_clock::now();
    const auto ev = lines_.waitButton(left);
    if (!ev)
      return Wait::Elapsed;
    if (ev->pressed) {
      // Held past long_press (no release in time): cancel.
      const auto release = lines_.waitButton(config_.long_press);
      if (!release || release->pressed || release->at - ev->at >= config_.long_press) {
        result.log.push_back("long press: cancelled");
        return Wait::Cancelled;
      }
      result.log.push_back("short press ignored during the countdown");
    }
    left -= std::chrono::duration_cast<Millis>(std::chrono::steady_clock::now() - start);
    // A scripted backend returns at once: never spin on its events.
    left -= Millis(1);
  }
  return Wait::Elapsed;
}

bool ScanSession::captureStep(ViewId step, const std::string& why, SessionResult& result,
                              std::string& error) {
  const StepViews v = viewsOf(step);
  const std::string name = stepOf(step);
  std::string reason = why;
  for (int attempt = 0; attempt <= config_.max_retries; ++attempt) {
    lines_.setLeds(LedPattern::Prompt);
    prompter_.prompt(name, reason);
    reason = "the picture did not come out: hold the pose, once more";
    result.log.push_back(name + ": prompt" + (attempt > 0 ? " (again)" : ""));
    if (waitCancellable(config_.countdown, result) == Wait::Cancelled) {
      error = "cancelled";
      return false;
    }
    lines_.setLeds(LedPattern::Busy);
    prompter_.working("capturing");
    cameras_.arm(v.front, v.side);
    lines_.pulseTriggers(config_.trigger_pulse);
    const Cameras::Pair pair = cameras_.collect(config_.capture_timeout);
    if ((v.front && !pair.front) || (v.side && !pair.side)) {
      error = name + ": capture: " + (pair.error.empty() ? "no frame" : pair.error);
      result.log.push_back(error);
      continue;
    }
    if (v.front && v.side) {
      const double skew = std::abs(static_cast<double>(pair.front->sensor_timestamp_ns -
                                                       pair.side->sensor_timestamp_ns)) /
                          1e6;
      if (skew > config_.max_skew_ms) {
        error = name + ": capture: front/side skew " + std::to_string(skew) + " ms exceeds " +
                std::to_string(config_.max_skew_ms) + " ms";
        result.log.push_back(error);
        continue;
      }
      views_[ViewId::Side] = pair.side->image;
    }
    views_[v.front_view] = pair.front->image;
    result.log.push_back(name + ": captured");
    return true;
  }
  return false;
}

std::vector<fs::path> setAsideInterrupted(const fs::path& spool_dir, bool keep) {
  std::vector<fs::path> moved;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(spool_dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!e.is_directory() || !name.starts_with(".incoming-"))
      continue;
    if (!keep) {
      fs::remove_all(e.path());
      moved.push_back(e.path());
      continue;
    }
    const fs::path to = spool_dir / "interrupted" / name.substr(1);
    fs::create_directories(to.parent_path());
    fs::rename(e.path(), to);
    moved.push_back(to);
  }
  if (!moved.empty())
    scan::syncDirectory(spool_dir);
  return moved;
}

fs::path ScanSession::spool(const fs::path& work, const std::string& scan_id) {
  if (!config_.seal_to.empty()) {
    const fs::path sealed = config_.spool_dir / (scan_id + std::string(uplink::kSealedSuffix));
    wire::v1::ScanPackage package = wire::packScanDir(work);
    scan::writeFileAtomic(sealed, seal::sealPackage(package, config_.seal_to));
    package.Clear();
    fs::remove_all(work);
    scan::syncDirectory(config_.spool_dir);
    return sealed;
  }
  const fs::path final_dir = config_.spool_dir / scan_id;
  fs::rename(work, final_dir);
  scan::syncDirectory(config_.spool_dir);
  return final_dir;
}

SessionResult ScanSession::runOnce(Millis idle) {
  SessionResult result;
  lines_.setLeds(idle_leds_);
  // Idle: a short press starts a scan; a long one is ignored here.
  for (;;) {
    const auto ev = lines_.waitButton(idle);
    if (!ev)
      return result;  // NoPress
    if (!ev->pressed)
      continue;
    const auto release = lines_.waitButton(config_.long_press);
    if (release && !release->pressed && release->at - ev->at < config_.long_press)
      break;
    result.log.push_back("long press while idle: ignored");
  }
  result.log.push_back("press: scan starts");
  return runScan(std::move(result));
}

SessionResult ScanSession::runScan(SessionResult result) {
  auto finish = [&](Outcome outcome, const std::string& error) {
    result.outcome = outcome;
    result.error = error;
    // A failed scan keeps the error pattern lit while idle, until the next press.
    idle_leds_ = outcome == Outcome::Failed ? LedPattern::Error : LedPattern::Ready;
    lines_.setLeds(outcome == Outcome::Spooled ? LedPattern::Ready : LedPattern::Error);
    cameras_.unlockControls();
    return result;
  };
  std::string error;
  if (!hasPlates() && !refreshPlates(error))
    return finish(Outcome::Failed, error);
  cameras_.lockControls();
  views_.clear();
  fs::create_directories(config_.spool_dir);
  const fs::path work = config_.spool_dir / (".incoming-" + scan::newScanId());
  fs::create_directories(work / "raw");

  const ViewId steps[] = {ViewId::Front, ViewId::Joint, ViewId::ArmsSide};
  std::map<std::string, int> retries;
  std::map<ViewId, std::string> todo;  // step → why it is taken (again)
  for (ViewId step : steps)
    todo[step] = "";
  scan::Manifest manifest;
  for (int round = 0;; ++round) {
    for (ViewId step : steps) {
      if (!todo.contains(step))
        continue;
      if (!captureStep(step, todo[step], result, error)) {
        if (error == "cancelled") {
          fs::remove_all(work);
          return finish(Outcome::Cancelled, "");
        }
        manifest.scan_id = scan::newScanId();
        pipeline::stamp(manifest, config_.pipeline.provenance);
        manifest.errors.push_back({stepOf(step) + " step", error});
        scan::writeManifest(work, manifest);
        result.scan_dir = spool(work, manifest.scan_id);
        return finish(Outcome::Failed, error);
      }
    }
    // Raw captures are kept with every scan, so that a failed one can be looked into.
    scan::writeJpeg(work / "raw/background_front.jpg", plate_front_);
    scan::writeJpeg(work / "raw/background_side.jpg", plate_side_);
    for (const auto& [view, image] : views_) {
      scan::writeJpeg(work / "raw" / pipeline::captureImagePath("", view).filename(), image);
    }
    lines_.setLeds(LedPattern::Busy);
    prompter_.working("processing");
    // Camera frames: full-resolution colour (RGB888), none chroma-subsampled.
    pipeline::CaptureImages capture{plate_front_, plate_side_, views_, {}};
    manifest = pipeline::processCapture(capture, work, config_.pipeline);
    result.log.push_back("processing: " + std::to_string(manifest.errors.size()) + " errors");
    if (manifest.ok())
      break;
    // Pose checks: re-prompt the steps whose views failed, each a bounded number of times.
    // The front and arms-side arm joints take their lengths from the joint view: when it
    // failed, theirs are consequences, and only the joint view is taken again.
    todo.clear();
    const bool joint_failed = manifest.views[ViewId::Joint].error.has_value();
    for (const auto& [view, record] : manifest.views) {
      if (record.error && (!joint_failed || view == ViewId::Joint))
        todo.emplace(view == ViewId::Side ? ViewId::Front : view, record.error->reason);
    }
    bool exhausted = false;
    for (const auto& [step, why] : todo) {
      if (++retries[stepOf(step)] > config_.max_retries)
        exhausted = true;
    }
    if (exhausted) {
      const auto& e = manifest.errors.front();
      result.scan_dir = spool(work, manifest.scan_id);
      return finish(Outcome::Failed, e.step + ": " + e.reason);
    }
  }
  result.scan_dir = spool(work, manifest.scan_id);
  result.log.push_back("spooled: " + result.scan_dir.filename().string());
  return finish(Outcome::Spooled, "");
}

}  // namespace bodybooth::booth
