// A scan directory as one ScanPackage message, and back. The host checks every package it
// receives before it stores it: the scan id, each file name (relative, no "..", no
// absolute or hidden paths, no duplicates), the sizes against the limits, and the manifest,
// which must parse and carry the package's scan id.
#pragma once

#include <filesystem>

#include "common/wire/frame.hpp"

namespace bodybooth::wire {

// Every regular file under `scan_dir` (sub-directories such as raw/ included). Throws
// WireError when the directory breaks a limit or has no manifest.
v1::ScanPackage packScanDir(const std::filesystem::path& scan_dir, const Limits& limits = {});

// Throws WireError naming the first thing wrong.
void checkPackage(const v1::ScanPackage& package, const Limits& limits = {});

// Writes a checked package's files under `dir` (created; it must not exist yet), each file
// fsynced, then the directories.
void writePackage(const v1::ScanPackage& package, const std::filesystem::path& dir);

}  // namespace bodybooth::wire
