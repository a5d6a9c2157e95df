#pragma once
// All-or-nothing output files for one command: every file is first written into a hidden staging folder
// beside its destination, and only when all of them exist are they renamed into place. A failure part-way
// (a full disk, a bad --png path after --map succeeded) leaves none of this run's files behind.

#include <map>
#include <string>
#include <vector>

namespace conformod::cli {

class StagedOutputs {
 public:
  StagedOutputs() = default;
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;
  /// Removes whatever is still staged (nothing after commit()).
  ~StagedOutputs();

  /// Where to write the file that should end up at `finalPath`: same name, inside a staging folder in the
  /// same directory (so the final rename stays on one file system). Files written beside it (e.g. an OBJ's
  /// .mtl and texture) are staged too and move with it.
  /// \throw UsageError if two outputs name the same file; InvalidInputError if the directory is not writable.
  std::string stage(const std::string& finalPath);

  /// Renames every staged file into its directory, replacing existing files.
  /// \throw InvalidInputError if a rename fails (files already moved stay; the rest are removed).
  void commit();

 private:
  std::map<std::string, std::string> stagingDirs_;  // destination directory -> its staging folder
  std::vector<std::string> finalPaths_;
};

}  // namespace conformod::cli
