// bodyboothd: the appliance daemon. Waits for the button, runs the scan state machine and
// spools each scan package, which the uplink delivers to the host; refreshes the background
// plates while idle; answers the host's requests (status, parameters, background refresh,
// scan); reloads its configuration on SIGHUP and stops on SIGTERM; talks to systemd
// (Type=notify, watchdog).
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <openssl/evp.h>
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "appliance/booth/fakes.hpp"
#include "appliance/booth/session.hpp"
#include "appliance/camera/libcamera_cameras.hpp"
#include "appliance/daemon/config.hpp"
#include "appliance/daemon/lines.hpp"
#include "appliance/daemon/parameters.hpp"
#include "appliance/daemon/tracking.hpp"
#include "appliance/daemon/tuning.hpp"
#include "appliance/gpio/gpiod_lines.hpp"
#include "appliance/screen/screen.hpp"
#include "appliance/uplink/uplink.hpp"
#include "appliance/vision/segmentation.hpp"
#include "common/log/log.hpp"
#include "common/sys/memory.hpp"

namespace {
using namespace bodybooth;
namespace v1 = wire::v1;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The exit status when a camera stopped under libcamera (systemd restarts the daemon).
constexpr int kExitCameraStuck = 75;
// How long the subject's screen shows how a scan went before it welcomes the next person.
constexpr auto kResultShown = std::chrono::seconds(30);

std::atomic<bool> g_stop{false};
std::atomic<bool> g_reload{false};
std::atomic<bool> g_interrupt{false};

void onSignal(int sig) {
  (sig == SIGHUP ? g_reload : g_stop) = true;
  g_interrupt = true;
}

// The host's requests, handed from the uplink's thread to the daemon's loop, which applies
// them between scans. Status is answered at once from the last published state.
class Requests {
 public:
  struct Pending {
    v1::Request request;
    uplink::Responder respond;
  };
  void push(Pending p) {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(p));
  }
  std::optional<Pending> pop() {
    std::lock_guard lock(mutex_);
    if (queue_.empty())
      return std::nullopt;
    Pending p = std::move(queue_.front());
    queue_.pop_front();
    return p;
  }
  void publish(const v1::Status& status) {
    std::lock_guard lock(mutex_);
    status_ = status;
  }
  v1::Status status() const {
    std::lock_guard lock(mutex_);
    return status_;
  }

 private:
  mutable std::mutex mutex_;
  std::deque<Pending> queue_;
  v1::Status status_;
};

// One booth: its link, its hardware backends and its session, built from a configuration.
struct Booth {
  daemon::DaemonConfig config;
  std::string yaml;  // the running configuration, as text (parameters change it)
  std::unique_ptr<booth::Cameras> cameras;
  std::unique_ptr<booth::Lines> lines;
  std::unique_ptr<daemon::CommandPrompter> prompter;
  std::unique_ptr<daemon::ObservedLines> observed;  // `lines` as the session drives them
  std::unique_ptr<booth::ScanSession> session;
  std::unique_ptr<uplink::Uplink> link;
  std::function<void(booth::LedPattern)> leds_changed;  // set once by the daemon
  std::unique_ptr<daemon::ObservedPrompter> observed_prompter;
  daemon::ObservedPrompter::Shown shown;          // set once by the daemon
  std::function<void(v1::ScanResult)> on_result;  // set once by the daemon
  std::string hardware_error;                     // why there is no session ("" when there is one)

