#include "host/motion/frame_source.hpp"

#include <algorithm>
#include <cstdio>
#include <utility>

#include "common/image/chroma.hpp"
#include "common/image/image_file.hpp"

namespace bodybooth::motion {

namespace fs = std::filesystem;

FrameSource::FrameSource(const fs::path& path) {
  if (fs::is_directory(path)) {
    for (const auto& e : fs::directory_iterator(path)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (ext == ".jpg" || ext == ".jpeg" || ext == ".png")
        files_.push_back(e.path());
    }
    std::sort(files_.begin(), files_.end());
    if (files_.empty())
      throw FrameSourceError(path.string() + ": no .jpg or .png frames in the directory");
    return;
  }
  if (!fs::exists(path))
    throw FrameSourceError(path.string() + ": no such video file or frame directory");
  // FFmpeg reads video files. Left to choose, OpenCV also tries GStreamer, which for a file
  // it cannot play prints an internal exception on stderr (and leaks in its plugins).
  video_.open(path.string(), cv::CAP_FFMPEG);
  if (!video_.isOpened())
    throw FrameSourceError(path.string() + ": cannot open it as a video");
  chroma_subsampled_ = image::pixelFormatChromaSubsampled(
      static_cast<int>(video_.get(cv::CAP_PROP_CODEC_PIXEL_FORMAT)));
}

bool FrameSource::next(cv::Mat& frame, std::string& name) {
  if (!video_.isOpened()) {
    if (index_ >= files_.size())
      return false;
    const fs::path& f = files_[index_++];
    image::ColourImage loaded;
    try {
      loaded = image::readColourImage(f);
    } catch (const image::ImageFileError& e) {
      throw FrameSourceError(e.what());
    }
    frame = std::move(loaded.bgr);
    chroma_subsampled_ = loaded.chroma_subsampled;
    name = f.stem().string();
    return true;
  }
  if (!video_.read(frame) || frame.empty())
    return false;
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%05zu", index_++);
  name = buf;
  return true;
}

}  // namespace bodybooth::motion
