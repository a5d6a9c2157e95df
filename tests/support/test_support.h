#pragma once
// Shared helpers for the test suite: data locations and running the CLI as a user would.

#include <string>
#include <vector>

namespace conformod::test {

/// Folder of the real meshes (configure-time CONFORMOD_MESH_DIR, the repository's data/meshes by default).
/// The meshes ship with the repository, so a missing folder fails the calling test (REQUIRE_MESH_DIR).
std::string meshDir();
bool meshDirAvailable();
std::string meshPath(const std::string& file);
/// tests/data in the source tree.
std::string testDataPath(const std::string& relative);
/// A fresh, empty scratch folder for one test.
std::string scratchDir(const std::string& name);

struct CliResult {
  int exitCode = -1;
  std::string out;
  std::string err;
};
/// Runs the conformod executable with the given arguments (no shell interpretation).
CliResult runCli(const std::vector<std::string>& args);
/// Same, but the child process cannot bypass file permissions even when the tests run as root (its
/// CAP_DAC_OVERRIDE and CAP_DAC_READ_SEARCH are dropped from the bounding set before exec). Exit code 126 if
/// the capabilities could not be dropped.
CliResult runCliWithoutPermissionOverride(const std::vector<std::string>& args);

}  // namespace conformod::test

#define REQUIRE_MESH_DIR()                                                                    \
  do {                                                                                        \
    if (!::conformod::test::meshDirAvailable())                                               \
      FAIL() << "mesh folder missing: " << ::conformod::test::meshDir();                      \
  } while (0)
