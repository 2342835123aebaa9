#include "appliance/daemon/lines.hpp"

#include <cstdlib>
#include <thread>

#include "common/log/log.hpp"

namespace bodybooth::daemon {

TimedScriptLines::TimedScriptLines(const std::vector<int>& presses_ms, booth::Millis hold,
                                   const std::atomic<bool>& interrupt)
    : start_(std::chrono::steady_clock::now()), interrupt_(interrupt) {
  for (int at : presses_ms) {
    edges_.push_back({true, booth::Millis(at)});
    edges_.push_back({false, booth::Millis(at) + hold});
  }
}

booth::Millis TimedScriptLines::now() const {
  return std::chrono::duration_cast<booth::Millis>(std::chrono::steady_clock::now() - start_);
}

std::optional<booth::ButtonEvent> TimedScriptLines::waitButton(booth::Millis timeout) {
  const booth::Millis until = now() + timeout;
  while (!interrupt_) {
    const booth::Millis t = now();
    if (!edges_.empty() && edges_.front().at <= t) {
      const booth::ButtonEvent e = edges_.front();
      edges_.pop_front();
      return e;
    }
    if (t >= until)
      return std::nullopt;
    booth::Millis next = until;
    if (!edges_.empty())
      next = std::min(next, edges_.front().at);
    std::this_thread::sleep_for(std::min(next - t, booth::Millis(50)));
  }
  return std::nullopt;
}

void TimedScriptLines::pulseTriggers(std::chrono::microseconds width) {
  BB_LOG(gpio, Debug) << "trigger pulse " << width.count() << " µs on both cameras";
}

void TimedScriptLines::setLeds(booth::LedPattern pattern) {
  BB_LOG(gpio, Debug) << "LEDs: pattern " << static_cast<int>(pattern);
}

void CommandPrompter::prompt(const std::string& step) {
  const auto it = commands_.find(step);
  if (it == commands_.end() || it->second.empty())
    return;
  const int rc = std::system(it->second.c_str());
  if (rc != 0) {
    BB_LOG(booth, Warning) << "prompt command for " << step << " exited with " << rc;
  }
}

}  // namespace bodybooth::daemon
