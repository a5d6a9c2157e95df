// `conformod serve`: the viewer page on a local HTTP server (cpp-httplib, bound to 127.0.0.1 only) that
// recomputes the module for the corners the user picks. It serves exactly two things from memory: the page
// (GET /) and the module for four corners (POST /api/module, JSON in and out); it reads no file after start.
// Its threat model (docs/security.md): other local users and web pages in the user's browser. So every
// request must name this server in its Host header (DNS rebinding gets 421), every API request must carry the
// per-run token that only the page knows, bodies of any transfer coding are bounded, and each connection has
// a deadline for sending its request, so slow or many clients cannot hold the server.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <netdb.h>
#include <poll.h>
#include <pthread.h>
#include <set>
#include <sys/random.h>
#include <sys/socket.h>
#include <thread>
#include <unistd.h>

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

using Clock = std::chrono::steady_clock;

constexpr size_t kMaxRequestBytes = 4096;
constexpr const char* kTokenHeader = "X-Conformod-Token";
/// Connections served at once; more are answered 503 at once (they never wait behind slow ones).
constexpr int kMaxConnections = 32;
/// A connection must deliver its whole request (headers and body) within this time of being accepted.
constexpr auto kRequestDeadline = std::chrono::seconds(2);
/// Bytes of an unread request body drained (for at most kLingerTime) before closing, so the client reads the
/// answer instead of a connection reset.
constexpr size_t kLingerBytes = 1 << 20;
constexpr auto kLingerTime = std::chrono::milliseconds(500);

/// A request the server cannot read (answered 400; a well-formed request the library refuses gets 422).
struct BadRequest : InvalidRequestError {
  using InvalidRequestError::InvalidRequestError;
};

std::string lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  return b == std::string::npos ? "" : s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

/// Whether a Content-Type is exactly JSON: `application/json`, optionally with `charset=utf-8`.
bool isJsonMediaType(const std::string& contentType) {
  const auto semicolon = contentType.find(';');
  if (lowercase(trimmed(contentType.substr(0, semicolon))) != "application/json") return false;
  if (semicolon == std::string::npos) return true;
  const std::string parameter = lowercase(trimmed(contentType.substr(semicolon + 1)));
  return parameter == "charset=utf-8" || parameter == "charset=\"utf-8\"";
}

/// A JSON document in which no object repeats a key. \throw BadRequest naming the repeated key.
nlohmann::json parseJsonWithoutDuplicateKeys(const std::string& text) {
  std::vector<std::set<std::string>> keysPerObject;
  std::string duplicate;
  const nlohmann::json::parser_callback_t noDuplicates = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) keysPerObject.emplace_back();
    else if (event == Event::object_end) keysPerObject.pop_back();
    else if (event == Event::key && !keysPerObject.back().insert(parsed.get<std::string>()).second && duplicate.empty())
      duplicate = parsed.get<std::string>();
    return true;
  };
  nlohmann::json body = nlohmann::json::parse(text, noDuplicates, false);
  if (body.is_discarded()) throw BadRequest("request body is not valid JSON");
  if (!duplicate.empty()) throw BadRequest("request body repeats the key \"" + duplicate.substr(0, 40) + "\"");
  return body;
}

/// The corners of a request body {"corners": [p1, p2, p3, p4]} (input ids). \throw BadRequest.
std::array<long long, 4> requestedCorners(const std::string& text, int nInputVertices) {
  const nlohmann::json body = parseJsonWithoutDuplicateKeys(text);
  if (!body.is_object() || !body.contains("corners") || !body["corners"].is_array())
    throw BadRequest("request must be an object {\"corners\": [p1, p2, p3, p4]}");
  const auto& list = body["corners"];
  if (list.size() != 4)
    throw BadRequest("expected exactly four corners, got " + std::to_string(list.size()));
  std::array<long long, 4> corners{};
  for (int k = 0; k < 4; ++k) {
    const std::string name = "corner p" + std::to_string(k + 1);
    if (list[k].is_number_unsigned() && list[k].get<unsigned long long>() >= static_cast<unsigned long long>(nInputVertices))
      throw BadRequest(name + " = vertex " + std::to_string(list[k].get<unsigned long long>()) +
                       " is out of range (the mesh has " + std::to_string(nInputVertices) + " vertices)");
    if (!list[k].is_number_integer()) throw BadRequest(name + " is not an integer vertex id");
    corners[k] = list[k].get<long long>();
    if (corners[k] < 0 || corners[k] >= nInputVertices)
      throw BadRequest(name + " = vertex " + std::to_string(corners[k]) + " is out of range (the mesh has " +
                       std::to_string(nInputVertices) + " vertices)");
  }
  return corners;
}

