// `conformod serve`: the viewer page on a local HTTP server (cpp-httplib, bound to 127.0.0.1 only) that
// recomputes the module for the corners the user picks. It serves exactly two things from memory: the page
// (GET /) and the module for four corners (POST /api/module, JSON in and out); it reads no file after start.

#include <csignal>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <pthread.h>
#include <thread>

#include "module_options.h"
#include "viewer_commands.h"
#include "viewer_page.h"
#include "conformod/errors.h"

#if CONFORMOD_VIEWER
#include <httplib.h>
#endif

namespace conformod::cli {
namespace {

struct ServeArgs {
  std::string path;
  int displayTriangles = kMaxDisplayTriangles;
  int port = 8765;
};

#if CONFORMOD_VIEWER

constexpr size_t kMaxRequestBytes = 4096;

/// A request the server cannot read (answered 400; a well-formed request the library refuses gets 422).
struct BadRequest : InvalidRequestError {
  using InvalidRequestError::InvalidRequestError;
};

/// The corners of a request body {"corners": [p1, p2, p3, p4]} (input ids). \throw BadRequest.
std::array<long long, 4> requestedCorners(const httplib::Request& req, int nInputVertices) {
  if (req.get_header_value("Content-Type").rfind("application/json", 0) != 0)
    throw BadRequest("request body must be JSON (Content-Type: application/json)");
  const nlohmann::json body = nlohmann::json::parse(req.body, nullptr, false);
  if (body.is_discarded()) throw BadRequest("request body is not valid JSON");
  if (!body.is_object() || !body.contains("corners") || !body["corners"].is_array())
    throw BadRequest("request must be an object {\"corners\": [p1, p2, p3, p4]}");
  const auto& list = body["corners"];
  if (list.size() != 4)
    throw BadRequest("expected exactly four corners, got " + std::to_string(list.size()));
  std::array<long long, 4> corners{};
  for (int k = 0; k < 4; ++k) {
    if (!list[k].is_number_integer())
      throw BadRequest("corner p" + std::to_string(k + 1) + " is not an integer vertex id");
    corners[k] = list[k].get<long long>();
    if (corners[k] < 0 || corners[k] >= nInputVertices)
      throw BadRequest("corner p" + std::to_string(k + 1) + " = vertex " + std::to_string(corners[k]) +
                                " is out of range (the mesh has " + std::to_string(nInputVertices) + " vertices)");
  }
  return corners;
}

void reply(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

void run(const ServeArgs& args, const ModuleRequestOptions& options) {
  const ModuleRequest baseRequest = options.request();
  const LoadedMesh m = loadMesh(args.path);
  const ModuleReport report = computeModule(m.mesh, *m.conn, m.topology, baseRequest);
  const std::string page = viewerPage({{"title", std::filesystem::path(args.path).filename().string()},
                                       {"live", true},
                                       {"mesh", viewerMeshJson(m, args.displayTriangles)},
                                       {"result", viewerResultJson(m, report, options.warnings(baseRequest, m, report))}});
  std::mutex solveMutex;  // one recomputation at a time (each uses the whole core budget of a solve)

  httplib::Server server;
  server.set_payload_max_length(kMaxRequestBytes);
  server.Get("/", [&page](const httplib::Request&, httplib::Response& res) { res.set_content(page, "text/html; charset=utf-8"); });
  server.Post("/api/module", [&](const httplib::Request& req, httplib::Response& res) {
    try {
      ModuleRequest request = baseRequest;
      request.corners = requestedCorners(req, m.mesh.nInputVertices);
      std::lock_guard lock(solveMutex);
      const ModuleReport r = computeModule(m.mesh, *m.conn, m.topology, request);
      reply(res, 200, viewerResultJson(m, r, options.warnings(request, m, r)));
    } catch (const BadRequest& e) {
      reply(res, 400, {{"error", e.what()}});
    } catch (const Error& e) {
      reply(res, e.kind() == ErrorKind::Numerical ? 500 : 422, {{"error", e.what()}});
    } catch (const std::exception& e) {
      reply(res, 500, {{"error", std::string("internal error: ") + e.what()}});
    }
  });
  server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    reply(res, res.status, {{"error", res.status == 413 ? "request body over " + std::to_string(kMaxRequestBytes) + " bytes"
                                      : res.status == 404 ? "not found: the server answers GET / and POST /api/module"
                                                          : "bad request: the server answers GET / and POST /api/module"}});
  });
  // httplib's default also sets SO_REUSEPORT, which would let a second server share the port unnoticed.
  server.set_socket_options([](socket_t sock) {
    const int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });

  // Ctrl-C / SIGTERM: every thread blocks them, one waits for them and stops the server (no signal handler).
  sigset_t stopSignals;
  sigemptyset(&stopSignals);
  sigaddset(&stopSignals, SIGINT);
  sigaddset(&stopSignals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stopSignals, nullptr);
  const int port = args.port == 0 ? server.bind_to_any_port("127.0.0.1") : (server.bind_to_port("127.0.0.1", args.port) ? args.port : -1);
  if (port < 0) throw InvalidRequestError("cannot listen on 127.0.0.1:" + std::to_string(args.port) + " (port in use?)");
  std::thread waiter([&server, stopSignals] {
    int signal = 0;
    sigwait(&stopSignals, &signal);
    server.stop();
  });
  std::cout << "serving " << args.path << " on http://127.0.0.1:" << port << "/ (Ctrl-C stops)" << std::endl;
  const bool ok = server.listen_after_bind();
  if (!ok && waiter.joinable()) pthread_kill(waiter.native_handle(), SIGTERM);
  waiter.join();
  std::cout << "stopped" << std::endl;
}

#else

void run(const ServeArgs&, const ModuleRequestOptions&) { requireViewer("serve"); }

#endif

}  // namespace

void registerServeCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("serve", viewerHelp("Serve the interactive page on http://127.0.0.1:PORT/ and recompute the "
                                          "module for the corners picked in it (Ctrl-C stops)"));
  auto args = std::make_shared<ServeArgs>();
  cmd->add_option("MESH", args->path, "mesh file (.obj, .off, .ply, .stl)")->required();
  const ModuleRequestOptions options = addModuleRequestOptions(*cmd);
  addDisplayTrianglesOption(*cmd, args->displayTriangles);
  cmd->add_option("--port", args->port, "TCP port on 127.0.0.1 (0: any free port, printed at start)")
      ->check(CLI::Range(0, 65535));
  cmd->callback([args, options] { run(*args, options); });
}

}  // namespace conformod::cli
