// Frames of the appliance ↔ host link. On the stream each frame is a 12-byte header and a
// serialised bodybooth.wire.v1.Frame (bodybooth.proto):
//
//   bytes 0–3   magic "BBTH"
//   bytes 4–5   protocol version, big-endian (kProtocolVersion)
//   bytes 6–7   flags, zero in version 1
//   bytes 8–11  body length in bytes, big-endian, 1 … Limits::max_frame_bytes
//
// A decoder rejects a bad magic, another version, set flags, a length over the limit and a
// body that does not parse or carries no known message, each with a WireError saying which.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

#include "common/wire/bodybooth.pb.h"

namespace bodybooth::wire {

inline constexpr uint16_t kProtocolVersion = 1;
inline constexpr size_t kHeaderBytes = 12;

struct Limits {
  uint32_t max_frame_bytes = 96u << 20;    // one frame, header excluded
  uint32_t max_files = 64;                 // files in one scan package
  uint64_t max_file_bytes = 24u << 20;     // one file of a package
  uint64_t max_package_bytes = 90u << 20;  // all files of a package
};

class WireError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Header = std::array<uint8_t, kHeaderBytes>;

Header encodeHeader(uint32_t body_bytes);
// The body length the header announces; throws WireError for anything but a valid header.
uint32_t decodeHeader(std::span<const uint8_t, kHeaderBytes> header, const Limits& limits);
// Throws WireError when the body carries no message this version knows.
v1::Frame decodeBody(std::span<const uint8_t> body);

// Header and body, ready to write; throws WireError when the body exceeds the limit.
std::string encodeFrame(const v1::Frame& frame, const Limits& limits = {});

// "hello", "package", …: what a frame carries, for logs and errors.
std::string_view kindOf(const v1::Frame& frame);

}  // namespace bodybooth::wire
