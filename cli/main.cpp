// conformod command-line tool: a thin layer over the library. Every failure ends with one line on stderr
// and a documented exit code: 2 usage, 3 unreadable/invalid file, 4 unsupported topology or invalid
// request, 5 numerical failure (1: unexpected internal error).

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <new>
#include <string>
#include <unistd.h>

#include "cli_common.h"
#include "render_command.h"
#include "shape_commands.h"
#include "conformod/errors.h"

namespace {

/// First touches of fresh memory are the largest single cost of a run on small VMs: ~13 µs per 4 KiB page
/// fault, ~40K faults for a 200K-vertex mesh (a third of the run). glibc's malloc backs its heap with
/// transparent huge pages (one fault per 2 MiB) only if the glibc.malloc.hugetlb tunable is set when the
/// process starts, so the CLI re-executes itself once with it added to GLIBC_TUNABLES, when the kernel's THP
/// mode is "madvise" (Debian's default; "always" needs nothing, "never" would gain nothing). Set
/// CONFORMOD_HUGE_PAGES=0 to skip this; if the exec fails the run simply continues. The library itself never
/// does this: it is a policy of this executable. Measured in bench/ (module_process vs. *_small_pages).
void reexecWithHugePageHeap(char** argv) {
#if !defined(__SANITIZE_ADDRESS__)
  const char* opt = std::getenv("CONFORMOD_HUGE_PAGES");
  if (opt && std::strcmp(opt, "0") == 0) return;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables && std::strstr(tunables, "glibc.malloc.hugetlb")) return;  // the user's choice, or already done
  std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  if (!std::getline(mode, line) || line.find("[madvise]") == std::string::npos) return;
  const std::string previous = tunables ? tunables : "";
  const std::string value = (tunables ? previous + ":" : std::string()) + "glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  if (tunables) setenv("GLIBC_TUNABLES", previous.c_str(), 1);  // exec failed: carry on as we were
  else unsetenv("GLIBC_TUNABLES");
#else
  (void)argv;  // AddressSanitizer has its own allocator
#endif
}

}  // namespace

int main(int argc, char** argv) {
  reexecWithHugePageHeap(argv);
  CLI::App app{"conformod: conformal modules of triangle-mesh surfaces with boundary"};
  app.set_version_flag("--version", std::string("conformod ") + CONFORMOD_VERSION);
  app.require_subcommand(1);
  conformod::cli::registerInfoCommand(app);
  conformod::cli::registerModuleCommand(app);
  conformod::cli::registerGenerateCommand(app);
  conformod::cli::registerRenderCommand(app);
  conformod::cli::registerCompareCommand(app);
  conformod::cli::registerIndexCommand(app);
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
    return conformod::exitCode(conformod::ErrorKind::Usage);
  } catch (const conformod::Error& e) {
    std::cerr << "conformod: error: " << e.what() << std::endl;
    return conformod::exitCode(e.kind());
  } catch (const std::bad_alloc&) {
    std::cerr << "conformod: error: out of memory" << std::endl;
    return conformod::exitCode(conformod::ErrorKind::Numerical);
  } catch (const std::exception& e) {
    std::cerr << "conformod: internal error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
