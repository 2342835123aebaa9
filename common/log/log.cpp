#include "common/log/log.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>
#include <mutex>
#include <stdexcept>

namespace bodybooth::log {
namespace {

struct Levels {
  std::mutex mutex;
  bool initialised = false;
  Level fallback = Level::Info;
  std::map<std::string, Level, std::less<>> per_category;
};

Levels& levels() {
  static Levels instance;
  return instance;
}

Level parseLevel(std::string_view text) {
  if (text == "debug")
    return Level::Debug;
  if (text == "info")
    return Level::Info;
  if (text == "warning" || text == "warn")
    return Level::Warning;
  if (text == "error")
    return Level::Error;
  if (text == "off")
    return Level::Off;
  throw std::invalid_argument("log level '" + std::string(text) +
                              "' is not one of debug, info, warning, error, off");
}

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

void applySpec(Levels& l, std::string_view spec) {
  while (!spec.empty()) {
    const size_t comma = spec.find(',');
    const std::string_view entry = spec.substr(0, comma);
    spec = comma == std::string_view::npos ? std::string_view{} : spec.substr(comma + 1);
    if (entry.empty())
      continue;
    const size_t eq = entry.find('=');
    if (eq == std::string_view::npos) {
      l.fallback = parseLevel(entry);
      continue;
    }
    const std::string category = lower(entry.substr(0, eq));
    const Level level = parseLevel(entry.substr(eq + 1));
    if (category == "*") {
      l.fallback = level;
    } else {
      l.per_category[category] = level;
    }
  }
}

void initialiseLocked(Levels& l) {
  if (l.initialised)
    return;
  l.initialised = true;
  if (const char* env = std::getenv("BODYBOOTH_LOG")) {
    try {
      applySpec(l, env);
    } catch (const std::invalid_argument&) {
      // A bad environment value must not stop the program; the defaults stay.
    }
  }
}

const char* levelName(Level level) {
  switch (level) {
    case Level::Debug:
      return "debug";
    case Level::Info:
      return "info";
    case Level::Warning:
      return "warning";
    case Level::Error:
      return "error";
    case Level::Off:
      break;
  }
  return "off";
}

}  // namespace

void setLogLevels(std::string_view spec) {
  Levels& l = levels();
  std::lock_guard lock(l.mutex);
  initialiseLocked(l);
  Levels parsed;
  parsed.fallback = l.fallback;
  parsed.per_category = l.per_category;
  applySpec(parsed, spec);  // throws before anything changes
  l.fallback = parsed.fallback;
  l.per_category = std::move(parsed.per_category);
}

bool enabled(std::string_view category, Level level) {
  Levels& l = levels();
  std::lock_guard lock(l.mutex);
  initialiseLocked(l);
  const auto it = l.per_category.find(lower(category));
  const Level threshold = it == l.per_category.end() ? l.fallback : it->second;
  return level >= threshold && level != Level::Off;
}

Message::Message(std::string_view category, Level level) : category_(category), level_(level) {}

Message::~Message() {
  const std::string line = lower(category_) + " " + levelName(level_) + ": " + stream_.str() + "\n";
  [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, line.data(), line.size());
}

}  // namespace bodybooth::log
