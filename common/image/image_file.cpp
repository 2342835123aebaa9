#include "common/image/image_file.hpp"

// clang-format off: jpeglib.h needs <cstdio> first
#include <jerror.h>
#include <jpeglib.h>
#include <cstdio>
// clang-format on

#include <csetjmp>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace bodybooth::image {
namespace {

bool isJpeg(std::span<const uint8_t> bytes) {
  return bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
}

// libjpeg reports through these: a fatal error, or a warning (msg_level −1), both end the
// decoding with the library's own message.
struct Errors {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void onError(j_common_ptr info) {
  auto* e = reinterpret_cast<Errors*>(info->err);
  (*info->err->format_message)(info, e->message);
  std::longjmp(e->jump, 1);
}

// Warnings that mean lost or damaged image data end the decoding; others (an unusual but
// whole file) are let through as libjpeg does.
void onMessage(j_common_ptr info, int level) {
  if (level >= 0)
    return;
  switch (info->err->msg_code) {
    case JWRN_JPEG_EOF:
    case JWRN_EXTRANEOUS_DATA:
    case JWRN_HIT_MARKER:
    case JWRN_MUST_RESYNC:
    case JWRN_HUFF_BAD_CODE:
    case JWRN_BOGUS_PROGRESSION:
      onError(info);
      break;
    default:
      break;
  }
}

// No object with a destructor lives between setjmp and a longjmp to it.
bool decodeJpeg(std::span<const uint8_t> bytes, Channels channels, cv::Mat& out, Errors& errors) {
  jpeg_decompress_struct info{};
  info.err = jpeg_std_error(&errors.mgr);
  errors.mgr.error_exit = onError;
  errors.mgr.emit_message = onMessage;
  if (setjmp(errors.jump)) {
    jpeg_destroy_decompress(&info);
    return false;
  }
  jpeg_create_decompress(&info);
  jpeg_mem_src(&info, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&info, TRUE);
  if (info.num_components == 4) {  // CMYK or YCCK: left to OpenCV (out stays empty)
    jpeg_destroy_decompress(&info);
    return true;
  }
  const bool grey = info.num_components == 1;
  info.out_color_space = grey && channels == Channels::Unchanged ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_start_decompress(&info);
  out.create(static_cast<int>(info.output_height), static_cast<int>(info.output_width),
             info.output_components == 1 ? CV_8UC1 : CV_8UC3);
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = out.ptr<uint8_t>(static_cast<int>(info.output_scanline));
    jpeg_read_scanlines(&info, &row, 1);
  }
  jpeg_finish_decompress(&info);  // reads to the end-of-image marker
  jpeg_destroy_decompress(&info);
  return true;
}

}  // namespace

cv::Mat decodeImage(std::span<const uint8_t> bytes, const std::string& name, Channels channels) {
  if (bytes.empty())
    throw ImageFileError(name + ": the file is empty");
  cv::Mat out;
  if (isJpeg(bytes)) {
    Errors errors{};
    if (!decodeJpeg(bytes, channels, out, errors)) {
      throw ImageFileError(name + ": damaged JPEG (" + errors.message +
                           "): the file was cut short or corrupted; take or copy it again");
    }
    if (!out.empty())
      return out;
  }
  out = cv::imdecode(
      cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<uint8_t*>(bytes.data())),
      channels == Channels::Colour ? cv::IMREAD_COLOR : cv::IMREAD_UNCHANGED);
  if (out.empty()) {
    static constexpr uint8_t kPng[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    const bool png =
        bytes.size() >= sizeof kPng && std::memcmp(bytes.data(), kPng, sizeof kPng) == 0;
    throw ImageFileError(name + (png ? ": damaged PNG: the file was cut short or corrupted"
                                     : ": not an image file OpenCV can read"));
  }
  return out;
}

std::vector<uint8_t> readFileBytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw ImageFileError(file.string() + ": cannot open (" + std::strerror(errno) + ")");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  if (in.bad())
    throw ImageFileError(file.string() + ": cannot read (" + std::strerror(errno) + ")");
  return bytes;
}

cv::Mat readImage(const std::filesystem::path& file, Channels channels) {
  return decodeImage(readFileBytes(file), file.string(), channels);
}

}  // namespace bodybooth::image
