// `conformod index add DB MESH... --scheduler tcp://HOST:PORT`: the distributed indexer is the Python package's
// conformod.dask (a Dask client must be a Python process), so the CLI replaces itself with
// `python3 -m conformod.dask DB MESH... --scheduler ...` and the same flags; exit codes are those of the CLI
// (6: the scheduler cannot be reached or Dask is missing; the index is then untouched).

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "shape_commands.h"

#ifndef CONFORMOD_PYTHON_EXECUTABLE
#define CONFORMOD_PYTHON_EXECUTABLE "python3"
#endif
#ifndef CONFORMOD_PYTHON_INSTALL_DIR
#define CONFORMOD_PYTHON_INSTALL_DIR "lib/python3/dist-packages"
#endif

namespace conformod::cli {
namespace fs = std::filesystem;

namespace {
/// Where the package `conformod` is: beside the executable in the build tree (build/python), else the install
/// prefix's dist-packages (bin/../lib/python3/dist-packages for /usr, else bin/../CONFORMOD_PYTHON_INSTALL_DIR,
/// as python/CMakeLists.txt installs it). Empty if none holds it.
std::string packageFolder() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  const fs::path prefix = exe.parent_path().parent_path();
  for (const fs::path& folder : {exe.parent_path() / "python", prefix / "lib/python3/dist-packages",
                                 prefix / CONFORMOD_PYTHON_INSTALL_DIR})
    if (fs::exists(folder / "conformod" / "__init__.py", ec)) return folder.string();
  return "";
}
}  // namespace

[[noreturn]] void execDistributedAdd(const std::vector<std::string>& args) {
  const char* override = std::getenv("CONFORMOD_PYTHON");
  const std::string python = override && *override ? override : CONFORMOD_PYTHON_EXECUTABLE;
  if (const std::string folder = packageFolder(); !folder.empty()) {
    const char* previous = std::getenv("PYTHONPATH");
    const std::string value = previous && *previous ? folder + ":" + previous : folder;
    setenv("PYTHONPATH", value.c_str(), 1);
  }
  std::vector<std::string> argvText = {python, "-m", "conformod.dask"};
  argvText.insert(argvText.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argvText) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  execvp(python.c_str(), argv.data());
  std::cerr << "conformod: error: --scheduler: cannot run " << python << " (" << std::strerror(errno)
            << "; set CONFORMOD_PYTHON to a python3 with python3-distributed)" << std::endl;
  std::exit(kExitCluster);
}

}  // namespace conformod::cli
