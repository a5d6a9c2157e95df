#pragma once
// Internal: transparent huge pages for the mesh-sized buffers of reading and cleaning. A first touch of fresh
// memory costs ~10 µs per 4 KiB page on small VMs, a third of cleaning a million-vertex file; one 2 MiB page
// costs about as much as one 4 KiB page. Only the 2 MiB-aligned interior of a buffer the caller has just
// allocated (and not yet written) is advised, and only when the kernel's THP mode is "madvise" or "always" (in
// "never" the call fails harmlessly): no process-wide setting changes.

#include <cstddef>
#include <cstdint>
#include <sys/mman.h>

namespace conformod::detail {

/// Advises the kernel to back [p, p + bytes) with huge pages where whole 2 MiB pages fit (buffers >= 4 MiB).
inline void adviseHugePages(const void* p, std::size_t bytes) {
  constexpr std::uintptr_t kHuge = std::uintptr_t{1} << 21;
  if (p == nullptr || bytes < 2 * kHuge) return;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

/// `v` resized to n elements, its storage advised first (so the zeroing or the writes that follow fault huge pages).
template <typename Vector>
void resizeWithHugePages(Vector& v, std::size_t n) {
  v.reserve(n);
  adviseHugePages(v.data(), n * sizeof(typename Vector::value_type));
  v.resize(n);
}
template <typename Vector, typename T>
void assignWithHugePages(Vector& v, std::size_t n, const T& value) {
  v.reserve(n);
  adviseHugePages(v.data(), n * sizeof(typename Vector::value_type));
  v.assign(n, value);
}
template <typename Vector>
void reserveWithHugePages(Vector& v, std::size_t n) {
  v.reserve(n);
  adviseHugePages(v.data(), v.capacity() * sizeof(typename Vector::value_type));
}

/// Frees v's storage now (`v = {}` would keep its capacity).
template <typename Vector>
void freeStorage(Vector& v) {
  Vector().swap(v);
}

}  // namespace conformod::detail