  // Applies a configuration. The link and the hardware are kept while their settings stay
  // the same (a device is held by one owner at a time); a replay starts its script again;
  // `reopen` reopens the hardware anyway (after a device fault). Hardware that cannot be
  // opened leaves the booth without a session, hardware_error saying why; the rest applies.
  void build(const daemon::DaemonConfig& c, std::string text, const uplink::RequestHandler& handler,
             bool reopen = false) {
    if (!link || !c.uplink || !config.uplink || !(*c.uplink == *config.uplink)) {
      link.reset();  // stops the old link; the spool keeps what it had not delivered
      if (c.uplink) {
        link = std::make_unique<uplink::Uplink>(*c.uplink, handler);
        link->onResult(on_result);
        link->start();
      }
    }
    const bool same_cameras = cameras && !reopen && c.camera_backend == config.camera_backend &&
                              c.camera_backend == "libcamera" && c.libcamera == config.libcamera;
    const bool same_lines =
        lines && !reopen && c.gpio_backend == config.gpio_backend &&
        (c.gpio_backend == "script" ? c.script_presses_ms == config.script_presses_ms
                                    : c.gpiod == config.gpiod);
    config = c;
    yaml = std::move(text);
    session.reset();
    hardware_error.clear();
    try {
      if (!same_lines) {
        lines.reset();
        if (config.gpio_backend == "libgpiod")
          lines = std::make_unique<gpio::GpiodLines>(config.gpiod);
        else
          lines = std::make_unique<daemon::TimedScriptLines>(config.script_presses_ms,
                                                             booth::Millis(200), g_interrupt);
      }
      if (!same_cameras) {
        cameras.reset();
        if (config.camera_backend == "libcamera") {
          auto cams = std::make_unique<camera::LibcameraCameras>(config.libcamera);
          for (const std::string& d : cams->describe()) {
            BB_LOG(camera, Info) << d;
          }
          cameras = std::move(cams);
        } else {
          cameras = std::make_unique<booth::ReplayCameras>(
              booth::ReplayCameras::captureDirectory(config.replay_dir),
              booth::ReplayCameras::videoFrames(config.replay_dir));
        }
      }
    } catch (const std::exception& e) {
      hardware_error = e.what();
      if (lines)
        lines->setLeds(booth::LedPattern::Error);
      if (leds_changed)
        leds_changed(booth::LedPattern::Error);
      return;
    }
    prompter = std::make_unique<daemon::CommandPrompter>(config.prompts);
    observed = std::make_unique<daemon::ObservedLines>(*lines, leds_changed);
    observed_prompter = std::make_unique<daemon::ObservedPrompter>(*prompter, shown);
    session = std::make_unique<booth::ScanSession>(*cameras, *observed, *observed_prompter,
                                                   config.session);
  }
};

const char* outcomeName(booth::Outcome o) {
  switch (o) {
    case booth::Outcome::NoPress:
      return "no press";
    case booth::Outcome::Spooled:
      return "spooled";
    case booth::Outcome::Failed:
      return "failed";
    case booth::Outcome::Cancelled:
      return "cancelled";
  }
  return "?";
}

class Daemon {
 public:
  explicit Daemon(std::filesystem::path config_path) : config_path_(std::move(config_path)) {
    b_.leds_changed = [this](booth::LedPattern p) {
      leds_ = p;
      publish(state_);
    };
    b_.on_result = [this](v1::ScanResult r) {
      std::lock_guard lock(result_mutex_);
      result_ = std::move(r);
    };
    b_.shown = [this](const std::string& phase, const std::string& step,
                      const std::string& reason) {
      if (phase == "pose") {
        if (state_ != "scanning")
          publish("scanning");  // a press started it
        show({{"phase", "pose"},
              {"step", step},
              {"reason", reason},
              {"countdown_ms", b_.config.session.countdown.count()}});
      } else {
        show({{"phase", phase}, {"step", step}});
      }
    };
  }

