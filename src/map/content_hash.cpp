#include "furrow/map/content_hash.hpp"

#include <openssl/evp.h>

#include <cstdio>
#include <fstream>
#include <vector>

#include "furrow/error.hpp"

namespace furrow::map {

struct Sha256::State {
  EVP_MD_CTX* ctx = nullptr;
};

Sha256::Sha256() : m_state(std::make_unique<State>()) {
  m_state->ctx = EVP_MD_CTX_new();
  if (!m_state->ctx || EVP_DigestInit_ex(m_state->ctx, EVP_sha256(), nullptr) != 1)
    throw Error(ExitCode::internal, "map::Sha256: OpenSSL cannot start a SHA-256 digest");
}

Sha256::~Sha256() {
  EVP_MD_CTX_free(m_state->ctx);
}

void Sha256::update(const void* data, std::size_t bytes) {
  if (bytes > 0 && EVP_DigestUpdate(m_state->ctx, data, bytes) != 1)
    throw Error(ExitCode::internal, "map::Sha256: OpenSSL's digest update failed");
}

std::string Sha256::hex() {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_DigestFinal_ex(m_state->ctx, digest, &length) != 1)
    throw Error(ExitCode::internal, "map::Sha256: OpenSSL's digest failed");
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(2 * length);
  for (unsigned int i = 0; i < length; ++i) {
    out.push_back(digits[digest[i] >> 4]);
    out.push_back(digits[digest[i] & 15]);
  }
  return out;
}

std::string sha256_hex(std::string_view text) {
  Sha256 h;
  h.update(text);
  return h.hex();
}

FileHash hash_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open '" + path + "' to hash it");
  Sha256 h;
  FileHash r;
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), std::streamsize(buffer.size()));
    const auto got = in.gcount();
    if (got <= 0) break;
    h.update(buffer.data(), std::size_t(got));
    r.bytes += std::uint64_t(got);
  }
  if (in.bad()) throw InputError("reading '" + path + "' to hash it failed");
  r.sha256 = h.hex();
  return r;
}

}  // namespace furrow::map
