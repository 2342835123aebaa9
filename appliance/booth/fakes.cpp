#include "appliance/booth/fakes.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "common/image/image_file.hpp"

namespace bodybooth::booth {

namespace fs = std::filesystem;

std::deque<ReplayCameras::Shot> ReplayCameras::captureDirectory(const fs::path& dir) {
  const fs::path i = dir / "images";
  std::deque<Shot> script = {{i / "background_front.jpg", i / "background_side.jpg"},
                             {i / "tpose_front.jpg", i / "tpose_side.jpg"},
                             {i / "joint_front.jpg", {}},
                             {i / "armsside_front.jpg", {}}};
  for (const Shot& shot : script) {
    for (const fs::path& p : {shot.front, shot.side}) {
      if (!p.empty() && !fs::is_regular_file(p))
        throw std::runtime_error("replay camera: no capture " + p.string());
    }
  }
  return script;
}

std::deque<fs::path> ReplayCameras::videoFrames(const fs::path& dir) {
  std::deque<fs::path> frames;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "tracking" / "frames", ec)) {
    if (e.is_regular_file())
      frames.push_back(e.path());
  }
  std::sort(frames.begin(), frames.end());
  return frames;
}

void ReplayCameras::arm(bool front, bool side) {
  want_front_ = front;
  want_side_ = side;
}

Cameras::Pair ReplayCameras::collect(Millis) {
  Pair out;
  Shot shot;
  if (video_mode_) {
    if (video_.empty()) {
      out.error = "replay: the video ended";
      return out;
    }
    shot.front = video_.front();
    video_.pop_front();
  } else {
    if (script_.empty()) {
      out.error = "replay: no more frames in the script";
      return out;
    }
    shot = script_.front();
    script_.pop_front();
  }
  clock_ns_ += 40'000'000;
  auto load = [&](const fs::path& p, const char* cam, int64_t ts) -> std::optional<Frame> {
    if (p.empty()) {
      out.error = std::string(cam) + " camera: timeout";
      return std::nullopt;
    }
    try {
      return Frame{image::readImage(p), ts};
    } catch (const image::ImageFileError& e) {
      out.error = std::string(cam) + " camera: " + e.what();
      return std::nullopt;
    }
  };
  if (want_front_)
    out.front = load(shot.front, "front", clock_ns_);
  if (want_side_)
    out.side =
        load(shot.side, "side", clock_ns_ + static_cast<int64_t>(std::llround(shot.skew_ms * 1e6)));
  return out;
}

void ScriptedLines::press(std::deque<ButtonEvent>& edges, Millis at, Millis hold) {
  edges.push_back({true, at});
  edges.push_back({false, at + hold});
}

std::optional<ButtonEvent> ScriptedLines::waitButton(Millis timeout) {
  if (!edges_.empty() && edges_.front().at <= now + timeout) {
    const ButtonEvent e = edges_.front();
    edges_.pop_front();
    now = std::max(now, e.at);
    return e;
  }
  now += timeout;
  return std::nullopt;
}

void ScriptedLines::pulseTriggers(std::chrono::microseconds) {
  ++pulses;
}

}  // namespace bodybooth::booth
