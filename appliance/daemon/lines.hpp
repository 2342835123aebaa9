// GPIO lines for a booth without GPIO hardware: button presses at configured times after
// start, waited for in real time; triggers and LEDs are logged. Waits return early when
// `interrupt` is set (a signal asks the daemon to stop or reload).
#pragma once

#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "appliance/booth/hardware.hpp"

namespace bodybooth::daemon {

class TimedScriptLines : public booth::Lines {
 public:
  TimedScriptLines(const std::vector<int>& presses_ms, booth::Millis hold,
                   const std::atomic<bool>& interrupt);
  std::optional<booth::ButtonEvent> waitButton(booth::Millis timeout) override;
  void pulseTriggers(std::chrono::microseconds width) override;
  void setLeds(booth::LedPattern pattern) override;

 private:
  booth::Millis now() const;
  std::deque<booth::ButtonEvent> edges_;
  std::chrono::steady_clock::time_point start_;
  const std::atomic<bool>& interrupt_;
};

// Runs the configured shell command of a step (audio, display); "" = none, with
// BODYBOOTH_PROMPT_STEP and BODYBOOTH_PROMPT_REASON (empty for a first prompt) in its
// environment. A failing command is logged, never fatal.
class CommandPrompter : public booth::Prompter {
 public:
  explicit CommandPrompter(std::map<std::string, std::string> commands)
      : commands_(std::move(commands)) {}
  void prompt(const std::string& step, const std::string& reason) override;

 private:
  std::map<std::string, std::string> commands_;
};

}  // namespace bodybooth::daemon
