#include "host/web/password.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/rand.h>

#include <charconv>
#include <stdexcept>
#include <vector>

namespace bodybooth::web {
namespace {

using Bytes = std::vector<unsigned char>;
constexpr size_t kSaltBytes = 16;
constexpr size_t kHashBytes = 32;

std::string base64(const Bytes& b) {
  std::string out(4 * ((b.size() + 2) / 3), '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()), b.data(),
                                static_cast<int>(b.size()));
  out.resize(static_cast<size_t>(n));
  return out;
}

// `what` must decode to min_bytes … max_bytes.
Bytes unbase64(std::string_view s, size_t min_bytes, size_t max_bytes, const char* what) {
  Bytes out(3 * ((s.size() + 3) / 4));
  const int n = EVP_DecodeBlock(out.data(), reinterpret_cast<const unsigned char*>(s.data()),
                                static_cast<int>(s.size()));
  if (n < 0 || s.size() % 4 != 0)
    throw std::invalid_argument(std::string("password hash: the ") + what + " is not base64");
  // EVP_DecodeBlock counts the padding's zero bytes.
  size_t len = static_cast<size_t>(n);
  for (size_t i = s.size(); i > 0 && s[i - 1] == '='; --i)
    --len;
  out.resize(len);
  if (out.size() < min_bytes || out.size() > max_bytes)
    throw std::invalid_argument(std::string("password hash: the ") + what + " has " +
                                std::to_string(out.size()) + " bytes, not " +
                                std::to_string(min_bytes) +
                                (max_bytes > min_bytes ? " … " + std::to_string(max_bytes) : ""));
  return out;
}

Bytes scrypt(std::string_view password, const Bytes& salt, const ScryptCost& c) {
  Bytes key(kHashBytes);
  const uint64_t n = uint64_t{1} << c.log2_n;
  // Room for scrypt's 128·N·r bytes and its p·128·r block, as RFC 7914 §2 sizes them.
  const uint64_t max_mem = 128 * n * static_cast<uint64_t>(c.r) +
                           128 * static_cast<uint64_t>(c.r) * static_cast<uint64_t>(c.p) +
                           (1u << 20);
  if (EVP_PBE_scrypt(password.data(), password.size(), salt.data(), salt.size(), n,
                     static_cast<uint64_t>(c.r), static_cast<uint64_t>(c.p), max_mem, key.data(),
                     key.size()) != 1)
    throw std::runtime_error("password hash: scrypt failed (out of memory?)");
  return key;
}

int field(std::string_view params, std::string_view name) {
  const std::string key = std::string(name) + "=";
  const size_t at = params.find(key);
  if (at == std::string_view::npos)
    throw std::invalid_argument("password hash: no " + std::string(name) + " in its parameters");
  int v = 0;
  const char* begin = params.data() + at + key.size();
  const auto [end, ec] = std::from_chars(begin, params.data() + params.size(), v);
  if (ec != std::errc() || end == begin)
    throw std::invalid_argument("password hash: " + std::string(name) + " is not a number");
  return v;
}

}  // namespace

std::string hashPassword(std::string_view password, ScryptCost cost) {
  Bytes salt(kSaltBytes);
  if (RAND_bytes(salt.data(), static_cast<int>(salt.size())) != 1)
    throw std::runtime_error("password hash: no random bytes for a salt");
  return "$scrypt$ln=" + std::to_string(cost.log2_n) + ",r=" + std::to_string(cost.r) +
         ",p=" + std::to_string(cost.p) + "$" + base64(salt) + "$" +
         base64(scrypt(password, salt, cost));
}

bool verifyPassword(std::string_view password, std::string_view encoded) {
  // "", "scrypt", params, salt, hash
  std::vector<std::string_view> parts;
  for (size_t at = 0;;) {
    const size_t next = encoded.find('$', at);
    parts.push_back(encoded.substr(at, next == std::string_view::npos ? next : next - at));
    if (next == std::string_view::npos)
      break;
    at = next + 1;
  }
  if (parts.size() != 5 || !parts[0].empty() || parts[1] != "scrypt")
    throw std::invalid_argument("password hash: not of the form $scrypt$ln=…,r=…,p=…$salt$hash");
  const ScryptCost cost{field(parts[2], "ln"), field(parts[2], "r"), field(parts[2], "p")};
  if (cost.log2_n < 10 || cost.log2_n > 22 || cost.r < 1 || cost.r > 32 || cost.p < 1 ||
      cost.p > 16)
    throw std::invalid_argument("password hash: its cost (ln, r, p) is out of range");
  // Salts of 8 bytes and more are read (RFC 7914's test vectors have such); made: 16.
  const Bytes salt = unbase64(parts[3], 8, 64, "salt");
  const Bytes want = unbase64(parts[4], kHashBytes, kHashBytes, "hash");
  const Bytes got = scrypt(password, salt, cost);
  return CRYPTO_memcmp(got.data(), want.data(), want.size()) == 0;
}

}  // namespace bodybooth::web
