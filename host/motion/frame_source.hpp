// Frames from a directory of images (sorted by name) or from a video file, for tracking
// and animation overlays.
#pragma once

#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace bodybooth::motion {

class FrameSourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class FrameSource {
 public:
  // Throws FrameSourceError naming the path: no such file, not a video, no frames in it.
  explicit FrameSource(const std::filesystem::path& path);
  // The next frame (8-bit BGR) and its name (file stem, or frame_NNNNN); false at the end.
  // Throws FrameSourceError for a frame file that cannot be read.
  bool next(cv::Mat& frame, std::string& name);
  // Whether the last frame's colour came at a lower resolution than its brightness: a 4:2:0
  // or 4:2:2 JPEG file, or a video whose decoder's pixel format is not 4:4:4 or RGB.
  bool chromaSubsampled() const { return chroma_subsampled_; }

 private:
  std::vector<std::filesystem::path> files_;
  size_t index_ = 0;
  cv::VideoCapture video_;
  bool chroma_subsampled_ = false;
};

}  // namespace bodybooth::motion
