// What both of the product's web servers (the host's console, the booth's subject screen)
// need to serve their pages: request paths taken apart, files found under a root without
// ever leaving it, and their content types.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bodybooth::web {

std::string percentDecode(std::string_view s);
// "/a/b%20c/" → {"a", "b c"}: the names between slashes, each percent-decoded.
std::vector<std::string> splitPath(std::string_view path);
// "x=1&y=a%20b" → {x: 1, y: a b}.
std::map<std::string, std::string> parseQuery(std::string_view query);
// A relative path of plain names (no "", ".", "..", "/" or NUL in any) that is a regular file
// under `root` once symbolic links are followed; nothing otherwise.
std::optional<std::filesystem::path> fileUnder(const std::filesystem::path& root,
                                               const std::vector<std::string>& names);
// By extension: the page's and the models' types; application/octet-stream otherwise.
std::string contentType(const std::filesystem::path& file);

}  // namespace bodybooth::web
