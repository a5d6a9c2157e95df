#pragma once
// `conformod render`: a picture of the surface textured with the checkerboard of its conformal map.

#include <CLI/CLI.hpp>

namespace conformod::cli {

/// Adds the `render` subcommand:
///   conformod render MESH --png OUT.png [--corners P1,P2,P3,P4|auto] [--width N] [--iso N] [--up AXIS]
void registerRenderCommand(CLI::App& app);

}  // namespace conformod::cli
