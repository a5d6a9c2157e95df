// The CLI among special files and failing disks (docs/security.md): outputs replace regular files only, inputs
// that are not regular files are refused by every command that opens them (never read: a FIFO or /dev/zero
// would hang the hash), a full disk is reported with the destination's name and the count of committed files,
// SIGTERM stops `index add` at once, and an index in a folder nobody may write to is read without writing.
// Children run under a CPU-time limit, so a regression that spins fails here instead of hanging the suite.

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include <fcntl.h>

#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include "support/test_support.h"

using conformod::test::CliResult;
using conformod::test::runCli;
using conformod::test::runCliWithoutPermissionOverride;
using nlohmann::json;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

/// Sets a resource limit of this process (so of the CLI children it starts) for its lifetime.
class ScopedLimit {
 public:
  ScopedLimit(int resource, rlim_t soft) : resource_(resource) {
    getrlimit(resource_, &saved_);
    rlimit limit = saved_;
    limit.rlim_cur = soft;
    EXPECT_EQ(setrlimit(resource_, &limit), 0);
  }
  ~ScopedLimit() { setrlimit(resource_, &saved_); }

 private:
  int resource_;
  rlimit saved_{};
};

/// The CLI with at most 20 CPU seconds (a child that spins on /dev/zero is killed by SIGXCPU: exit 128 + 24).
CliResult runBounded(const std::vector<std::string>& args) {
  rusage self{};
  getrusage(RUSAGE_SELF, &self);
  const ScopedLimit cpu(RLIMIT_CPU, static_cast<rlim_t>(self.ru_utime.tv_sec + self.ru_stime.tv_sec) + 20);
  return runCli(args);
}

/// A FIFO, a Unix socket, and symbolic links to a FIFO and to /dev/zero, in `dir`.
std::vector<std::string> specialFiles(const std::string& dir, const std::string& ext) {
  const std::string fifo = dir + "/fifo" + ext, sock = dir + "/socket" + ext, link = dir + "/link" + ext,
                    zero = dir + "/zero" + ext;
  EXPECT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", sock.c_str());
  EXPECT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << sock;
  ::close(s);  // the socket file stays
  fs::create_symlink(fifo, link);
  fs::create_symlink("/dev/zero", zero);
  return {fifo, sock, link, zero};
}

mode_t typeOf(const std::string& path) {
  struct stat st {};
  lstat(path.c_str(), &st);
  return st.st_mode & S_IFMT;
}

std::vector<std::string> namesIn(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

void expectOneLineNaming(const CliResult& r, int exitCode, const std::string& name, const std::string& what) {
  EXPECT_EQ(r.exitCode, exitCode) << r.err;
  EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_LE(r.err.size(), 200u + 1) << r.err;
}

class HostileFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    // A short folder: a Unix socket's path must fit in sockaddr_un (108 bytes).
    char pattern[] = "/tmp/conformod-hostile-XXXXXX";
    ASSERT_NE(mkdtemp(pattern), nullptr);
    dir_ = pattern;
    mesh_ = dir_ + "/r.obj";
    ASSERT_EQ(runCli({"generate", "rectangle", mesh_, "--width", "2", "--height", "1", "-n", "8"}).exitCode, 0);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_ + "/readonly", fs::perms::owner_all, ec);
    fs::remove_all(dir_, ec);
  }
  std::string dir_, mesh_;
};

TEST_F(HostileFiles, OutputsNeverReplaceSpecialFiles) {
  const std::string out = dir_ + "/out";
  fs::create_directory(out);
  for (const std::string& special : specialFiles(out, ".obj")) {
    const mode_t before = typeOf(special);
    const std::string name = fs::path(special).filename().string();
    // Refused before the work: --map names a good file, and it is not written either.
    expectOneLineNaming(runBounded({"module", mesh_, "--corners", "auto", "--map", out + "/map.obj", "--uv", special}), 3,
                        name, "is not a regular file");
    expectOneLineNaming(runBounded({"generate", "rectangle", special, "-n", "2"}), 3, name, "is not a regular file");
    EXPECT_EQ(typeOf(special), before) << special;
  }
  for (const std::string& special : specialFiles(out, ".png")) {
    expectOneLineNaming(runBounded({"render", mesh_, "--png", special}), 3, fs::path(special).filename().string(),
                        "is not a regular file");
    expectOneLineNaming(runBounded({"module", mesh_, "--corners", "auto", "--png", special}), 3,
                        fs::path(special).filename().string(), "is not a regular file");
  }
  EXPECT_EQ(namesIn(out), (std::vector<std::string>{"fifo.obj", "fifo.png", "link.obj", "link.png", "socket.obj",
                                                     "socket.png", "zero.obj", "zero.png"}));
  EXPECT_EQ(typeOf("/dev/zero"), S_IFCHR);
  // A link to a regular file (or to nothing yet): the file it names is written and the link stays.
  fs::create_symlink(dir_ + "/target.obj", out + "/to-target.obj");
  ASSERT_EQ(runBounded({"module", mesh_, "--corners", "auto", "--map", out + "/to-target.obj"}).exitCode, 0);
  EXPECT_EQ(typeOf(out + "/to-target.obj"), S_IFLNK);
  EXPECT_EQ(typeOf(dir_ + "/target.obj"), S_IFREG);
}

