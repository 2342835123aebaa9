#include "common/web/static_files.hpp"

#include <algorithm>
#include <cctype>

namespace bodybooth::web {
namespace fs = std::filesystem;

std::string percentDecode(std::string_view s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(std::string(s.substr(i + 1, 2)), nullptr, 16));
      i += 2;
    } else {
      out += s[i] == '+' ? ' ' : s[i];
    }
  }
  return out;
}

std::vector<std::string> splitPath(std::string_view path) {
  std::vector<std::string> parts;
  while (!path.empty()) {
    const size_t slash = path.find('/');
    if (slash != 0)
      parts.push_back(percentDecode(path.substr(0, slash)));
    path = slash == std::string_view::npos ? std::string_view{} : path.substr(slash + 1);
  }
  return parts;
}

std::map<std::string, std::string> parseQuery(std::string_view q) {
  std::map<std::string, std::string> out;
  while (!q.empty()) {
    const size_t amp = q.find('&');
    const std::string_view pair = q.substr(0, amp);
    const size_t eq = pair.find('=');
    out[percentDecode(pair.substr(0, eq))] =
        eq == std::string_view::npos ? "" : percentDecode(pair.substr(eq + 1));
    q = amp == std::string_view::npos ? std::string_view{} : q.substr(amp + 1);
  }
  return out;
}

std::optional<fs::path> fileUnder(const fs::path& root, const std::vector<std::string>& names) {
  if (names.empty())
    return std::nullopt;
  fs::path p = root;
  for (const std::string& n : names) {
    if (n.empty() || n == "." || n == ".." || n.find('\0') != std::string::npos ||
        n.find('/') != std::string::npos)
      return std::nullopt;
    p /= n;
  }
  std::error_code ec;
  const fs::path real = fs::canonical(p, ec);
  if (ec)
    return std::nullopt;
  const fs::path base = fs::canonical(root, ec);
  if (ec || !fs::is_regular_file(real, ec))
    return std::nullopt;
  const auto [r, b] = std::mismatch(real.begin(), real.end(), base.begin(), base.end());
  if (b != base.end())
    return std::nullopt;
  return real;
}

std::string contentType(const fs::path& file) {
  static const std::map<std::string, std::string> kTypes = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".svg", "image/svg+xml"},
      {".glb", "model/gltf-binary"},
      {".wrl", "model/vrml"},
      {".x3d", "model/x3d+xml"},
      {".csv", "text/csv; charset=utf-8"},
      {".txt", "text/plain; charset=utf-8"},
      {".log", "text/plain; charset=utf-8"}};
  const auto it = kTypes.find(file.extension().string());
  return it == kTypes.end() ? "application/octet-stream" : it->second;
}

}  // namespace bodybooth::web
