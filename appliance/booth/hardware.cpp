#include "appliance/booth/hardware.hpp"

namespace bodybooth::booth {

std::optional<ButtonEvent> Debouncer::feed(bool level, Millis at) {
  std::optional<ButtonEvent> out = poll(at);
  if (level == stable_ && !pending_)
    return out;
  if (pending_ && *pending_ == level)
    return out;  // the same level again: keep its original start
  if (level == stable_) {
    pending_.reset();  // a bounce back before settling
    return out;
  }
  pending_ = level;
  since_ = at;
  return out;
}

std::optional<ButtonEvent> Debouncer::poll(Millis now) {
  if (pending_ && now - since_ >= settle_) {
    stable_ = *pending_;
    pending_.reset();
    return ButtonEvent{stable_, since_ + settle_};
  }
  return std::nullopt;
}

}  // namespace bodybooth::booth
