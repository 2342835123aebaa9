// Content digests that name what a scan was made with (a booth's configuration, a camera
// calibration): SHA-256 through OpenSSL.
#pragma once

#include <string>
#include <string_view>

namespace bodybooth::sys {

// "sha256:" and the 64 lower-case hex digits of SHA-256(bytes).
std::string sha256Digest(std::string_view bytes);

}  // namespace bodybooth::sys
