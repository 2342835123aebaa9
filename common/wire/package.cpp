#include "common/wire/package.hpp"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "common/scan/manifest.hpp"
#include "common/scan/scan_dir.hpp"

namespace bodybooth::wire {
namespace fs = std::filesystem;
namespace {

// A file name of a package: one or two components of [A-Za-z0-9_.-], none starting with a
// dot, so nothing can escape the scan directory or hide in it.
bool safeName(const std::string& name) {
  if (name.empty() || name.size() > 128)
    return false;
  int components = 1;
  bool start = true;
  for (char c : name) {
    if (c == '/') {
      if (start)
        return false;
      ++components;
      start = true;
      continue;
    }
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok || (start && c == '.'))
      return false;
    start = false;
  }
  return !start && components <= 2;
}

std::string readFile(const fs::path& path, const Limits& limits) {
  const auto size = fs::file_size(path);
  if (size > limits.max_file_bytes)
    throw WireError(path.string() + ": " + std::to_string(size) + " bytes exceeds the " +
                    std::to_string(limits.max_file_bytes) + "-byte file limit");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in)
    throw WireError(path.string() + ": cannot read");
  return s.str();
}

}  // namespace

v1::ScanPackage packScanDir(const fs::path& scan_dir, const Limits& limits) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(scan_dir)) {
    if (entry.is_regular_file())
      files.push_back(fs::relative(entry.path(), scan_dir));
  }
  std::sort(files.begin(), files.end());
  if (files.size() > limits.max_files)
    throw WireError(scan_dir.string() + ": " + std::to_string(files.size()) + " files exceed the " +
                    std::to_string(limits.max_files) + "-file package limit");
  v1::ScanPackage package;
  for (const fs::path& rel : files) {
    v1::PackageFile* f = package.add_files();
    f->set_name(rel.generic_string());
    f->set_data(readFile(scan_dir / rel, limits));
  }
  try {
    package.set_scan_id(scan::readManifest(scan_dir).scan_id);
  } catch (const std::exception& e) {
    throw WireError(e.what());
  }
  checkPackage(package, limits);
  return package;
}

void checkPackage(const v1::ScanPackage& package, const Limits& limits) {
  const std::string& id = package.scan_id();
  if (!scan::isUuid(id))
    throw WireError("package: scan id \"" + id.substr(0, 64) + "\" is not a UUID");
  const std::string where = "package " + id + ": ";
  if (!package.sealed().empty())
    throw WireError(where + "sealed: it is opened with the host's key before it is checked");
  if (static_cast<uint32_t>(package.files_size()) > limits.max_files)
    throw WireError(where + std::to_string(package.files_size()) + " files exceed the " +
                    std::to_string(limits.max_files) + "-file limit");
  std::set<std::string> names;
  uint64_t total = 0;
  const v1::PackageFile* manifest = nullptr;
  for (const auto& f : package.files()) {
    if (!safeName(f.name()))
      throw WireError(where + "file name \"" + f.name().substr(0, 64) + "\" is not allowed");
    if (!names.insert(f.name()).second)
      throw WireError(where + "file \"" + f.name() + "\" appears twice");
    if (f.data().size() > limits.max_file_bytes)
      throw WireError(where + "file \"" + f.name() + "\" of " + std::to_string(f.data().size()) +
                      " bytes exceeds the " + std::to_string(limits.max_file_bytes) +
                      "-byte limit");
    total += f.data().size();
    if (f.name() == scan::kManifestFile)
      manifest = &f;
  }
  for (const std::string& name : names) {
    const auto slash = name.find('/');
    if (slash != std::string::npos && names.contains(name.substr(0, slash)))
      throw WireError(where + "file \"" + name.substr(0, slash) + "\" is also a directory");
  }
  if (total > limits.max_package_bytes)
    throw WireError(where + std::to_string(total) + " bytes exceed the " +
                    std::to_string(limits.max_package_bytes) + "-byte package limit");
  if (!manifest)
    throw WireError(where + "no manifest.json");
  scan::Manifest m;
  try {
    m = scan::manifestFromJson(manifest->data(), where + "manifest.json");
  } catch (const std::exception& e) {
    throw WireError(e.what());
  }
  if (m.scan_id != id)
    throw WireError(where + "manifest.json names scan " + m.scan_id);
}

void writePackage(const v1::ScanPackage& package, const fs::path& dir) {
  if (fs::exists(dir))
    throw WireError(dir.string() + ": already exists");
  fs::create_directories(dir);
  std::set<fs::path> dirs = {dir};
  for (const auto& f : package.files()) {
    const fs::path path = dir / f.name();
    if (path.parent_path() != dir && dirs.insert(path.parent_path()).second)
      fs::create_directories(path.parent_path());
    scan::writeFileAtomic(path, f.data());
  }
  for (const fs::path& d : dirs) {
    scan::syncDirectory(d);
  }
}

}  // namespace bodybooth::wire