  int run() {
    struct sigaction sa {};
    sa.sa_handler = onSignal;
    sigaction(SIGHUP, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGINT, &sa, nullptr);
    std::signal(SIGPIPE, SIG_IGN);  // a host gone mid-write is an error code, not our end
    try {
      const std::string text = config::readConfigFile(config_path_);
      b_.build(daemon::parseConfig(text, config_path_.string()), text, handler());
    } catch (const std::exception& e) {
      std::cerr << "bodyboothd: " << e.what() << "\n";
      return 1;
    }

    try {
      const bool sealed = !b_.config.session.seal_to.empty();
      for (const auto& p : booth::setAsideInterrupted(b_.config.session.spool_dir, !sealed)) {
        BB_LOG(booth, Warning) << "an interrupted scan was "
                               << (sealed ? "removed (the spool is sealed): " : "set aside: ")
                               << p.string();
      }
    } catch (const std::exception& e) {
      BB_LOG(booth, Error) << "spool " << b_.config.session.spool_dir.string() << ": " << e.what();
    }
    if (b_.config.screen.enabled) {
      try {
        screen_ = std::make_unique<screen::ScreenServer>(b_.config.screen);
        std::cout << "screen on http://" << b_.config.screen.listen_address << ":"
                  << screen_->port() << "/" << std::endl;
      } catch (const std::exception& e) {
        std::cerr << "bodyboothd: " << e.what() << "\n";
        return 1;
      }
    }
    uint64_t watchdog_us = 0;
    const bool watchdog = sd_watchdog_enabled(0, &watchdog_us) > 0;
    refreshPlates();
    sd_notifyf(0, "READY=1\nSTATUS=idle, booth %s", b_.config.appliance_id.c_str());
    BB_LOG(booth, Info) << "bodyboothd ready: booth " << b_.config.appliance_id << ", spool "
                        << b_.config.session.spool_dir.string()
                        << (b_.config.uplink ? ", uplink to " + b_.config.uplink->host + ":" +
                                                   std::to_string(b_.config.uplink->port)
                                             : ", no uplink (scans stay in the spool)")
                        << ", segmentation kernel " << vision::plateKernelName();
    publish("idle");
    while (!g_stop) {
      if (g_reload.exchange(false))
        reload();
      bool scan_requested = false;
      while (auto p = requests_.pop()) {
        scan_requested |= apply(*p);
      }
      g_interrupt = false;
      tickScreen();
      // Short idle waits keep requests and the watchdog served; button edges queue meanwhile.
      booth::Millis idle = booth::Millis(250);
      if (watchdog)
        idle = std::min(idle, booth::Millis(static_cast<long>(watchdog_us / 2000)));
      if (!b_.session) {
        // A device is missing or failed: keep serving (status, parameters, the uplink) and
        // try it again every few seconds until it is back.
        hardwareFault(idle);
        if (watchdog)
          sd_notify(0, "WATCHDOG=1");
        continue;
      }
      if (pending_tracking_) {
        runTracking(watchdog);
        if (b_.config.camera_backend == "replay")
          b_.build(b_.config, b_.yaml, handler());  // the replayed video starts again
        continue;
      }
      booth::SessionResult r;
      try {
        if (scan_requested) {
          publish("scanning");
          r = b_.session->runScan();
        } else {
          r = b_.session->runOnce(idle);
        }
      } catch (const std::exception& e) {  // a device went away under the session
        b_.session.reset();
        b_.hardware_error = e.what();
        continue;
      }
      if (watchdog)
        sd_notify(0, "WATCHDOG=1");
      if (r.outcome == booth::Outcome::NoPress) {
        // Replayed plates never change (and a refresh would use up the replay's script).
        if (b_.config.camera_backend != "replay" &&
            Clock::now() - last_refresh_ >= b_.config.idle_refresh)
          refreshPlates();
        continue;
      }
      report(r);
      if (b_.config.exit_after_scans > 0 && scans_ >= b_.config.exit_after_scans)
        break;
      // A replayed booth starts its script again: plates first. A scan that failed on a
      // camera reopens the cameras, so that one that went away is found when it is back.
      const bool camera_fault = r.outcome == booth::Outcome::Failed &&
                                b_.config.camera_backend == "libcamera" &&
                                r.error.find("camera") != std::string::npos;
      if (camera_fault) {
        auto* cams = dynamic_cast<camera::LibcameraCameras*>(b_.cameras.get());
        if (cams && !cams->healthy()) {
          // libcamera 0.0.3 aborts when a camera whose device vanished is stopped: leave
          // it alone and let systemd (Restart=on-failure) start the daemon afresh, which
          // reports the missing camera and waits for it. The scan is already spooled.
          BB_LOG(booth, Error) << "a camera stopped delivering frames; bodyboothd restarts "
                                  "to open the cameras again";
          sd_notify(0, "STATUS=restarting: a camera stopped delivering frames");
          std::cout.flush();
          std::_Exit(kExitCameraStuck);
        }
      }
      if (b_.config.camera_backend == "replay" || camera_fault)
        b_.build(b_.config, b_.yaml, handler(), camera_fault);
      if (b_.session)
        refreshPlates();
    }
    const bool delivered = g_stop || !b_.link || drain();
    sd_notify(0, "STOPPING=1");
    b_.link.reset();
    return delivered ? 0 : 1;
  }

