#pragma once
// Internal: bounded lists of ids for messages ("3, 17, 21, 40, 41, 42, 43, 44 and 19992 more").

#include <span>
#include <string>

namespace conformod::detail {

inline std::string idList(std::span<const int> ids, std::size_t shown = 8) {
  std::string s;
  for (std::size_t k = 0; k < ids.size() && k < shown; ++k) s += (k ? ", " : "") + std::to_string(ids[k]);
  if (ids.size() > shown) s += " and " + std::to_string(ids.size() - shown) + " more";
  return s;
}

}  // namespace conformod::detail
