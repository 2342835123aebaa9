// The console's users: one line per user in a file only the host's account may read
// ("name role hash"; host.yaml `web.users`, by default <store_dir>/users), written whole and
// renamed into place. `bodybooth-host users add` edits it; a running console reads it again
// when it changes, so a user added or removed takes effect at the next login.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace bodybooth::web {

// Each role may do what the ones before it may.
enum class Role { Viewer, Operator, Admin };
const char* roleName(Role r);
std::optional<Role> parseRole(const std::string& name);

struct User {
  Role role = Role::Viewer;
  std::string hash;  // hashPassword()
};

class UserError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A missing file is no users. Throws UserError naming the file and line that is malformed.
std::map<std::string, User> readUsers(const std::filesystem::path& file);
// Adds the user or replaces its role and password; throws UserError for a bad name (1–64 of
// a-z A-Z 0-9 . _ -), an empty password or a file that cannot be written.
void addUser(const std::filesystem::path& file, const std::string& name, Role role,
             const std::string& password);
// Whether there was such a user.
bool removeUser(const std::filesystem::path& file, const std::string& name);

}  // namespace bodybooth::web