 private:
  uplink::RequestHandler handler() {
    return [this](const v1::Request& request, uplink::Responder respond) {
      if (request.has_status()) {
        v1::Reply r;
        r.set_request_id(request.request_id());
        r.set_ok(true);
        *r.mutable_status() = requests_.status();
        respond.reply(std::move(r));
        return;
      }
      requests_.push({request, std::move(respond)});  // the loop looks every 250 ms
    };
  }

  // Applies one request; true when it asks for a scan (run by the loop, replied after it).
  bool apply(Requests::Pending& p) {
    v1::Reply r;
    r.set_request_id(p.request.request_id());
    const v1::Request& q = p.request;
    if (q.has_set_parameter()) {
      try {
        const std::string text =
            daemon::setParameter(b_.yaml, q.set_parameter().key(), q.set_parameter().value());
        const daemon::DaemonConfig next =
            daemon::parseConfig(text, "parameter " + q.set_parameter().key());
        const std::string setting = q.set_parameter().key() + " = " + q.set_parameter().value();
        const bool could_scan = b_.session != nullptr;
        daemon::DaemonConfig before = b_.config;
        std::string before_text = b_.yaml;
        b_.build(next, text, handler());
        if (could_scan && !b_.session) {
          // A value the hardware refuses (a size the cameras do not give): a booth set
          // remotely stays usable, so the previous configuration comes back.
          r.set_message(setting + " refused: " + b_.hardware_error +
                        "; the previous value is kept");
          b_.build(before, std::move(before_text), handler(), true);
          BB_LOG(booth, Error) << "parameter from the host " << r.message();
        } else {
          r.set_ok(true);
          r.set_message(setting +
                        (b_.session ? "" : "; the booth still cannot scan: " + b_.hardware_error));
          BB_LOG(booth, Info) << "parameter set by the host: " << r.message();
          noteRecovery();
        }
      } catch (const std::exception& e) {
        r.set_message(e.what());
      }
    } else if (q.has_preview()) {
      try {
        // Validated as a parameter would be, then previewed; the running one stays.
        const std::string text =
            q.preview().key().empty()
                ? b_.yaml
                : daemon::setParameter(b_.yaml, q.preview().key(), q.preview().value());
        const daemon::DaemonConfig next =
            daemon::parseConfig(text, "parameter " + q.preview().key());
        // In memory (tmpfs) where there is one: the person's images never reach the disk
        // in the clear.
        const fs::path shm = "/dev/shm";
        const fs::path work = (fs::is_directory(shm) ? shm : fs::temp_directory_path()) /
                              ("bodyboothd-preview-" + std::to_string(::getpid()));
        *r.mutable_preview() = daemon::previewCapture(last_capture_, next.session.pipeline, work);
        r.set_ok(true);
        r.set_message(q.preview().key().empty()
                          ? "the running configuration"
                          : q.preview().key() + " = " + q.preview().value() + " (not applied)");
      } catch (const std::exception& e) {
        r.set_message(e.what());
      }
    } else if (q.has_refresh_background()) {
      if (b_.config.camera_backend == "replay")
        b_.build(b_.config, b_.yaml, handler());  // the replay starts from its plates
      std::string error = b_.hardware_error;
      r.set_ok(b_.session && refreshPlates(&error));
      r.set_message(r.ok() ? "background plates refreshed" : error);
    } else if (q.has_start_scan()) {
      if (!b_.session) {
        r.set_message("cannot scan: " + b_.hardware_error);
      } else {
        pending_scans_.push_back(std::move(p));
        return true;
      }
    } else if (q.has_start_tracking()) {
      if (!b_.session) {
        r.set_message("cannot track: " + b_.hardware_error);
      } else if (pending_tracking_) {
        r.set_message("cannot track: a tracking run is already waiting");
      } else {
        pending_tracking_ = std::move(p);
        return false;
      }
    } else {
      r.set_message("unknown request");
    }
    publish("idle");
    *r.mutable_status() = requests_.status();
    p.respond.reply(std::move(r));
    return false;
  }

