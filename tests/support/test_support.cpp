#include "support/test_support.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <linux/capability.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace conformod::test {
namespace fs = std::filesystem;

std::string meshDir() { return CONFORMOD_MESH_DIR; }
bool meshDirAvailable() { return fs::exists(fs::path(meshDir()) / "MANIFEST.tsv"); }
std::string meshPath(const std::string& file) { return (fs::path(meshDir()) / file).string(); }
std::string testDataPath(const std::string& relative) {
  return (fs::path(CONFORMOD_TEST_DATA_DIR) / relative).string();
}

std::string scratchDir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string leaf = name;
  if (info) leaf = std::string(info->test_suite_name()) + "." + info->name() + "." + name;
  const fs::path dir = fs::path(CONFORMOD_TEST_TMP_DIR) / leaf;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

CliResult runCliProcess(const std::vector<std::string>& args, bool dropPermissionOverride) {
  const fs::path dir = fs::path(CONFORMOD_TEST_TMP_DIR) / ("cli." + std::to_string(getpid()));
  fs::create_directories(dir);
  static int counter = 0;
  const fs::path outPath = dir / ("out" + std::to_string(counter) + ".txt");
  const fs::path errPath = dir / ("err" + std::to_string(counter++) + ".txt");
  const pid_t pid = fork();
  if (pid == 0) {
    FILE* o = std::freopen(outPath.c_str(), "w", stdout);
    FILE* e = std::freopen(errPath.c_str(), "w", stderr);
    if (!o || !e) _exit(127);
    if (dropPermissionOverride && (prctl(PR_CAPBSET_DROP, CAP_DAC_OVERRIDE, 0, 0, 0) != 0 ||
                                   prctl(PR_CAPBSET_DROP, CAP_DAC_READ_SEARCH, 0, 0, 0) != 0))
      _exit(126);
    std::vector<char*> argv;
    std::string exe = CONFORMOD_CLI_PATH;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  CliResult r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(outPath);
  r.err = slurp(errPath);
  fs::remove(outPath);
  fs::remove(errPath);
  return r;
}
}  // namespace

CliResult runCli(const std::vector<std::string>& args) { return runCliProcess(args, false); }
CliResult runCliWithoutPermissionOverride(const std::vector<std::string>& args) {
  return runCliProcess(args, true);
}

}  // namespace conformod::test
