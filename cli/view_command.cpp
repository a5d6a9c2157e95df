#include <filesystem>
#include <fstream>
#include <iostream>

#include "module_options.h"
#include "staged_outputs.h"
#include "viewer_commands.h"
#include "viewer_page.h"
#include "conformod/errors.h"

namespace conformod::cli {
namespace {

struct ViewArgs {
  std::string path;
  int displayTriangles = kMaxDisplayTriangles;
  std::string htmlPath;
};

void run(const ViewArgs& args, const ModuleRequestOptions& options) {
  requireViewer("view");
  const ModuleRequest request = options.request();
  StagedOutputs outputs;
  const std::string htmlFile = outputs.stage(args.htmlPath);
  const LoadedMesh m = loadMesh(args.path);
  const ModuleReport report = computeModule(m.mesh, *m.conn, m.topology, request);
  const nlohmann::json data = {{"title", std::filesystem::path(args.path).filename().string()},
                               {"live", false},
                               {"mesh", viewerMeshJson(m, args.displayTriangles)},
                               {"result", viewerResultJson(m, report, options.warnings(request, m, report))}};
  outputs.writeThenCommit([&] {
    std::ofstream out(htmlFile, std::ios::binary);
    out << viewerPage(data);
    if (!out.flush()) throw InvalidInputError(args.htmlPath + ": cannot write the page (disk full?)");
  });
}

}  // namespace

void registerViewCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("view", viewerHelp("Write an interactive, self-contained HTML page of the surface and its map "
                                         "(works offline from file://; click boundary vertices to pick corners)"));
  auto args = std::make_shared<ViewArgs>();
  cmd->add_option("MESH", args->path, "mesh file (.obj, .off, .ply, .stl)")->required();
  const ModuleRequestOptions options = addModuleRequestOptions(*cmd);
  addDisplayTrianglesOption(*cmd, args->displayTriangles);
  cmd->add_option("--html", args->htmlPath, "the page to write")->required();
  cmd->callback([args, options] { run(*args, options); });
}

}  // namespace conformod::cli
