// `conformod serve` against hostile clients, over real sockets: foreign Host names (DNS rebinding), API calls
// without the page's token, bodies over the limit in any transfer coding, inexact media types, repeated keys,
// and slow or many connections. Every socket has a receive timeout, so a server that hangs fails the test.

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <regex>
#include <thread>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include "support/test_support.h"

using conformod::test::runCli;
using conformod::test::scratchDir;
using Clock = std::chrono::steady_clock;

namespace {

/// A connected socket to 127.0.0.1:port whose reads give up after `timeout`.
int connectTo(int port, std::chrono::milliseconds timeout = std::chrono::milliseconds(10000)) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  timeval tv{static_cast<time_t>(timeout.count() / 1000), static_cast<suseconds_t>(timeout.count() % 1000 * 1000)};
  setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(s, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  return s;
}

bool sendAll(int s, const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(s, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

/// Everything the server sends until it closes (or the read times out).
std::string readAll(int s) {
  std::string out;
  char buffer[65536];
  for (ssize_t n; (n = ::recv(s, buffer, sizeof buffer, 0)) > 0;) out.append(buffer, static_cast<size_t>(n));
  return out;
}

struct Response {
  int status = 0;
  std::string body;
};

Response parse(const std::string& raw) {
  Response r;
  if (raw.rfind("HTTP/1.1 ", 0) == 0) r.status = std::stoi(raw.substr(9, 3));
  const auto split = raw.find("\r\n\r\n");
  if (split != std::string::npos) r.body = raw.substr(split + 4);
  return r;
}

/// One request on a fresh connection (the server answers one request per connection).
Response roundTrip(int port, const std::string& request) {
  const int s = connectTo(port);
  sendAll(s, request);
  Response r = parse(readAll(s));
  ::close(s);
  return r;
}

/// A running `conformod serve MESH --port 0`, stopped with Ctrl-C (SIGINT) at the end of the test.
class Server {
 public:
  explicit Server(const std::string& mesh) {
    int out[2];
    EXPECT_EQ(pipe(out), 0);
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      ::close(out[0]);
      std::string exe = CONFORMOD_CLI_PATH;
      std::vector<std::string> args = {exe, "serve", mesh, "--port", "0"};
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(exe.c_str(), argv.data());
      _exit(127);
    }
    ::close(out[1]);
    std::string printed;
    const std::regex listening("http://127\\.0\\.0\\.1:(\\d+)/");
    std::smatch m;
    char c;
    while (!std::regex_search(printed, m, listening) && ::read(out[0], &c, 1) == 1) printed += c;
    ::close(out[0]);
    port = m.empty() ? -1 : std::stoi(m[1]);
  }
  ~Server() {
    ::kill(pid_, SIGINT);
    int status = 0;
    waitpid(pid_, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "serve did not stop cleanly on Ctrl-C";
  }
  /// Peak resident memory of the server (VmHWM), in KiB.
  long peakKiB() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
    for (std::string line; std::getline(in, line);)
      if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
    return -1;
  }
  int port = -1;

 private:
  pid_t pid_ = -1;
};

std::string get(int port, const std::string& host) {
  return "GET / HTTP/1.1\r\nHost: " + host + "\r\n\r\n";
}

std::string post(const std::string& host, const std::string& token, const std::string& type, const std::string& body) {
  std::string r = "POST /api/module HTTP/1.1\r\nHost: " + host + "\r\nContent-Type: " + type + "\r\n";
  if (!token.empty()) r += "X-Conformod-Token: " + token + "\r\n";
  return r + "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

class Serve : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string dir = scratchDir("serve." + std::to_string(getpid()));  // ctest -j runs the tests side by side
    mesh_ = dir + "/r.obj";
    ASSERT_EQ(runCli({"generate", "rectangle", mesh_, "--width", "2", "--height", "1", "-n", "8"}).exitCode, 0);
  }
  void SetUp() override {
    server_ = std::make_unique<Server>(mesh_);
    ASSERT_GT(server_->port, 0);
    host_ = "127.0.0.1:" + std::to_string(server_->port);
    const Response page = roundTrip(server_->port, get(server_->port, host_));
    ASSERT_EQ(page.status, 200);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(page.body, m, std::regex("\"token\":\"([0-9a-f]{32})\""))) << "no token in the page";
    token_ = m[1];
  }
  void TearDown() override { server_.reset(); }
  int port() const { return server_->port; }
  Response solveFor(const std::string& body, const std::string& type = "application/json") {
    return roundTrip(port(), post(host_, token_, type, body));
  }

