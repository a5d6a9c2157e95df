#include "staged_outputs.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>

#include "conformod/errors.h"
#include "exit_codes.h"
#include "conformod/file_checks.h"

namespace conformod::cli {

namespace fs = std::filesystem;

StagedOutputs::~StagedOutputs() {
  std::error_code ignored;
  for (const auto& [dir, staging] : stagingDirs_) fs::remove_all(staging, ignored);
}

std::string StagedOutputs::stage(const std::string& finalPath) {
  std::error_code ec;
  if (fs::path(finalPath).filename().empty() || fs::is_directory(fs::symlink_status(finalPath, ec)))
    throw UsageError("output path " + finalPath + " names a directory, not a file");
  const fs::path target = outputDestination(finalPath);
  for (const auto& p : finalPaths_)
    if (p == target.string()) throw UsageError("two outputs name the same file " + finalPath);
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

std::string StagedOutputs::namingDestinations(std::string message) const {
  for (const auto& [dir, staging] : stagingDirs_)
    for (std::size_t at; (at = message.find(staging)) != std::string::npos;) message.replace(at, staging.size(), dir);
  return message;
}

void StagedOutputs::writeThenCommit(const std::function<void()>& writeFiles) {
  try {
    writeFiles();
  } catch (const Error& e) {
    throw Error(e.kind(), namingDestinations(e.what()));
  }
  commit();
}

void StagedOutputs::commit() {
  std::vector<std::pair<fs::path, std::string>> moves;  // staged file -> its destination
  for (const auto& [dir, staging] : stagingDirs_) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(staging, ec))
      moves.emplace_back(entry.path(), outputDestination((fs::path(dir) / entry.path().filename()).string()));
    if (ec) throw InvalidInputError(dir + ": cannot write (" + ec.message() + ")");
  }
  for (const auto& [file, destination] : moves) {
    std::error_code ec;
    fs::rename(file, destination, ec);
    if (ec) throw InvalidInputError(destination + ": cannot write (" + ec.message() + ")");
  }
}

}  // namespace conformod::cli
