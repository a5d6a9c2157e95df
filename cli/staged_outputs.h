#pragma once
// All-or-nothing output files for one command: every file is first written into a hidden staging folder
// beside its destination, and only when all of them exist are they renamed into place. A failure part-way
// (a full disk, a bad --png path after --map succeeded) leaves none of this run's files behind. Destinations
// are regular files only (docs/security.md, "Outputs"): a device, FIFO or socket in their place is refused
// when the file is staged, before any work, and checked again just before the rename.

#include <functional>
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

  /// Where to write the file that should end up at `finalPath` (its symbolic links resolved once): same name,
  /// inside a staging folder in the same directory (so the final rename stays on one file system). Files
  /// written beside it (e.g. an OBJ's .mtl and texture) are staged too and move with it.
  /// \throw UsageError if two outputs name the same file or `finalPath` names a directory; InvalidInputError if
  /// the directory is not writable or something other than a regular file is at `finalPath`.
  std::string stage(const std::string& finalPath);

  /// Runs `writeFiles` (which writes the staged paths), then commit(). An error it throws names the
  /// destinations, never the staging folder.
  void writeThenCommit(const std::function<void()>& writeFiles);

  /// Renames every staged file into its directory, replacing existing regular files.
  /// \throw InvalidInputError if a destination is no longer a regular file (then nothing moves) or a rename
  /// fails (files already moved stay; the rest are removed).
  void commit();

 private:
  /// `message` with each staging folder replaced by its destination directory.
  std::string namingDestinations(std::string message) const;

  std::map<std::string, std::string> stagingDirs_;  // destination directory -> its staging folder
  std::vector<std::string> finalPaths_;
};

}  // namespace conformod::cli
