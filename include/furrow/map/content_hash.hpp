// Content hashes (SHA-256, OpenSSL's): what the setup cache keys its artifacts by and what a
// frame's record checks its files against on resume. Hex digests, lower case.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace furrow::map {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  void update(const void* data, std::size_t bytes);
  void update(std::string_view text) { update(text.data(), text.size()); }
  // The digest of everything updated so far (64 hex digits); the hash cannot be updated after.
  std::string hex();

 private:
  struct State;
  std::unique_ptr<State> m_state;
};

std::string sha256_hex(std::string_view text);

struct FileHash {
  std::uint64_t bytes = 0;
  std::string sha256;
};
// The file read whole; InputError naming it when it cannot be read.
FileHash hash_file(const std::string& path);

}  // namespace furrow::map
