// GPIO lines for a booth without GPIO hardware: button presses at configured times after
// start, waited for in real time; triggers and LEDs are logged. Waits return early when
// `interrupt` is set (a signal asks the daemon to stop or reload).
#pragma once

#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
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

// Any backend's lines, with each LED change also told to `changed` (the daemon's status, which
// the host's console shows as it changes).
class ObservedLines : public booth::Lines {
 public:
  ObservedLines(booth::Lines& inner, std::function<void(booth::LedPattern)> changed)
      : inner_(inner), changed_(std::move(changed)) {}
  std::optional<booth::ButtonEvent> waitButton(booth::Millis timeout) override {
    return inner_.waitButton(timeout);
  }
  void pulseTriggers(std::chrono::microseconds width) override { inner_.pulseTriggers(width); }
  void setLeds(booth::LedPattern pattern) override {
    inner_.setLeds(pattern);
    if (changed_)
      changed_(pattern);
  }

 private:
  booth::Lines& inner_;
  std::function<void(booth::LedPattern)> changed_;
};

const char* ledName(booth::LedPattern pattern);

// A prompter whose prompts and progress are also told to `shown` (the subject's screen):
// ("pose", step, reason) at each prompt, ("capturing" | "processing", step, "") after.
class ObservedPrompter : public booth::Prompter {
 public:
  using Shown = std::function<void(const std::string& phase, const std::string& step,
                                   const std::string& reason)>;
  ObservedPrompter(booth::Prompter& inner, Shown shown) : inner_(inner), shown_(std::move(shown)) {}
  void prompt(const std::string& step, const std::string& reason) override {
    step_ = step;
    if (shown_)
      shown_("pose", step, reason);
    inner_.prompt(step, reason);
  }
  void working(const std::string& what) override {
    if (shown_)
      shown_(what, step_, "");
    inner_.working(what);
  }

 private:
  booth::Prompter& inner_;
  Shown shown_;
  std::string step_;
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