TEST_F(HostileFiles, InputsThatAreNotRegularFilesAreRefusedByEveryCommand) {
  const std::string db = dir_ + "/i.sqlite";
  ASSERT_EQ(runCli({"index", "add", db, mesh_}).exitCode, 0);
  for (const std::string& special : specialFiles(dir_, ".obj")) {
    const std::string name = fs::path(special).filename().string();
    for (const std::vector<std::string>& command :
         {std::vector<std::string>{"info", special}, {"module", special}, {"compare", special, mesh_},
          {"compare", mesh_, special}, {"index", "query", db, special}, {"index", "classify", db, special}}) {
      std::string line;
      for (const auto& a : command) line += a + " ";
      SCOPED_TRACE(line);
      expectOneLineNaming(runBounded(command), 3, name, "not a regular file");
    }
    // index add records the refusal as an error row, like any unreadable file, and goes on.
    const CliResult add = runBounded({"index", "add", db, special, "--json"});
    EXPECT_EQ(add.exitCode, 0) << add.err;
    EXPECT_EQ(json::parse(add.out)["failed"], 1) << add.out;
    EXPECT_NE(add.err.find("not a regular file"), std::string::npos) << add.err;
  }
}

/// Keeps files under `bytes` for its lifetime (writes beyond fail with EFBIG, as on a full disk).
struct SmallDisk {
  explicit SmallDisk(rlim_t bytes) : previous(std::signal(SIGXFSZ, SIG_IGN)), limit(RLIMIT_FSIZE, bytes) {}
  ~SmallDisk() { std::signal(SIGXFSZ, previous); }
  void (*previous)(int);
  ScopedLimit limit;
};

TEST_F(HostileFiles, AFullDiskIsReportedWithTheDestinationsName) {
  const std::string big = dir_ + "/big.obj";
  ASSERT_EQ(runCli({"generate", "rectangle", big, "--width", "2", "--height", "1", "-n", "40"}).exitCode, 0);
  CliResult r;
  {
    const SmallDisk disk(16 << 10);
    r = runBounded({"module", big, "--corners", "auto", "--map", dir_ + "/map.obj"});
  }
  expectOneLineNaming(r, 3, dir_ + "/map.obj", "write failed");
  EXPECT_EQ(r.err.find(".conformod-staging"), std::string::npos) << r.err;
  EXPECT_EQ(namesIn(dir_), (std::vector<std::string>{"big.obj", "r.obj"}));  // nothing half-written, no staging
}

TEST_F(HostileFiles, IndexAddOnAFullDiskSaysHowManyFilesItCommitted) {
  std::vector<std::string> args = {"index", "add", dir_ + "/i.sqlite"};
  for (int k = 0; k < 60; ++k) {
    args.push_back(dir_ + "/r" + std::to_string(k) + ".obj");
    ASSERT_EQ(runCli({"generate", "rectangle", args.back(), "--width", std::to_string(1 + 0.01 * k), "-n", "4"}).exitCode, 0);
  }
  CliResult r;
  {
    const SmallDisk disk(64 << 10);
    r = runBounded(args);
  }
  EXPECT_NE(r.exitCode, 0);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.err, m, std::regex(R"(\((\d+) of 60 files committed before\))"))) << r.err;
  const int committed = std::stoi(m[1]);
  EXPECT_GT(committed, 0) << r.err;
  EXPECT_LT(committed, 60) << r.err;
  // The count is what the index holds.
  const CliResult list = runCli({"index", "list", dir_ + "/i.sqlite", "--json"});
  ASSERT_EQ(list.exitCode, 0) << list.err;
  EXPECT_EQ(static_cast<int>(json::parse(list.out)["entries"].size()), committed) << list.out;
}

