#include "conformod/shape/content_hash.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <unistd.h>
#include <vector>

#include "conformod/errors.h"
#include "conformod/file_checks.h"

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
  const RegularFile file(path);  // a FIFO or /dev/zero is refused here, never read
  std::vector<unsigned char> buffer(1 << 20);
  Fnv1a64 h;
  ContentHash out;
  for (;;) {
    const ssize_t n = ::read(file.descriptor(), buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InvalidInputError(path + ": read error (" + std::strerror(errno) + ")");
    if (n == 0) break;
    h.update(buffer.data(), static_cast<std::size_t>(n));
    out.bytes += static_cast<std::size_t>(n);
  }
  out.value = h.value();
  return out;
}

}  // namespace conformod
