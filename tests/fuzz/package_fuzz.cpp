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
  // An accepted name is one or two non-empty components, none starting with a dot (so none
  // is "." or ".."): it can neither escape the scan directory nor hide in it. Dots inside a
  // component ("front..jpg") are harmless.
  for (const auto& f : package.files()) {
    const std::string& n = f.name();
    const size_t slash = n.find('/');
    for (const std::string& part :
         {n.substr(0, slash),
          slash == std::string::npos ? std::string("x") : n.substr(slash + 1)}) {
      if (part.empty() || part[0] == '.' || part.find('/') != std::string::npos)
        std::abort();  // an accepted name that could escape or hide
    }
  }
  return 0;
}