  bool refreshPlates(std::string* error_out = nullptr) {
    std::string error;
    last_refresh_ = Clock::now();
    if (!b_.session)
      return false;
    const bool ok = b_.session->refreshPlates(error);
    if (!ok) {
      BB_LOG(booth, Error) << error;
    }
    if (error_out)
      *error_out = error;
    return ok;
  }

  void reload() {
    try {
      const std::string text = config::readConfigFile(config_path_);
      b_.build(daemon::parseConfig(text, config_path_.string()), text, handler());
      refreshPlates();
      BB_LOG(booth, Info) << "configuration reloaded from " << config_path_.string();
      sd_notify(0, "STATUS=configuration reloaded");
      noteRecovery();
    } catch (const std::exception& e) {
      BB_LOG(booth, Error) << "reload failed, keeping the running configuration: " << e.what();
    }
  }

  void report(const booth::SessionResult& r) {
    ++scans_;
    if (r.outcome == booth::Outcome::Spooled) {
      last_scan_id_ = r.scan_dir.filename().string();
      if (last_scan_id_.ends_with(uplink::kSealedSuffix))
        last_scan_id_.resize(last_scan_id_.size() - uplink::kSealedSuffix.size());
    }
    if (b_.session) {
      pipeline::CaptureImages c = b_.session->lastCapture();
      if (!c.views.empty())
        last_capture_ = std::move(c);
    }
    last_outcome_ = outcomeName(r.outcome);
    last_error_ = r.error;
    BB_LOG(booth, Info) << "scan " << scans_ << ": " << last_outcome_
                        << (r.scan_dir.empty() ? "" : " → " + r.scan_dir.string())
                        << (r.error.empty() ? "" : ": " + r.error);
    std::cout << last_outcome_ << " " << r.scan_dir.string()
              << (r.error.empty() ? "" : " " + r.error) << std::endl;
    sd_notifyf(0, "STATUS=%d scans, last %s", scans_, last_outcome_.c_str());
    if (b_.link)
      b_.link->wake();
    publish("idle");
    if (r.outcome == booth::Outcome::Spooled)
      show(b_.link ? nlohmann::json{{"phase", "sending"}}
                   : nlohmann::json{{"phase", "done"}, {"message", "Your scan is saved."}});
    else if (r.outcome == booth::Outcome::Failed)
      show({{"phase", "failed"}, {"message", r.error}});
    else
      show({{"phase", "idle"}});
    for (auto& pending : pending_scans_) {
      v1::Reply rep;
      rep.set_request_id(pending.request.request_id());
      rep.set_ok(r.outcome == booth::Outcome::Spooled);
      rep.set_message(last_outcome_ +
                      (r.scan_dir.empty() ? "" : " " + r.scan_dir.filename().string()) +
                      (r.error.empty() ? "" : ": " + r.error));
      *rep.mutable_status() = requests_.status();
      pending.respond.reply(std::move(rep));
    }
    pending_scans_.clear();
  }

  // A tracking run the host asked for: each frame's angles go back over the link as they
  // are measured; the reply says how it ended.
  void runTracking(bool watchdog) {
    Requests::Pending p = std::move(*pending_tracking_);
    pending_tracking_.reset();
    const uint64_t id = p.request.request_id();
    v1::Reply r;
    r.set_request_id(id);
    try {
      const vision::TrackingModel model =
          daemon::trackingModelOf(p.request.start_tracking().model());
      const booth::TrackingLimits limits = daemon::trackingLimitsOf(p.request.start_tracking());
      publish("tracking");
      BB_LOG(booth, Info) << "tracking for the host (scan "
                          << p.request.start_tracking().model().scan_id() << ")";
      const booth::TrackingResult t = b_.session->track(
          model, limits, [&](int index, int64_t ts, const vision::BodyTrack& track) {
            v1::Frame f;
            *f.mutable_tracked_frame() = daemon::trackedFrameOf(id, index, ts, track);
            p.respond.send(std::move(f));
            if (watchdog)
              sd_notify(0, "WATCHDOG=1");
          });
      r.set_ok(t.error.empty() && t.frames > 0);
      r.set_message(t.error.empty()
                        ? "tracked " + std::to_string(t.frames) + " frames (" +
                              std::to_string(t.lost_joints) + " joints lost); ended: " + t.ended
                        : t.error);
      BB_LOG(booth, Info) << "tracking: " << r.message();
    } catch (const std::invalid_argument& e) {
      r.set_message(e.what());
    } catch (const std::exception& e) {  // a device went away under the session
      b_.session.reset();
      b_.hardware_error = e.what();
      r.set_message(std::string("tracking: ") + e.what());
    }
    publish("idle");
    *r.mutable_status() = requests_.status();
    p.respond.reply(std::move(r));
  }

