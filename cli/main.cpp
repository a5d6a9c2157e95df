// conformod command-line tool: a thin layer over the library. Every failure ends with one line on stderr
// and a documented exit code: 2 usage, 3 unreadable/invalid file, 4 unsupported topology or invalid
// request, 5 numerical failure (1: unexpected internal error).

#include <CLI/CLI.hpp>
#include <iostream>
#include <new>

#include "cli_common.h"
#include "render_command.h"
#include "shape_commands.h"
#include "conformod/errors.h"

int main(int argc, char** argv) {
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
