// bodyboothd: the appliance daemon. Waits for the button, runs the scan state machine and
// spools each scan package; refreshes the background plates while idle; reloads its
// configuration on SIGHUP and stops on SIGTERM; talks to systemd (Type=notify, watchdog).
#include <systemd/sd-daemon.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>

#include "appliance/booth/fakes.hpp"
#include "appliance/booth/session.hpp"
#include "appliance/daemon/config.hpp"
#include "appliance/daemon/lines.hpp"
#include "common/log/log.hpp"
#include "common/sys/memory.hpp"

namespace {
using namespace bodybooth;

std::atomic<bool> g_stop{false};
std::atomic<bool> g_reload{false};
std::atomic<bool> g_interrupt{false};

void onSignal(int sig) {
  (sig == SIGHUP ? g_reload : g_stop) = true;
  g_interrupt = true;
}

// One booth: its backends and its session, built from a configuration.
struct Booth {
  daemon::DaemonConfig config;
  std::unique_ptr<booth::ReplayCameras> cameras;
  std::unique_ptr<daemon::TimedScriptLines> lines;
  std::unique_ptr<daemon::CommandPrompter> prompter;
  std::unique_ptr<booth::ScanSession> session;

  void build(const daemon::DaemonConfig& c, bool keep_lines) {
    config = c;
    cameras = std::make_unique<booth::ReplayCameras>(
        booth::ReplayCameras::captureDirectory(config.replay_dir));
    if (!keep_lines || !lines) {
      lines = std::make_unique<daemon::TimedScriptLines>(config.script_presses_ms,
                                                         booth::Millis(200), g_interrupt);
    }
    prompter = std::make_unique<daemon::CommandPrompter>(config.prompts);
    session = std::make_unique<booth::ScanSession>(*cameras, *lines, *prompter, config.session);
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

int run(const std::filesystem::path& config_path) {
  Booth b;
  try {
    b.build(daemon::loadConfig(config_path), false);
  } catch (const std::exception& e) {
    std::cerr << "bodyboothd: " << e.what() << "\n";
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigaction(SIGHUP, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);

  uint64_t watchdog_us = 0;
  const bool watchdog = sd_watchdog_enabled(0, &watchdog_us) > 0;
  std::string error;
  if (!b.session->refreshPlates(error)) {
    BB_LOG(booth, Error) << error;
  }
  sd_notifyf(0, "READY=1\nSTATUS=idle, booth %s", b.config.appliance_id.c_str());
  BB_LOG(booth, Info) << "bodyboothd ready: booth " << b.config.appliance_id << ", spool "
                      << b.config.session.spool_dir.string();
  int scans = 0;
  while (!g_stop) {
    if (g_reload.exchange(false)) {
      try {
        b.build(daemon::loadConfig(config_path), true);
        if (!b.session->refreshPlates(error)) {
          BB_LOG(booth, Error) << error;
        }
        BB_LOG(booth, Info) << "configuration reloaded from " << config_path.string();
        sd_notify(0, "STATUS=configuration reloaded");
      } catch (const std::exception& e) {
        BB_LOG(booth, Error) << "reload failed, keeping the running configuration: " << e.what();
      }
    }
    g_interrupt = false;
    booth::Millis idle = b.config.idle_refresh;
    if (watchdog)
      idle = std::min(idle, booth::Millis(static_cast<long>(watchdog_us / 2000)));
    const booth::SessionResult r = b.session->runOnce(idle);
    if (watchdog)
      sd_notify(0, "WATCHDOG=1");
    if (r.outcome == booth::Outcome::NoPress)
      continue;  // replayed plates never change: nothing to refresh
    ++scans;
    BB_LOG(booth, Info) << "scan " << scans << ": " << outcomeName(r.outcome)
                        << (r.scan_dir.empty() ? "" : " → " + r.scan_dir.string())
                        << (r.error.empty() ? "" : ": " + r.error);
    std::cout << outcomeName(r.outcome) << " " << r.scan_dir.string()
              << (r.error.empty() ? "" : " " + r.error) << std::endl;
    sd_notifyf(0, "STATUS=%d scans, last %s", scans, outcomeName(r.outcome));
    if (b.config.exit_after_scans > 0 && scans >= b.config.exit_after_scans)
      break;
    // A replayed booth starts its script again: plates first.
    b.build(b.config, true);
    if (!b.session->refreshPlates(error)) {
      BB_LOG(booth, Error) << error;
    }
  }
  sd_notify(0, "STOPPING=1");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sys::retainFreedMemory();
  CLI::App app{"bodyboothd: the booth's appliance daemon"};
  app.set_version_flag("--version", std::string("bodyboothd ") + BODYBOOTH_VERSION);
  std::filesystem::path config = "/etc/bodybooth/bodyboothd.yaml";
  app.add_option("--config", config, "configuration file (commented YAML)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return run(config);
}
