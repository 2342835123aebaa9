// The subject's screen: a page for a display in the booth (Chromium in kiosk mode on the
// board, systemd/bodybooth-screen.service), served by bodyboothd over plain HTTP on the
// board's loopback only, that shows each step of the scan as it happens. The daemon calls
// show() with each new state; every page open then gets it at once as a server-sent event
// (GET /events), so the page never polls. Its own thread; show() is thread-safe.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace bodybooth::screen {

// bodyboothd.yaml `screen:`; served only when the section is there.
struct ScreenConfig {
  bool enabled = false;
  std::string listen_address = "127.0.0.1";  // a loopback address (checked)
  uint16_t port = 7080;                      // 0 = any free port (tests; see port_file)
  std::filesystem::path port_file;
  std::filesystem::path assets;  // the page; "" = the appliance package's
  bool operator==(const ScreenConfig&) const = default;
};

// What the subject is shown, as the page reads it (JSON object text, see screen.js):
//   {"phase": "idle" | "pose" | "capturing" | "processing" | "sending" | "done" | "failed",
//    "step": "tpose" | "joint" | "arms_side", "reason": why a step is taken again,
//    "countdown_ms": …, "message": …, "scan": …, and once the host has made the model,
//    "measurements": {"stature", "chest", "waist", "hip": mm}, "preview": a data: URL}
class ScreenServer {
 public:
  // Binds the port (throws naming the address and why not); serves on its own thread.
  explicit ScreenServer(const ScreenConfig& config);
  ~ScreenServer();
  ScreenServer(const ScreenServer&) = delete;
  ScreenServer& operator=(const ScreenServer&) = delete;
  void show(std::string state_json);
  uint16_t port() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace bodybooth::screen
