#include "conformod/shape/content_hash.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <vector>

#include "conformod/errors.h"

namespace conformod {

void Fnv1a64::update(const void* data, std::size_t size) {
  // FNV-1a: xor the byte in, then multiply by the FNV prime (http://www.isthe.com/chongo/tech/comp/fnv/).
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = state_;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= kPrime;
  }
  state_ = h;
}

std::uint64_t fnv1a64(std::string_view bytes) {
  Fnv1a64 h;
  h.update(bytes);
  return h.value();
}

std::string hashToHex(std::uint64_t hash) {
  static const char* digits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, hash >>= 4) s[i] = digits[hash & 0xf];
  return s;
}

ContentHash hashFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InvalidInputError(path + ": is a directory, not a mesh file");
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw InvalidInputError(path + ": cannot open (" + std::strerror(errno) + ")");
  std::vector<unsigned char> buffer(1 << 20);
  Fnv1a64 h;
  ContentHash out;
  for (;;) {
    const std::size_t n = std::fread(buffer.data(), 1, buffer.size(), f.get());
    h.update(buffer.data(), n);
    out.bytes += n;
    if (n < buffer.size()) {
      if (std::ferror(f.get())) throw InvalidInputError(path + ": read error");
      break;
    }
  }
  out.value = h.value();
  return out;
}

}  // namespace conformod