TEST_F(HostileFiles, SigtermStopsIndexAddAtOnceKeepingCommittedRows) {
  const std::string db = dir_ + "/i.sqlite", slow = dir_ + "/slow.obj";
  ASSERT_EQ(runCli({"index", "add", db, mesh_}).exitCode, 0);
  ASSERT_EQ(runCli({"generate", "circle-domain", slow, "--holes", "0.4,0,0.2,-0.4,0,0.2,0,0.5,0.15", "--max-edge",
                    "0.008"}).exitCode, 0);
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, STDOUT_FILENO);
    const std::string err = dir_ + "/err.txt";
    const int e = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(e, STDERR_FILENO);
    std::string exe = CONFORMOD_CLI_PATH;
    std::vector<std::string> args = {exe, "index", "add", db, slow};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the slow file is in flight
  const auto t0 = Clock::now();
  ::kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_LT(seconds, 2.0) << "SIGTERM did not stop index add promptly";
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  std::ifstream in(dir_ + "/err.txt");
  const std::string err((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(err.find("0 of 1 files indexed and committed"), std::string::npos) << err;
  const CliResult list = runCli({"index", "list", db, "--json"});
  ASSERT_EQ(list.exitCode, 0) << list.err;
  const json entries = json::parse(list.out)["entries"];
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(fs::path(entries[0]["path"].get<std::string>()).filename(), "r.obj");
}

TEST_F(HostileFiles, ReadingStopsAtTheFirstFatalErrorWithoutMappingTheRest) {
  // 1 GiB whose first line is already wrong (sparse: no disk used). Reading it whole would make the child's
  // resident set a gigabyte (the mapped pages count); stopping at line 1 leaves the CLI's own ~30 MB.
  const std::string bad = dir_ + "/bad.obj";
  {
    std::ofstream out(bad);
    out << "v 1 2 x\n";
  }
  fs::resize_file(bad, std::uintmax_t{1} << 30);
  const CliResult r = runBounded({"info", bad});
  expectOneLineNaming(r, 3, "bad.obj", "line 1");
  rusage children{};
  getrusage(RUSAGE_CHILDREN, &children);
  EXPECT_LT(children.ru_maxrss, 256 << 10) << "KiB resident: the file was read past its first line";
  fs::remove(bad);
}

TEST_F(HostileFiles, AReadOnlyIndexIsReadWithoutWriting) {
  const std::string db = dir_ + "/i.sqlite", other = dir_ + "/wide.obj";
  ASSERT_EQ(runCli({"generate", "rectangle", other, "--width", "3", "--height", "1", "-n", "6"}).exitCode, 0);
  ASSERT_EQ(runCli({"index", "add", db, mesh_, other, "--label", "rectangle"}).exitCode, 0);
  const std::string ro = dir_ + "/readonly";
  fs::create_directory(ro);
  fs::copy_file(db, ro + "/i.sqlite");
  fs::permissions(ro + "/i.sqlite", fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec);
  const auto bytesBefore = fs::file_size(ro + "/i.sqlite");
  const auto timeBefore = fs::last_write_time(ro + "/i.sqlite");
  for (const std::vector<std::string>& command :
       {std::vector<std::string>{"index", "list", "DB", "--json"}, {"index", "stats", "DB", "--json"},
        {"index", "query", "DB", mesh_, "--json"}, {"index", "classify", "DB", mesh_, "--json"},
        {"index", "matrix", "DB", "--csv", "-"}}) {
    std::vector<std::string> onCopy = command, onOriginal = command;
    std::replace(onCopy.begin(), onCopy.end(), std::string("DB"), ro + "/i.sqlite");
    std::replace(onOriginal.begin(), onOriginal.end(), std::string("DB"), db);
    const CliResult copy = runCliWithoutPermissionOverride(onCopy);
    ASSERT_NE(copy.exitCode, 126) << "could not drop CAP_DAC_OVERRIDE for the child";
    EXPECT_EQ(copy.exitCode, 0) << command[1] << ": " << copy.err;
    const CliResult original = runCli(onOriginal);
    ASSERT_EQ(original.exitCode, 0) << original.err;
    if (command[1] == "matrix") {
      EXPECT_EQ(copy.out, original.out);
      continue;
    }
    // Same answers as on the writable original (timings aside: compare the entries, ids and neighbours).
    const json a = json::parse(copy.out), b = json::parse(original.out);
    if (a.contains("entries")) EXPECT_EQ(a["entries"].size(), b["entries"].size());
    if (a.contains("ids")) EXPECT_EQ(a["ids"], b["ids"]);
    if (a.contains("neighbours")) EXPECT_EQ(a["neighbours"].size(), b["neighbours"].size());
  }
  EXPECT_EQ(namesIn(ro), std::vector<std::string>{"i.sqlite"});  // no -wal, -shm or journal made
  EXPECT_EQ(fs::file_size(ro + "/i.sqlite"), bytesBefore);
  EXPECT_EQ(fs::last_write_time(ro + "/i.sqlite"), timeBefore);
}

}  // namespace