  static inline std::string mesh_;
  std::unique_ptr<Server> server_;
  std::string host_, token_;
};

const std::string kCorners = R"({"corners": [0, 8, 44, 36]})";

TEST_F(Serve, AnswersOnlyHostNamesOfItsOwnAddressAndPort) {
  const std::string p = std::to_string(port());
  for (const std::string& host : std::vector<std::string>{"127.0.0.1:" + p, "localhost:" + p, "LocalHost:" + p, "[::1]:" + p})
    EXPECT_EQ(roundTrip(port(), get(port(), host)).status, 200) << host;
  // A page that rebinds its own name to 127.0.0.1 sends its name: neither the page (with the mesh) nor the API.
  for (const std::string& host : std::vector<std::string>{"evil.example", "evil.example:" + p, "127.0.0.1", "localhost",
                                 "127.0.0.1:" + std::to_string(port() + 1), "localhost.:" + p, "127.0.0.2:" + p, ""}) {
    const Response r = roundTrip(port(), get(port(), host));
    EXPECT_EQ(r.status, 421) << host;
    EXPECT_EQ(r.body.find("\"mesh\""), std::string::npos) << host;
    EXPECT_EQ(roundTrip(port(), post(host, token_, "application/json", kCorners)).status, 421) << host;
  }
  EXPECT_EQ(roundTrip(port(), "GET / HTTP/1.0\r\n\r\n").status, 421);  // no Host at all
}

TEST_F(Serve, ApiRequestsMustCarryThePagesToken) {
  const Response ok = solveFor(kCorners);
  ASSERT_EQ(ok.status, 200) << ok.body;
  EXPECT_NE(ok.body.find("\"module\":0.5"), std::string::npos) << ok.body;  // the 2 x 1 rectangle: h = 1/2 exactly
  EXPECT_EQ(roundTrip(port(), post(host_, "", "application/json", kCorners)).status, 403);
  std::string wrong = token_;
  wrong[0] = wrong[0] == 'a' ? 'b' : 'a';
  const Response r = roundTrip(port(), post(host_, wrong, "application/json", kCorners));
  EXPECT_EQ(r.status, 403);
  EXPECT_NE(r.body.find("X-Conformod-Token"), std::string::npos);
}

TEST_F(Serve, OneBodyLimitForEveryTransferCoding) {
  const std::string head = "POST /api/module HTTP/1.1\r\nHost: " + host_ + "\r\nContent-Type: application/json\r\n"
                           "X-Conformod-Token: " + token_ + "\r\nTransfer-Encoding: chunked\r\n\r\n";
  auto chunk = [](const std::string& data) {
    char size[16];
    std::snprintf(size, sizeof size, "%zx\r\n", data.size());
    return size + data + "\r\n";
  };
  // A small chunked body is read like any other.
  const Response small = roundTrip(port(), head + chunk(kCorners.substr(0, 10)) + chunk(kCorners.substr(10)) + "0\r\n\r\n");
  EXPECT_EQ(small.status, 200) << small.body;
  // 5000 bytes in chunks: over the 4096-byte limit, as with Content-Length.
  std::string body = R"({"corners": [0, 8, 44, 36], "pad": ")" + std::string(5000, 'x') + "\"}";
  std::string request = head;
  for (size_t i = 0; i < body.size(); i += 1000) request += chunk(body.substr(i, 1000));
  const Response over = roundTrip(port(), request + "0\r\n\r\n");
  EXPECT_EQ(over.status, 413);
  EXPECT_NE(over.body.find("over 4096 bytes"), std::string::npos) << over.body;
  EXPECT_EQ(solveFor(body).status, 413);
  // 64 MiB offered in chunks: refused without being read; the server's peak memory barely moves.
  const long before = server_->peakKiB();
  const int s = connectTo(port());
  sendAll(s, head);
  const std::string piece = chunk(std::string(65536, ' '));
  for (int i = 0; i < 1024 && sendAll(s, piece); ++i) {
  }
  const Response huge = parse(readAll(s));
  ::close(s);
  EXPECT_EQ(huge.status, 413);
  EXPECT_LT(server_->peakKiB() - before, 16 * 1024) << "KiB of peak memory for a refused body";
  EXPECT_EQ(solveFor(kCorners).status, 200);  // still serving
}

