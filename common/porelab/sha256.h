// SHA-256 (FIPS 180-4) through OpenSSL's EVP interface, the one wrapper of libcrypto: scene
// hashes in checkpoints, content checksums of HDF5 groups (h5.h), sweep manifests.
#pragma once
#include <cstddef>
#include <string>
#include <string_view>

namespace porelab {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  void update(const void* data, size_t n);
  void update(std::string_view s) { update(s.data(), s.size()); }
  std::string hex();  // finishes: 64 lower-case hex digits

 private:
  void* ctx_;  // EVP_MD_CTX
};

std::string sha256_hex(std::string_view data);

}  // namespace porelab
