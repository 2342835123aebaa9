#include "common/scan/scan_dir.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>

#include "common/image/image_file.hpp"

namespace bodybooth::scan {
namespace fs = std::filesystem;

namespace {
[[noreturn]] void throwErrno(const std::string& what, const fs::path& path) {
  const int errc = errno;
  throw StorageError(what + " " + path.string() + ": " + std::strerror(errc), errc);
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0)
      ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};
}  // namespace

void writeFileAtomic(const fs::path& path, std::string_view bytes) {
  const fs::path tmp = path.string() + ".tmp";
  struct RemoveTmp {
    const fs::path& tmp;
    bool armed = true;
    ~RemoveTmp() {
      if (armed)
        ::unlink(tmp.c_str());
    }
  } remove_tmp{tmp};
  {
    Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
    if (fd.get() < 0)
      throwErrno("cannot create", tmp);
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd.get(), bytes.data() + done, bytes.size() - done);
      if (n < 0) {
        if (errno == EINTR)
          continue;
        throwErrno("cannot write", tmp);
      }
      done += static_cast<size_t>(n);
    }
    if (::fsync(fd.get()) != 0)
      throwErrno("cannot fsync", tmp);
    if (::close(fd.release()) != 0)
      throwErrno("cannot close", tmp);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0)
    throwErrno("cannot rename into", path);
  remove_tmp.armed = false;
  syncDirectory(path.has_parent_path() ? path.parent_path() : fs::path("."));
}

void syncDirectory(const fs::path& dir) {
  Fd fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (fd.get() < 0)
    throwErrno("cannot open the directory", dir);
  if (::fsync(fd.get()) != 0)
    throwErrno("cannot fsync the directory", dir);
}

void writeManifest(const fs::path& scan_dir, const Manifest& manifest) {
  writeFileAtomic(scan_dir / kManifestFile, toJson(manifest));
}

Manifest readManifest(const fs::path& scan_dir) {
  const fs::path path = scan_dir / kManifestFile;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ScanFormatError(path.string() + ": cannot open (" + std::strerror(errno) + ")");
  }
  std::ostringstream text;
  text << in.rdbuf();
  constexpr size_t kMaxManifestBytes = 4u << 20;
  if (text.str().size() > kMaxManifestBytes) {
    throw ScanFormatError(path.string() + ": larger than 4 MiB; not a scan manifest");
  }
  return manifestFromJson(text.str(), path.string());
}

void writePng(const fs::path& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  // zlib level 1: masks stay a few kilobytes and decode 5× faster than at the default level
  // (the host reads three of them per scan).
  if (image.empty() || !cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
    throw std::runtime_error("cannot encode PNG for " + path.string());
  }
  writeFileAtomic(path,
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void writeJpeg(const fs::path& path, const cv::Mat& image, int quality) {
  std::vector<uchar> bytes;
  if (image.empty() || !cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, quality})) {
    throw std::runtime_error("cannot encode JPEG for " + path.string());
  }
  writeFileAtomic(path,
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

cv::Mat readMask(const fs::path& scan_dir, ViewId view, const View& record) {
  const std::string where = std::string(viewName(view)) + " view mask";
  if (record.mask.empty()) {
    throw ScanFormatError(where + ": the manifest names no mask file");
  }
  const fs::path path = scan_dir / record.mask;
  cv::Mat mask;
  try {
    mask = image::readImage(path, image::Channels::Unchanged);
  } catch (const image::ImageFileError& e) {
    throw ScanFormatError(where + ": " + e.what());
  }
  if (mask.type() != CV_8UC1) {
    throw ScanFormatError(where + ": " + path.string() + " is not an 8-bit single-channel image");
  }
  if (mask.cols != record.size.width || mask.rows != record.size.height) {
    throw ScanFormatError(where + ": " + path.string() + " is " + std::to_string(mask.cols) + "x" +
                          std::to_string(mask.rows) + " but the manifest says " +
                          std::to_string(record.size.width) + "x" +
                          std::to_string(record.size.height));
  }
  const int nonbinary = cv::countNonZero((mask != 0) & (mask != 255));
  if (nonbinary > 0) {
    throw ScanFormatError(where + ": " + path.string() + " has " + std::to_string(nonbinary) +
                          " pixels that are neither 0 nor 255");
  }
  return mask;
}

}  // namespace bodybooth::scan