TEST_F(Serve, ExactMediaTypeAndNoRepeatedKeys) {
  EXPECT_EQ(solveFor(kCorners, "application/json; charset=utf-8").status, 200);
  EXPECT_EQ(solveFor(kCorners, "Application/JSON").status, 200);
  for (const char* type : {"application/jsonfoo", "application/json-seq", "text/plain", "application/json; charset=latin1", ""}) {
    const Response r = solveFor(kCorners, type);
    EXPECT_EQ(r.status, 400) << type;
    EXPECT_NE(r.body.find("must be JSON"), std::string::npos) << type;
  }
  const Response twice = solveFor(R"({"corners": [0, 8, 44, 36], "corners": [8, 44, 36, 0]})");
  EXPECT_EQ(twice.status, 400);
  EXPECT_NE(twice.body.find("repeats the key \\\"corners\\\""), std::string::npos) << twice.body;
}

TEST_F(Serve, IdsBeyondSignedRangeAreReportedAsSent) {
  const Response r = solveFor(R"({"corners": [18446744073709551615, 8, 44, 36]})");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("vertex 18446744073709551615 is out of range"), std::string::npos) << r.body;
  const Response big = solveFor(R"({"corners": [9223372036854775808, 8, 44, 36]})");
  EXPECT_NE(big.body.find("vertex 9223372036854775808 is out of range"), std::string::npos) << big.body;
}

TEST_F(Serve, SlowClientsDelayNoOne) {
  // Twelve clients that send half a request line and then nothing, one byte at a time.
  std::vector<int> slow;
  for (int i = 0; i < 12; ++i) {
    slow.push_back(connectTo(port()));
    sendAll(slow.back(), "GET / HT");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto t0 = Clock::now();
  EXPECT_EQ(roundTrip(port(), get(port(), host_)).status, 200);
  EXPECT_EQ(solveFor(kCorners).status, 200);
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(2)) << "slow clients delayed the others";
  // Each slow connection is closed once its request deadline passes (2 s after it was accepted).
  for (int s : slow) {
    sendAll(s, "T");
    const Response r = parse(readAll(s));  // the server closes: EOF (or a 400/408), not our 10 s timeout
    EXPECT_NE(r.status, 200);
    ::close(s);
  }
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(5)) << "slow connections outlived their deadline";
}

TEST_F(Serve, ManyConnectionsAreRefusedNotQueued) {
  std::vector<int> idle;
  for (int i = 0; i < 40; ++i) idle.push_back(connectTo(port(), std::chrono::milliseconds(1000)));
  int busy = 0;
  for (int s : idle) {
    const Response r = parse(readAll(s));  // the over-limit ones get their 503 at once; the rest time out
    busy += r.status == 503;
  }
  EXPECT_GE(busy, 40 - 32);
  for (int s : idle) ::close(s);
  EXPECT_EQ(roundTrip(port(), get(port(), host_)).status, 200);
}

}  // namespace

// A closed genus-2 surface is served too (no planar image): the page carries the period matrix's result, its energy
// spectrum and the canonical cycles a1, a2, b1, b2 the page draws (viewer_page.cpp homologyCyclesJson).
TEST(ServePeriodMatrix, ThePageCarriesThePeriodMatrixAndItsCycles) {
  const std::string mesh = scratchDir("serve_period_matrix." + std::to_string(getpid())) + "/g2.obj";
  ASSERT_EQ(runCli({"generate", "pretzel", mesh, "--genus", "2", "--max-edge", "0.15"}).exitCode, 0);
  Server server(mesh);
  ASSERT_GT(server.port, 0);
  const Response page = roundTrip(server.port, get(server.port, "127.0.0.1:" + std::to_string(server.port)));
  ASSERT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("\"method\":\"period_matrix\""), std::string::npos);
  EXPECT_NE(page.body.find("\"energy_spectrum\":["), std::string::npos);
  for (const char* name : {"a1", "a2", "b1", "b2"})
    EXPECT_NE(page.body.find(std::string("\"name\":\"") + name + "\""), std::string::npos) << name;
}
