#include "host/web/users.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "host/web/password.hpp"

namespace bodybooth::web {
namespace fs = std::filesystem;
namespace {

bool validName(const std::string& name) {
  if (name.empty() || name.size() > 64)
    return false;
  for (const char c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-')
      return false;
  }
  return true;
}

// The whole file, written beside it, flushed to disk and renamed over it (mode 0600), owned
// as the file was, or as its directory is when new: `users add` run as root for a host that
// runs as its own account leaves a file that account reads.
void writeUsers(const fs::path& file, const std::map<std::string, User>& users) {
  std::string text =
      "# bodybooth console users: name role scrypt-hash (`bodybooth-host users add`)\n";
  for (const auto& [name, user] : users) {
    text += name + " " + roleName(user.role) + " " + user.hash + "\n";
  }
  const fs::path tmp = file.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0)
    throw UserError(tmp.string() + ": cannot write: " + std::strerror(errno));
  struct stat owner {};
  if (::stat(file.c_str(), &owner) == 0 ||
      ::stat(file.parent_path().empty() ? "." : file.parent_path().c_str(), &owner) == 0) {
    if (::geteuid() == 0 && ::fchown(fd, owner.st_uid, owner.st_gid) != 0) {
      // Left as root's: the host then cannot read it, and says so when a user logs in.
    }
  }
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
                  ::fsync(fd) == 0;
  const int err = errno;
  ::close(fd);
  if (!ok || ::rename(tmp.c_str(), file.c_str()) != 0) {
    const int why = ok ? errno : err;
    fs::remove(tmp);
    throw UserError(file.string() + ": cannot write: " + std::strerror(why));
  }
}

}  // namespace

const char* roleName(Role r) {
  switch (r) {
    case Role::Viewer:
      return "viewer";
    case Role::Operator:
      return "operator";
    case Role::Admin:
      return "admin";
  }
  return "?";
}

std::optional<Role> parseRole(const std::string& name) {
  for (const Role r : {Role::Viewer, Role::Operator, Role::Admin}) {
    if (name == roleName(r))
      return r;
  }
  return std::nullopt;
}

std::map<std::string, User> readUsers(const fs::path& file) {
  std::map<std::string, User> users;
  std::ifstream in(file);
  if (!in) {
    if (fs::exists(file))
      throw UserError(file.string() + ": cannot read: " + std::strerror(errno));
    return users;
  }
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#')
      continue;
    std::istringstream fields(line);
    std::string name, role, hash, extra;
    fields >> name >> role >> hash;
    const auto r = parseRole(role);
    if (!validName(name) || !r || hash.rfind("$scrypt$", 0) != 0 || (fields >> extra))
      throw UserError(file.string() + ":" + std::to_string(number) +
                      ": expected \"name viewer|operator|admin $scrypt$…\"");
    users[name] = User{*r, hash};
  }
  return users;
}

void addUser(const fs::path& file, const std::string& name, Role role,
             const std::string& password) {
  if (!validName(name))
    throw UserError("user name \"" + name + "\": use 1–64 letters, digits, '.', '_' or '-'");
  if (password.empty())
    throw UserError("user " + name + ": the password is empty");
  auto users = readUsers(file);
  users[name] = User{role, hashPassword(password)};
  writeUsers(file, users);
}

bool removeUser(const fs::path& file, const std::string& name) {
  auto users = readUsers(file);
  if (users.erase(name) == 0)
    return false;
  writeUsers(file, users);
  return true;
}

}  // namespace bodybooth::web
