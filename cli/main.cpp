// conformod command-line tool: a thin layer over the library. Every failure ends with one line on stderr
// and a documented exit code: 2 usage, 3 unreadable/invalid file, 4 unsupported topology or invalid
// request, 5 numerical failure (1: unexpected internal error).

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <malloc.h>
#include <new>
#include <string>
#include <unistd.h>

#include "cli_common.h"
#include "render_command.h"
#include "shape_commands.h"
#include "viewer_commands.h"
#include "conformod/errors.h"
#include "conformod/solve/solver_tuning.h"

namespace {

/// Process settings that only take effect when a process starts, so the CLI re-executes itself once with them
/// (the library never does this; it is a policy of this executable; measured in bench/):
/// - glibc.malloc.hugetlb=1 in GLIBC_TUNABLES: first touches of fresh memory are the largest single cost of a
///   run on small VMs (~13 µs per 4 KiB page fault, ~40K faults for a 200K-vertex mesh, a third of the run), and
///   glibc's malloc backs its heap with transparent huge pages only with this tunable. Added when the kernel's
///   THP mode is "madvise" (Debian's default; "always" needs nothing, "never" would gain nothing), unless
///   CONFORMOD_HUGE_PAGES=0 or the user set the tunable.
/// - OPENBLAS_NUM_THREADS=1 unless set, while the solver tuning is on (docs/performance.md "Solver tuning"; off with
///   CONFORMOD_SOLVER_TUNING=0): BLAS runs only inside CHOLMOD, on the calling thread by design
///   (solve/solver_tuning.cpp), and an OpenBLAS worker started at load time spins for ~0.1 s of CPU.
/// If the exec fails the run continues with the settings it has.
void reexecWithProcessSettings(char** argv) {
#if !defined(__SANITIZE_ADDRESS__)
  bool changed = false;
  const char* opt = std::getenv("CONFORMOD_HUGE_PAGES");
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const std::string previousTunables = tunables ? tunables : "";
  std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  const bool madviseMode = std::getline(mode, line) && line.find("[madvise]") != std::string::npos;
  if (madviseMode && !(opt && std::strcmp(opt, "0") == 0) &&
      previousTunables.find("glibc.malloc.hugetlb") == std::string::npos) {
    const std::string value = (tunables ? previousTunables + ":" : std::string()) + "glibc.malloc.hugetlb=1";
    changed |= setenv("GLIBC_TUNABLES", value.c_str(), 1) == 0;
  }
  const bool setBlasThreads = conformod::solverTuningEnabled() && !std::getenv("OPENBLAS_NUM_THREADS");
  if (setBlasThreads) changed |= setenv("OPENBLAS_NUM_THREADS", "1", 1) == 0;
  if (!changed) return;
  // The resolved path rather than /proc/self/exe itself, so the process keeps its name ("conformod" in ps, top).
  std::error_code ec;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  if (!ec) execv(self.c_str(), argv);
  if (tunables) setenv("GLIBC_TUNABLES", previousTunables.c_str(), 1);  // exec failed: as we were
  else unsetenv("GLIBC_TUNABLES");
  if (setBlasThreads) unsetenv("OPENBLAS_NUM_THREADS");
#else
  (void)argv;  // AddressSanitizer has its own allocator; keep sanitized runs to a single process
#endif
}

/// One malloc arena for all threads (glibc's M_ARENA_MAX, unless MALLOC_ARENA_MAX or a glibc.malloc.arena_max
/// tunable is set): a circle domain's second thread (docs/performance.md "Circle domains on two threads") otherwise
/// gets an arena of its own whose memory is all first touches, and its page faults cost more than the thread
/// saves on small meshes (alex face without the estimate: 0.31 s against 0.26 s with one arena, and 10–50 MB less
/// peak memory on the sample scans; bench/RESULTS.md).
void shareOneMallocArena() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (std::getenv("MALLOC_ARENA_MAX") || (tunables && std::strstr(tunables, "glibc.malloc.arena_max"))) return;
  mallopt(M_ARENA_MAX, 1);
}

}  // namespace

int main(int argc, char** argv) {
  conformod::applySolverTuningDefault(true);  // on, unless CONFORMOD_SOLVER_TUNING=0
  reexecWithProcessSettings(argv);
  shareOneMallocArena();
  CLI::App app{"conformod: conformal modules of triangle-mesh surfaces with boundary"};
  app.set_version_flag("--version", std::string("conformod ") + CONFORMOD_VERSION);
  app.require_subcommand(1);
  conformod::cli::registerInfoCommand(app);
  conformod::cli::registerModuleCommand(app);
  conformod::cli::registerGenerateCommand(app);
  conformod::cli::registerRenderCommand(app);
  conformod::cli::registerCompareCommand(app);
  conformod::cli::registerIndexCommand(app);
  conformod::cli::registerViewCommand(app);
  conformod::cli::registerServeCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "conformod: usage error: " << e.what() << " (see --help)" << std::endl;
    return conformod::cli::kExitUsage;
  } catch (const conformod::Error& e) {
    std::cerr << "conformod: error: " << conformod::cli::cliMessage(e) << std::endl;
    return conformod::cli::exitCode(e.kind());
  } catch (const std::bad_alloc&) {
    std::cerr << "conformod: error: out of memory" << std::endl;
    return conformod::cli::exitCode(conformod::ErrorKind::Numerical);
  } catch (const std::exception& e) {
    std::cerr << "conformod: internal error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
