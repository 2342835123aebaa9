// Number formatting for the text model formats (VRML97, X3D): locale-independent fixed point,
// written as scaled integers (exact rounding to the last place, no "-0.000", and several
// times faster than formatting a double: the big arrays are most of a model's bytes).
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>

namespace bodybooth::exporter::text {

inline void appendFixed(std::string& out, double v, int decimals) {
  static constexpr int64_t kScale[] = {1, 10, 100, 1000, 10000, 100000, 1000000};
  const int64_t scale = kScale[std::clamp(decimals, 0, 6)];
  const int64_t q = std::llround(v * static_cast<double>(scale));
  const uint64_t mag = static_cast<uint64_t>(q < 0 ? -q : q);
  if (q < 0)
    out += '-';
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, mag / static_cast<uint64_t>(scale));
  out.append(buf, static_cast<size_t>(r.ptr - buf));
  if (decimals <= 0)
    return;
  out += '.';
  uint64_t frac = mag % static_cast<uint64_t>(scale);
  char digits[8];
  for (int i = decimals - 1; i >= 0; --i) {
    digits[i] = static_cast<char>('0' + frac % 10);
    frac /= 10;
  }
  out.append(digits, static_cast<size_t>(decimals));
}

inline void appendInt(std::string& out, long v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, static_cast<size_t>(r.ptr - buf));
}

inline std::string fixed(double v, int decimals = 5) {
  std::string s;
  appendFixed(s, v, decimals);
  return s;
}

}  // namespace bodybooth::exporter::text
