// libFuzzer harness for one mesh reader: the bytes are a file of the format FUZZ_EXTENSION (".obj", ".off",
// ".ply" or ".stl"). Any InvalidInputError is a correct answer; a crash, a sanitizer report, a leak, a hang or
// any other exception is a bug. A soup that reads must be consistent (indices in range, offsets increasing).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "conformod/errors.h"
#include "conformod/mesh/polygon_soup.h"

#ifndef FUZZ_EXTENSION
#error "compile with -DFUZZ_EXTENSION='\".obj\"' (or .off, .ply, .stl)"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    const conformod::PolygonSoup soup = conformod::readPolygonSoupFromBytes(bytes, FUZZ_EXTENSION, "fuzz");
    const long long n = soup.points.rows();
    for (std::size_t f = 0; f < soup.nPolygons(); ++f) {
      if (soup.offsets[f + 1] < soup.offsets[f] + 3) std::abort();
      for (int v : soup.polygon(f))
        if (v < 0 || v >= n) std::abort();
    }
  } catch (const conformod::InvalidInputError&) {
  }
  return 0;
}
