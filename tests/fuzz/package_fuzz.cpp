// libFuzzer target: any bytes parsed as a ScanPackage and checked as the host checks what a
// booth sends. checkPackage must accept or throw WireError; a package it accepts must have
// only names that stay inside the scan directory.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/wire/package.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace bodybooth::wire;
  v1::ScanPackage package;
  if (!package.ParseFromArray(data, static_cast<int>(size)))
    return 0;
  try {
    checkPackage(package);
  } catch (const WireError&) {
    return 0;
  }
  for (const auto& f : package.files()) {
    const std::string& n = f.name();
    if (n.empty() || n[0] == '/' || n[0] == '.' || n.find("..") != std::string::npos ||
        n.find("/.") != std::string::npos)
      std::abort();  // an accepted name that could escape or hide
  }
  return 0;
}