void reply(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

/// 128 random bits as hex: the token the page sends with every API request.
std::string randomToken() {
  unsigned char bytes[16];
  if (getrandom(bytes, sizeof bytes, 0) != static_cast<ssize_t>(sizeof bytes))
    throw NumericalError("serve: no random bytes for the request token");
  static const char* digits = "0123456789abcdef";
  std::string token;
  for (unsigned char b : bytes) token += {digits[b >> 4], digits[b & 15]};
  return token;
}

/// Compares in time independent of where the strings differ.
bool sameToken(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

/// Whether a Host header names this server: 127.0.0.1, localhost or [::1] with its port (which HTTP omits
/// for port 80). Any other name is a page that rebound its own name to 127.0.0.1.
bool namesThisServer(const std::string& host, int port) {
  const std::string value = lowercase(host);
  for (const char* name : {"127.0.0.1", "localhost", "[::1]"}) {
    if (value == std::string(name) + ":" + std::to_string(port)) return true;
    if (port == 80 && value == name) return true;
  }
  return false;
}

/// One connection's socket as an httplib Stream: every read waits at most until the connection's deadline.
class DeadlineStream : public httplib::Stream {
 public:
  DeadlineStream(int sock, Clock::time_point deadline) : sock_(sock), deadline_(deadline) {}
  bool is_readable() const override { return wait(POLLIN, deadline_); }
  bool is_writable() const override { return wait(POLLOUT, Clock::now() + std::chrono::seconds(5)); }
  ssize_t read(char* ptr, size_t size) override {
    if (!is_readable()) return -1;
    ssize_t n;
    do n = ::recv(sock_, ptr, size, 0); while (n < 0 && errno == EINTR);
    return n;
  }
  ssize_t write(const char* ptr, size_t size) override {
    if (!is_writable()) return -1;
    ssize_t n;
    do n = ::send(sock_, ptr, size, MSG_NOSIGNAL); while (n < 0 && errno == EINTR);
    return n;
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override { address(&getpeername, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { address(&getsockname, ip, port); }
  socket_t socket() const override { return sock_; }

 private:
  bool wait(short events, Clock::time_point until) const {
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
      if (left <= 0) return false;
      pollfd p{sock_, events, 0};
      const int r = ::poll(&p, 1, static_cast<int>(left));
      if (r < 0 && errno == EINTR) continue;
      return r > 0;
    }
  }
  void address(int (*query)(int, sockaddr*, socklen_t*), std::string& ip, int& port) const {
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    ip.clear();
    port = -1;
    if (query(sock_, reinterpret_cast<sockaddr*>(&a), &len) != 0) return;
    char host[NI_MAXHOST];
    char service[NI_MAXSERV];
    if (getnameinfo(reinterpret_cast<sockaddr*>(&a), len, host, sizeof host, service, sizeof service,
                    NI_NUMERICHOST | NI_NUMERICSERV) != 0) return;
    ip = host;
    port = std::atoi(service);
  }
  int sock_;
  Clock::time_point deadline_;
};

/// httplib's server with one request per connection read under a deadline, at most kMaxConnections at once,
/// and a lingering close.
class BoundedServer : public httplib::Server {
 public:
  BoundedServer() {
    new_task_queue = [] { return new httplib::ThreadPool(kMaxConnections + 8); };
  }
  /// After binding: room for a burst of connections in the accept queue (httplib's backlog of 5 drops the SYN
  /// of the 7th connection of a burst, which the client then resends only a second later).
  void widenAcceptQueue() { ::listen(svr_sock_, 4 * kMaxConnections); }

 private:
  bool process_and_close_socket(socket_t sock) override {
    const auto deadline = Clock::now() + kRequestDeadline;
    bool ok = false;
    if (active_.fetch_add(1) < kMaxConnections) {
      DeadlineStream stream(sock, deadline);
      bool closed = false;
      ok = process_request(stream, /*close_connection=*/true, closed, nullptr);
    } else {
      static const std::string busy = "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\n"
                                      "Connection: close\r\nContent-Length: 52\r\n\r\n"
                                      "{\"error\":\"too many connections: the server is busy\"}";
      ::send(sock, busy.data(), busy.size(), MSG_NOSIGNAL);
    }
    active_.fetch_sub(1);
    closeLingering(sock);
    return ok;
  }

  /// Sends FIN, then reads (and drops) what the client still sends, briefly, so it is not reset before reading.
  static void closeLingering(int sock) {
    ::shutdown(sock, SHUT_WR);
    const auto until = Clock::now() + kLingerTime;
    DeadlineStream stream(sock, until);
    char buffer[4096];
    size_t drained = 0;
    while (drained < kLingerBytes) {
      const ssize_t n = stream.read(buffer, sizeof buffer);
      if (n <= 0) break;
      drained += static_cast<size_t>(n);
    }
    ::close(sock);
  }

  std::atomic<int> active_{0};
};

/// Answers requests that must not reach a handler: a foreign Host (421), an API call without the token (403),
/// of another media type (400) or announcing a body over the limit (413).
httplib::Server::HandlerResponse screen(const httplib::Request& req, httplib::Response& res, int port,
                                        const std::string& token) {
  using R = httplib::Server::HandlerResponse;
  if (!namesThisServer(req.get_header_value("Host"), port)) {
    reply(res, 421, {{"error", "misdirected request: Host must be 127.0.0.1:" + std::to_string(port) + " or localhost:" +
                                   std::to_string(port)}});
    return R::Handled;
  }
  if (req.path != "/api/module") return R::Unhandled;
  if (!sameToken(req.get_header_value(kTokenHeader), token)) {
    reply(res, 403, {{"error", std::string("forbidden: API requests must carry the page's ") + kTokenHeader + " header"}});
    return R::Handled;
  }
  if (!isJsonMediaType(req.get_header_value("Content-Type"))) {
    reply(res, 400, {{"error", "request body must be JSON (Content-Type: application/json)"}});
    return R::Handled;
  }
  if (req.has_header("Content-Length") && std::strtoull(req.get_header_value("Content-Length").c_str(), nullptr, 10) > kMaxRequestBytes) {
    reply(res, 413, {{"error", "request body over " + std::to_string(kMaxRequestBytes) + " bytes"}});
    return R::Handled;
  }
  return R::Unhandled;
}

/// The request body, of any transfer coding, up to kMaxRequestBytes. \throw BadRequest; false if over the limit.
bool readBody(const httplib::ContentReader& reader, std::string& body) {
  bool over = false;
  const bool ok = reader([&](const char* data, size_t n) {
    if (body.size() + n > kMaxRequestBytes) return !(over = true);
    body.append(data, n);
    return true;
  });
  if (over) return false;
  if (!ok) throw BadRequest("the request body could not be read");
  return true;
}

void run(const ServeArgs& args, const ModuleRequestOptions& options) {
  const ModuleRequest baseRequest = options.request();
  const LoadedMesh m = loadMesh(args.path);
  const ModuleReport report = computeModule(m.mesh, *m.conn, m.topology, baseRequest);
  const std::string token = randomToken();
  const std::string page = viewerPage({{"title", std::filesystem::path(args.path).filename().string()},
                                       {"live", true},
                                       {"token", token},
                                       {"mesh", viewerMeshJson(m, args.displayTriangles)},
                                       {"result", viewerResultJson(m, report, options.warnings(baseRequest, m, report))}});
  std::mutex solveMutex;  // one recomputation at a time (each uses the whole core budget of a solve)

  BoundedServer server;
  server.set_payload_max_length(kMaxRequestBytes);
  int port = -1;
  server.set_pre_routing_handler([&](const httplib::Request& req, httplib::Response& res) { return screen(req, res, port, token); });
  server.Get("/", [&page](const httplib::Request&, httplib::Response& res) { res.set_content(page, "text/html; charset=utf-8"); });
  server.Post("/api/module", [&](const httplib::Request&, httplib::Response& res, const httplib::ContentReader& reader) {
    try {
      std::string body;
      if (!readBody(reader, body)) {
        reply(res, 413, {{"error", "request body over " + std::to_string(kMaxRequestBytes) + " bytes"}});
        return;
      }
      ModuleRequest request = baseRequest;
      request.corners = requestedCorners(body, m.mesh.nInputVertices);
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
  port = args.port == 0 ? server.bind_to_any_port("127.0.0.1") : (server.bind_to_port("127.0.0.1", args.port) ? args.port : -1);
  if (port < 0) throw InvalidRequestError("cannot listen on 127.0.0.1:" + std::to_string(args.port) + " (port in use?)");
  server.widenAcceptQueue();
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
