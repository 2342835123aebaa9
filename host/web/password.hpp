// Console passwords, stored only as a slow salted hash: scrypt (OpenSSL's EVP_PBE_scrypt,
// RFC 7914) with a random 16-byte salt, encoded with its cost as
// "$scrypt$ln=15,r=8,p=1$<salt>$<hash>" (base64), so that a stronger cost later still
// verifies the hashes made before it.
#pragma once

#include <string>
#include <string_view>

namespace bodybooth::web {

struct ScryptCost {
  int log2_n = 15;  // N = 2^15: 32 MiB and about 0.1 s a hash on the host
  int r = 8;
  int p = 1;
};

std::string hashPassword(std::string_view password, ScryptCost cost = {});
// False for a wrong password; throws std::invalid_argument naming what is wrong with an
// encoded hash that cannot be read.
bool verifyPassword(std::string_view password, std::string_view encoded);

}  // namespace bodybooth::web
