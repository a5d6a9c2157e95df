#pragma once
// Internal: JSON text of the shape layer's objects. Text from files and file names need not be UTF-8: invalid
// bytes are written as U+FFFD (docs/cli.md "Exit codes"), so a file name never makes a JSON writer throw.

#include <nlohmann/json.hpp>
#include <string>

namespace conformod::detail {

inline std::string jsonText(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace conformod::detail
