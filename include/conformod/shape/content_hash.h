#pragma once
/// \file content_hash.h
/// The content hash that keys the shape index: 64-bit FNV-1a (Fowler–Noll–Vo, variant 1a) over the raw bytes
/// of a mesh file, offset basis 0xcbf29ce484222325, prime 0x100000001b3, printed as 16 lower-case hex digits.
/// It identifies *content*, not security: it is not collision resistant against an adversary (no crypto library
/// is linked), but an accidental collision between two of a user's files has probability about n²/2⁶⁵.
/// Reference values (tests): "" → cbf29ce484222325, "a" → af63dc4c8601ec8c, "foobar" → 85944171f73967e8.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace conformod {

/// Incremental FNV-1a 64: feed bytes in any chunking, the result is the same.
class Fnv1a64 {
 public:
  static constexpr std::uint64_t kOffsetBasis = 0xcbf29ce484222325ull;
  static constexpr std::uint64_t kPrime = 0x100000001b3ull;
  void update(const void* data, std::size_t size);
  void update(std::string_view bytes) { update(bytes.data(), bytes.size()); }
  std::uint64_t value() const { return state_; }

 private:
  std::uint64_t state_ = kOffsetBasis;
};

std::uint64_t fnv1a64(std::string_view bytes);

/// 16 lower-case hex digits.
std::string hashToHex(std::uint64_t hash);

struct ContentHash {
  std::uint64_t value = 0;
  std::uint64_t bytes = 0;   ///< file size
  std::string hex() const { return hashToHex(value); }
};

/// Hashes a file's bytes (streamed in 1 MiB chunks).
/// \throw InvalidInputError if the file is missing or unreadable.
ContentHash hashFile(const std::string& path);

}  // namespace conformod
