// A scan package on disk: SCANDIR/manifest.json plus one mask PNG per view (and overlay and
// colour images). Writes are atomic (write to a temporary, fsync, rename) so that a reader
// never sees half a file.
#pragma once

#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <stdexcept>
#include <string>

#include "common/scan/manifest.hpp"

namespace bodybooth::scan {

inline constexpr const char* kManifestFile = "manifest.json";

// A write that failed on the storage (no space, no permission, a read-only or failing disk),
// not on what was written: the same write may succeed later. errc() is the errno.
class StorageError : public std::runtime_error {
 public:
  StorageError(const std::string& what, int errc) : std::runtime_error(what), errc_(errc) {}
  int errc() const { return errc_; }

 private:
  int errc_;
};

// Writes `bytes` to `path` atomically; throws StorageError naming the path. A failed write
// leaves neither the new file nor its temporary behind (the old file, if any, stays).
void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes);
// fsyncs a directory, so that renames and new entries in it survive a crash; throws
// StorageError naming the directory.
void syncDirectory(const std::filesystem::path& dir);

void writeManifest(const std::filesystem::path& scan_dir, const Manifest& manifest);
// Throws ScanFormatError naming the file and the field that is wrong.
Manifest readManifest(const std::filesystem::path& scan_dir);

// Writes an 8-bit image as PNG atomically (masks: 0 = background, 255 = subject).
void writePng(const std::filesystem::path& path, const cv::Mat& image);
// Writes an 8-bit BGR image as JPEG atomically (colour images for texture mapping: a fifth
// of a PNG's size, decoded 5× faster, and the camera's own noise is far above quality 95's).
void writeJpeg(const std::filesystem::path& path, const cv::Mat& image, int quality = 95);
// Reads a view's mask and checks it: present, 8-bit, one channel, only 0 and 255, and the
// size the manifest states. Throws ScanFormatError naming the view and the file.
cv::Mat readMask(const std::filesystem::path& scan_dir, ViewId view, const View& record);

}  // namespace bodybooth::scan