  void hardwareFault(booth::Millis idle) {
    if (b_.hardware_error != reported_fault_) {
      BB_LOG(booth, Error) << "the booth cannot scan: " << b_.hardware_error
                           << "; trying again every 5 s";
      sd_notifyf(0, "STATUS=hardware error: %s", b_.hardware_error.c_str());
      reported_fault_ = b_.hardware_error;
      publish("hardware error: " + b_.hardware_error);
    }
    std::this_thread::sleep_for(idle);
    if (Clock::now() - last_retry_ >= std::chrono::seconds(5)) {
      last_retry_ = Clock::now();
      b_.build(b_.config, b_.yaml, handler(), true);
      if (b_.session) {
        refreshPlates();
        noteRecovery();
      }
    }
  }

  // After the hardware was opened again or a configuration applied: a booth that could not
  // scan and now can says so.
  void noteRecovery() {
    if (b_.session && !reported_fault_.empty()) {
      BB_LOG(booth, Info) << "the hardware is back";
      reported_fault_.clear();
      sd_notify(0, "STATUS=idle");
      publish("idle");
    }
  }

  // Before a bounded run ends: let the uplink deliver what was spooled. False when a scan
  // is still in the spool or the host rejected one.
  bool drain() {
    const auto until = Clock::now() + b_.config.drain;
    while (!g_stop && Clock::now() < until &&
           !uplink::spooledPackages(b_.config.session.spool_dir).empty()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    const size_t left = uplink::spooledPackages(b_.config.session.spool_dir).size();
    const int rejected = b_.link->stats().rejected;
    if (left > 0) {
      BB_LOG(uplink, Error) << left << " scans not delivered stay in the spool";
    }
    if (rejected > 0) {
      BB_LOG(uplink, Error) << rejected << " scans rejected by the host, set aside in "
                            << (b_.config.session.spool_dir / "rejected").string();
    }
    if (left > 0 || rejected > 0)
      return false;
    BB_LOG(uplink, Info) << "every scan delivered";
    return true;
  }

  // The subject's screen, when there is one: what to do now, or how the scan went.
  void show(const nlohmann::json& state) {
    screen_phase_ = state.value("phase", "");
    screen_since_ = Clock::now();
    if (screen_)
      screen_->show(state.dump());
  }
  // A scan on its way is shown done once the host has it; a result goes back to the
  // welcome after a while.
  void tickScreen() {
    if (!screen_)
      return;
    std::optional<v1::ScanResult> result;
    {
      std::lock_guard lock(result_mutex_);
      result.swap(result_);
    }
    if (result && result->scan_id() == last_scan_id_ &&
        (screen_phase_ == "sending" || screen_phase_ == "done")) {
      showResult(*result);
      return;
    }
    if (screen_phase_ == "sending" && uplink::spooledPackages(b_.config.session.spool_dir).empty())
      show({{"phase", "done"},
            {"message", "Your scan has reached the host: your 3D model is being made."}});
    else if ((screen_phase_ == "done" || screen_phase_ == "failed") &&
             Clock::now() - screen_since_ > kResultShown)
      show({{"phase", "idle"}});
  }

  // What the host made of the subject's scan: a few measurements and the model's preview.
  void showResult(const v1::ScanResult& r) {
    if (!r.ok()) {
      show({{"phase", "failed"}, {"message", "Your 3D model could not be made: " + r.error()}});
      return;
    }
    nlohmann::json m = nlohmann::json::object();
    for (const auto& [name, mm] : r.measurements_mm())
      m[name] = std::lround(mm);
    nlohmann::json state{{"phase", "done"},
                         {"message", "Your 3D model is ready."},
                         {"measurements", m},
                         {"scan", r.scan_id()}};
    if (!r.preview_png().empty()) {
      std::string b64(4 * ((r.preview_png().size() + 2) / 3), '\0');
      const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(b64.data()),
                                    reinterpret_cast<const unsigned char*>(r.preview_png().data()),
                                    static_cast<int>(r.preview_png().size()));
      b64.resize(static_cast<size_t>(n));
      state["preview"] = "data:image/png;base64," + b64;
    }
    show(state);
  }

