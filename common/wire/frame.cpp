#include "common/wire/frame.hpp"

#include <cstring>

namespace bodybooth::wire {
namespace {

constexpr std::array<uint8_t, 4> kMagic = {'B', 'B', 'T', 'H'};

uint32_t readBe32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}

}  // namespace

Header encodeHeader(uint32_t body_bytes) {
  Header h{};
  std::memcpy(h.data(), kMagic.data(), kMagic.size());
  h[4] = kProtocolVersion >> 8;
  h[5] = kProtocolVersion & 0xFF;
  for (int i = 0; i < 4; ++i) {
    h[8 + i] = static_cast<uint8_t>(body_bytes >> (24 - 8 * i));
  }
  return h;
}

uint32_t decodeHeader(std::span<const uint8_t, kHeaderBytes> h, const Limits& limits) {
  if (std::memcmp(h.data(), kMagic.data(), kMagic.size()) != 0)
    throw WireError("frame header: bad magic (not a bodybooth peer)");
  const unsigned version = (unsigned{h[4]} << 8) | h[5];
  if (version != kProtocolVersion)
    throw WireError("frame header: protocol version " + std::to_string(version) +
                    ", this build speaks " + std::to_string(kProtocolVersion));
  if (h[6] != 0 || h[7] != 0)
    throw WireError("frame header: unknown flags set");
  const uint32_t length = readBe32(h.data() + 8);
  if (length == 0)
    throw WireError("frame header: empty body");
  if (length > limits.max_frame_bytes)
    throw WireError("frame header: body of " + std::to_string(length) + " bytes exceeds the " +
                    std::to_string(limits.max_frame_bytes) + "-byte limit");
  return length;
}

v1::Frame decodeBody(std::span<const uint8_t> body) {
  v1::Frame frame;
  if (body.size() > static_cast<size_t>(INT32_MAX) ||
      !frame.ParseFromArray(body.data(), static_cast<int>(body.size())))
    throw WireError("frame body: not a valid message");
  if (frame.body_case() == v1::Frame::BODY_NOT_SET)
    throw WireError("frame body: carries no message this version knows");
  return frame;
}

std::string encodeFrame(const v1::Frame& frame, const Limits& limits) {
  const size_t body = frame.ByteSizeLong();
  if (body == 0 || body > limits.max_frame_bytes)
    throw WireError(std::string(kindOf(frame)) + " frame of " + std::to_string(body) +
                    " bytes is outside 1 … " + std::to_string(limits.max_frame_bytes));
  std::string out(kHeaderBytes + body, '\0');
  const Header h = encodeHeader(static_cast<uint32_t>(body));
  std::memcpy(out.data(), h.data(), h.size());
  if (!frame.SerializeToArray(out.data() + kHeaderBytes, static_cast<int>(body)))
    throw WireError("cannot serialise a " + std::string(kindOf(frame)) + " frame");
  return out;
}

std::string_view kindOf(const v1::Frame& frame) {
  switch (frame.body_case()) {
    case v1::Frame::kHello:
      return "hello";
    case v1::Frame::kWelcome:
      return "welcome";
    case v1::Frame::kPackage:
      return "package";
    case v1::Frame::kAck:
      return "ack";
    case v1::Frame::kReject:
      return "reject";
    case v1::Frame::kDefer:
      return "defer";
    case v1::Frame::kHeartbeat:
      return "heartbeat";
    case v1::Frame::kRequest:
      return "request";
    case v1::Frame::kReply:
      return "reply";
    case v1::Frame::kError:
      return "error";
    case v1::Frame::kControlRequest:
      return "control request";
    case v1::Frame::kControlReply:
      return "control reply";
    case v1::Frame::kTrackedFrame:
      return "tracked frame";
    case v1::Frame::kBoothStatus:
      return "booth status";
    case v1::Frame::kScanResult:
      return "scan result";
    case v1::Frame::BODY_NOT_SET:
      break;
  }
  return "empty";
}

}  // namespace bodybooth::wire
