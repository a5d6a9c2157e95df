#include "staged_outputs.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "conformod/errors.h"

namespace conformod::cli {

namespace fs = std::filesystem;

StagedOutputs::~StagedOutputs() {
  std::error_code ignored;
  for (const auto& [dir, staging] : stagingDirs_) fs::remove_all(staging, ignored);
}

std::string StagedOutputs::stage(const std::string& finalPath) {
  const fs::path target = fs::absolute(fs::path(finalPath)).lexically_normal();
  for (const auto& p : finalPaths_)
    if (p == target.string()) throw UsageError("two outputs name the same file " + finalPath);
  std::error_code ec;
  if (target.filename().empty() || fs::is_directory(target, ec))
    throw UsageError("output path " + finalPath + " names a directory, not a file");
  const std::string dir = target.parent_path().string();
  auto it = stagingDirs_.find(dir);
  if (it == stagingDirs_.end()) {
    std::string pattern = (target.parent_path() / ".conformod-staging-XXXXXX").string();
    if (!mkdtemp(pattern.data()))
      throw InvalidInputError(finalPath + ": cannot open for writing (" + dir + ": " + std::strerror(errno) + ")");
    it = stagingDirs_.emplace(dir, pattern).first;
  }
  finalPaths_.push_back(target.string());
  return (fs::path(it->second) / target.filename()).string();
}

void StagedOutputs::commit() {
  for (const auto& [dir, staging] : stagingDirs_) {
    std::error_code ec;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(staging, ec)) files.push_back(entry.path());
    if (ec) throw InvalidInputError(dir + ": cannot write (" + ec.message() + ")");
    for (const auto& file : files) {
      fs::rename(file, fs::path(dir) / file.filename(), ec);
      if (ec) throw InvalidInputError((fs::path(dir) / file.filename()).string() + ": cannot write (" + ec.message() + ")");
    }
  }
}

}  // namespace conformod::cli
