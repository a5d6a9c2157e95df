#include "conformod/shape/corners_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "conformod/errors.h"

namespace conformod {
namespace fs = std::filesystem;

std::optional<CornerIds> parseCornerList(const std::string& text, const std::string& field) {
  if (text == "auto") return std::nullopt;
  CornerIds c{};
  std::stringstream s(text);
  std::string item;
  int k = 0;
  const auto refusal = [&](const std::string& reason) { return invalidValue({field, text}, reason); };
  const std::string usage = "takes 'auto' or exactly four vertex ids, e.g. 12,40,77,103";
  while (std::getline(s, item, ',')) {
    if (k == 4) throw refusal(usage);
    try {
      std::size_t used = 0;
      c[k] = std::stoll(item, &used);
      if (used != item.size() || item.empty() || c[k] < 0) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw refusal("'" + item + "' is not a vertex id");
    }
    ++k;
  }
  if (k != 4 || (!text.empty() && text.back() == ',')) throw refusal(usage);
  return c;
}

std::string cornerListToString(const std::optional<CornerIds>& corners) {
  if (!corners) return "auto";
  return std::to_string((*corners)[0]) + "," + std::to_string((*corners)[1]) + "," + std::to_string((*corners)[2]) +
         "," + std::to_string((*corners)[3]);
}

CornersFile CornersFile::read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInputError(path + ": cannot read the corners file");
  std::ostringstream s;
  s << in.rdbuf();
  return parse(s.str(), path);
}

CornersFile CornersFile::parse(const std::string& text, const std::string& sourceName) {
  CornersFile out;
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = sourceName + ":" + std::to_string(lineNo) + ": ";
    std::istringstream fields(line);
    std::string key, corners, extra;
    if (!(fields >> key) || key[0] == '#') continue;
    if (!(fields >> corners))
      throw InvalidInputError(where + "expected 'MESH<TAB>p1,p2,p3,p4' (or 'MESH<TAB>auto')");
    if (fields >> extra) throw InvalidInputError(where + "unexpected text '" + extra + "' after the corners");
    std::optional<CornerIds> ids;
    try {
      ids = parseCornerList(corners, "corners");
    } catch (const InvalidRequestError& e) {
      throw InvalidInputError(where + e.what());
    }
    if (!out.byKey_.emplace(key, ids).second) throw InvalidInputError(where + "'" + key + "' is listed twice");
  }
  return out;
}

const std::optional<CornerIds>* CornersFile::find(const std::string& meshPath) const {
  if (auto it = byKey_.find(meshPath); it != byKey_.end()) return &it->second;
  std::error_code ec;
  const fs::path absolute = fs::absolute(meshPath, ec).lexically_normal();
  if (!ec)
    if (auto it = byKey_.find(absolute.string()); it != byKey_.end()) return &it->second;
  if (auto it = byKey_.find(fs::path(meshPath).filename().string()); it != byKey_.end()) return &it->second;
  return nullptr;
}

}  // namespace conformod
