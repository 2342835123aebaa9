// Backends without hardware: frames replayed from image files (the layout of a capture
// directory, DESIGN.md), GPIO lines driven by a script of button edges on a virtual clock,
// and a prompter that records. The tests drive the scan state machine with them; the replay
// camera also lets the daemon run on stored captures.
#pragma once

#include <deque>
#include <filesystem>
#include <vector>

#include "appliance/booth/hardware.hpp"

namespace bodybooth::booth {

// Each trigger takes the next shot of the script: a front and/or side image (empty path:
// that camera gives no frame), with the side's sensor timestamp `skew_ms` after the front's.
class ReplayCameras : public Cameras {
 public:
  struct Shot {
    std::filesystem::path front, side;
    double skew_ms = 0.2;
  };
  // `video`: the front camera's frames in video mode, in order; then no more frames.
  explicit ReplayCameras(std::deque<Shot> script, std::deque<std::filesystem::path> video = {})
      : script_(std::move(script)), video_(std::move(video)) {}
  // The booth's order from a capture directory: plates, T-pose, joint view, arms-side view;
  // throws std::runtime_error naming the first image that is not there.
  static std::deque<Shot> captureDirectory(const std::filesystem::path& dir);
  // A capture directory's tracking frames (tracking/frames/, sorted by name; none if absent).
  static std::deque<std::filesystem::path> videoFrames(const std::filesystem::path& dir);

  void lockControls() override { locked_ = true; }
  void unlockControls() override { locked_ = false; }
  void arm(bool front, bool side) override;
  Pair collect(Millis timeout) override;
  void setVideoMode(bool on) override { video_mode_ = on; }

  bool locked() const { return locked_; }
  size_t remaining() const { return script_.size(); }

 private:
  std::deque<Shot> script_;
  std::deque<std::filesystem::path> video_;
  bool want_front_ = false, want_side_ = false, locked_ = false, video_mode_ = false;
  int64_t clock_ns_ = 1'000'000'000;
};

class ScriptedLines : public Lines {
 public:
  // Edges at virtual times (ms); waitButton advances the clock to the next edge or by its
  // timeout.
  explicit ScriptedLines(std::deque<ButtonEvent> edges) : edges_(std::move(edges)) {}
  // A press of `hold` starting at `at`.
  static void press(std::deque<ButtonEvent>& edges, Millis at, Millis hold);

  std::optional<ButtonEvent> waitButton(Millis timeout) override;
  void pulseTriggers(std::chrono::microseconds width) override;
  void setLeds(LedPattern pattern) override { leds.push_back(pattern); }

  Millis now{0};
  int pulses = 0;
  std::vector<LedPattern> leds;

 private:
  std::deque<ButtonEvent> edges_;
};

class RecordingPrompter : public Prompter {
 public:
  void prompt(const std::string& step, const std::string& reason) override {
    steps.push_back(step);
    reasons.push_back(reason);
  }
  std::vector<std::string> steps;
  std::vector<std::string> reasons;  // one per prompt, "" for a first prompt
};

}  // namespace bodybooth::booth