  // The status the host's requests are answered with; pushed to the host when it changed.
  void publish(const std::string& state) {
    state_ = state;
    v1::Status s;
    s.set_booth_id(b_.config.appliance_id);
    s.set_state(state);
    s.set_spooled(
        static_cast<uint32_t>(uplink::spooledPackages(b_.config.session.spool_dir).size()));
    s.set_scans(static_cast<uint32_t>(scans_));
    s.set_last_outcome(last_outcome_);
    s.set_last_error(last_error_);
    s.set_config_yaml(b_.yaml);
    const pipeline::PipelineOptions& o = b_.config.session.pipeline;
    auto& vision = *s.mutable_vision();
    for (const auto& [key, value] : std::initializer_list<std::pair<const char*, double>>{
             {"segmentation.chroma_threshold", o.segmentation.chroma_threshold},
             {"segmentation.alpha_low", o.segmentation.alpha_low},
             {"segmentation.alpha_high", o.segmentation.alpha_high},
             {"segmentation.coverage", o.segmentation.coverage},
             {"silhouette.open_px", o.silhouette.open_px},
             {"silhouette.close_px", o.silhouette.close_px},
             {"joints.contour_t_arm", o.joints.contour_t_arm},
             {"joints.contour_t_d", o.joints.contour_t_d},
             {"joints.contour_t_angle_deg", o.joints.contour_t_angle_deg},
             {"joints.skeleton_t_arm", o.joints.skeleton_t_arm},
             {"joints.skeleton_t_d", o.joints.skeleton_t_d},
             {"joints.skeleton_t_angle_deg", o.joints.skeleton_t_angle_deg}})
      vision[key] = value;
    s.set_leds(daemon::ledName(leds_));
    requests_.publish(s);
    if (b_.link) {
      s.clear_config_yaml();  // asked for when wanted: the pushes stay small
      std::string bytes = s.SerializeAsString();
      if (bytes != pushed_ || b_.link.get() != pushed_to_) {
        pushed_ = std::move(bytes);
        pushed_to_ = b_.link.get();
        b_.link->setStatus(std::move(s));
      }
    }
  }

  std::filesystem::path config_path_;
  Booth b_;
  Requests requests_;
  std::vector<Requests::Pending> pending_scans_;       // replied when the scan ends
  std::optional<Requests::Pending> pending_tracking_;  // run by the loop, replied at its end
  Clock::time_point last_refresh_{};
  Clock::time_point last_retry_ = Clock::now();
  std::string reported_fault_;
  int scans_ = 0;
  std::string last_outcome_ = "none";
  std::string last_error_;
  std::string state_ = "idle";
  std::unique_ptr<screen::ScreenServer> screen_;
  std::mutex result_mutex_;
  std::optional<v1::ScanResult> result_;  // from the uplink's thread, under result_mutex_
  std::string last_scan_id_;              // the latest scan spooled
  std::string screen_phase_ = "idle";
  Clock::time_point screen_since_{};
  booth::LedPattern leds_ = booth::LedPattern::Off;
  std::string pushed_;                         // the last status pushed to the host, serialised
  const uplink::Uplink* pushed_to_ = nullptr;  // … to this link (a new one is told afresh)
  // The latest scan's plates and views, for the host's tuning previews (memory only, until
  // the next scan or a restart).
  pipeline::CaptureImages last_capture_;
};

}  // namespace

int main(int argc, char** argv) {
  sys::retainFreedMemory();
  CLI::App app{"bodyboothd: the booth's appliance daemon"};
  app.set_version_flag("--version", std::string("bodyboothd ") + BODYBOOTH_VERSION);
  std::filesystem::path config = "/etc/bodybooth/bodyboothd.yaml";
  app.add_option("--config", config, "configuration file (commented YAML)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return Daemon(config).run();
}
