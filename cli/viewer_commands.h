#pragma once
// `conformod view` (a self-contained HTML page) and `conformod serve` (the same page, live, on 127.0.0.1).

#include <CLI/CLI.hpp>

namespace conformod::cli {

/// conformod view MESH [module options] --html OUT.html
void registerViewCommand(CLI::App& app);
/// conformod serve MESH [module options] [--port N]
void registerServeCommand(CLI::App& app);

}  // namespace conformod::cli
