// Logging by category with run-time levels, to stderr (the journal keeps it).
//
//   BB_LOG(Vision, Info) << "front view: " << n << " corners";
//
// Levels per category come from setLogLevels("vision=debug,*=warning") or the
// BODYBOOTH_LOG environment variable, read once at the first message. Thread-safe: each
// message is formatted locally and written with one call.
#pragma once

#include <sstream>
#include <string>
#include <string_view>

namespace bodybooth::log {

enum class Level { Debug = 0, Info = 1, Warning = 2, Error = 3, Off = 4 };

// Parses "cat=level,cat=level,*=level"; throws std::invalid_argument naming a bad entry.
void setLogLevels(std::string_view spec);
bool enabled(std::string_view category, Level level);

class Message {
 public:
  Message(std::string_view category, Level level);
  ~Message();
  Message(const Message&) = delete;
  Message& operator=(const Message&) = delete;
  template <typename T>
  Message& operator<<(const T& value) {
    stream_ << value;
    return *this;
  }

 private:
  std::string_view category_;
  Level level_;
  std::ostringstream stream_;
};

}  // namespace bodybooth::log

#define BB_LOG(category, level)                                                \
  if (!::bodybooth::log::enabled(#category, ::bodybooth::log::Level::level)) { \
  } else                                                                       \
    ::bodybooth::log::Message(#category, ::bodybooth::log::Level::level)
