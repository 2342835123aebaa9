#include "appliance/daemon/lines.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <thread>
#include <vector>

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

void CommandPrompter::prompt(const std::string& step, const std::string& reason) {
  const auto it = commands_.find(step);
  if (it == commands_.end() || it->second.empty())
    return;
  // The step and the reason reach the command in its environment, never in its text: a
  // reason is not shell syntax.
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    if (!entry.starts_with("BODYBOOTH_PROMPT_"))
      env.push_back(entry);
  }
  env.push_back("BODYBOOTH_PROMPT_STEP=" + step);
  env.push_back("BODYBOOTH_PROMPT_REASON=" + reason);
  std::vector<char*> envp;
  for (std::string& e : env)
    envp.push_back(e.data());
  envp.push_back(nullptr);
  std::string shell = "/bin/sh", dash_c = "-c", command = it->second;
  char* argv[] = {shell.data(), dash_c.data(), command.data(), nullptr};
  pid_t pid = 0;
  if (const int e = posix_spawn(&pid, "/bin/sh", nullptr, nullptr, argv, envp.data()); e != 0) {
    BB_LOG(booth, Warning) << "prompt command for " << step << " did not start: errno " << e;
    return;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status)) {
    BB_LOG(booth, Warning) << "prompt command for " << step << " ended by signal "
                           << WTERMSIG(status);
  } else if (WEXITSTATUS(status) != 0) {
    BB_LOG(booth, Warning) << "prompt command for " << step << " exited with "
                           << WEXITSTATUS(status);
  }
}

const char* ledName(booth::LedPattern pattern) {
  switch (pattern) {
    case booth::LedPattern::Off:
      return "off";
    case booth::LedPattern::Ready:
      return "ready";
    case booth::LedPattern::Busy:
      return "busy";
    case booth::LedPattern::Prompt:
      return "prompt";
    case booth::LedPattern::Error:
      return "error";
  }
  return "?";
}

}  // namespace bodybooth::daemon
