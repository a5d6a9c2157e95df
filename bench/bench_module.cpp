// Whole-process benchmark of `conformod module MESH --corners auto --json` on real scans, midpoint-subdivided
// (1-to-4, the same piecewise-linear surface) once and twice. The reported time is the wall time of the whole
// process (exec, file read, cleaning, solves, JSON, exit); counters carry the CLI's own timings_s phases and
// solver stats from its JSON. Subdivided meshes are written once into --work-dir (never into the repository).
//
//   bench_module [--work-dir=DIR] [--levels=1,2] [--cli=PATH] [google benchmark flags]
// DIR defaults to bench/meshes beside the CLI in the build folder; --cli times another conformod binary
// (e.g. an older build, for before/after tables). The module_process_thp runs (first level only) give the child
// GLIBC_TUNABLES=glibc.malloc.hugetlb=1: what process-wide transparent huge pages would save, because first
// touches of 4 KiB pages are expensive on small VMs. Only that child's environment is changed.

#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "conformod/mesh/generators.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/triangle_mesh.h"

extern char** environ;

namespace {

/// Fastest repetition: on a shared machine noise only adds time, so next to the median this is the best
/// estimate of the uncontended cost.
double minimum(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); }

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Scan {
  const char* name;  ///< benchmark name
  const char* file;  ///< in CONFORMOD_MESH_DIR
};
const Scan kScans[] = {{"face_bff", "disk_face_bff.obj"},
                       {"sophie_mouth", "annulus_face_sophie_mouth_choi.obj"},
                       {"brain_cortex", "disk_brain_cortex_choi.obj"}};

fs::path workDir = fs::path(CONFORMOD_CLI_PATH).parent_path() / "bench" / "meshes";
std::string cliPath = CONFORMOD_CLI_PATH;

/// The scan subdivided `levels` times, written once (atomically) into workDir.
fs::path subdividedMesh(const Scan& scan, int levels) {
  const fs::path out = workDir / (fs::path(scan.file).stem().string() + "_sub" + std::to_string(levels) + ".obj");
  if (fs::exists(out)) return out;
  const conformod::TriangleMesh m = conformod::loadTriangleMesh(std::string(CONFORMOD_MESH_DIR) + "/" + scan.file);
  Eigen::MatrixX3d V = m.V;
  Eigen::MatrixX3i F = m.F;
  for (int i = 0; i < levels; ++i) conformod::subdivideMidpoint(V, F);
  fs::create_directories(workDir);
  conformod::writeObj(out.string(), V, F);
  return out;
}

struct ProcessResult {
  int status = -1;
  std::string out;
  double wallSeconds = 0;
};

/// This process's environment, plus glibc's malloc huge-page tunable if `hugePages`.
std::vector<std::string> childEnvironment(bool hugePages) {
  std::vector<std::string> env;
  std::string tunables = "glibc.malloc.hugetlb=1";
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    if (hugePages && entry.rfind("GLIBC_TUNABLES=", 0) == 0)
      tunables = entry.substr(15) + ":" + tunables;
    else
      env.push_back(entry);
  }
  if (hugePages) env.push_back("GLIBC_TUNABLES=" + tunables);
  return env;
}

/// Runs argv with stdout captured and stderr into `errPath`; times spawn to exit.
ProcessResult runProcess(const std::vector<std::string>& args, const std::vector<std::string>& env,
                         const fs::path& errPath) {
  std::vector<char*> envp;
  for (const auto& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_addclose(&actions, fds[1]);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ProcessResult r;
  const auto t0 = Clock::now();
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    throw std::runtime_error("cannot start " + args[0]);
  }
  char buf[1 << 16];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) r.out.append(buf, std::size_t(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  r.wallSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

double number(const nlohmann::json& j, const char* a, const char* b) {
  if (!j.contains(a) || !j[a].contains(b) || !j[a][b].is_number()) return 0.0;
  return j[a][b].get<double>();
}

void moduleProcess(benchmark::State& state, const Scan& scan, int levels, bool hugePages) {
  fs::path mesh;
  try {
    mesh = subdividedMesh(scan, levels);
  } catch (const std::exception& e) {
    state.SkipWithError(("preparing mesh: " + std::string(e.what())).c_str());
    return;
  }
  const std::vector<std::string> args = {cliPath, "module", mesh.string(), "--corners", "auto", "--json"};
  const fs::path errPath = workDir / (mesh.stem().string() + ".stderr.txt");
  const std::vector<std::string> env = childEnvironment(hugePages);
  nlohmann::json last;
  double sums[7] = {};
  for (auto _ : state) {
    const ProcessResult r = runProcess(args, env, errPath);
    if (r.status != 0) {
      std::ifstream err(errPath);
      std::stringstream msg;
      msg << "conformod exited with " << r.status << ": " << err.rdbuf();
      state.SkipWithError(msg.str().c_str());
      return;
    }
    state.SetIterationTime(r.wallSeconds);
    try {
      last = nlohmann::json::parse(r.out);
    } catch (const std::exception& e) {
      state.SkipWithError(("unparsable JSON from conformod: " + std::string(e.what())).c_str());
      return;
    }
    const double phase[7] = {number(last, "timings_s", "read"),   number(last, "timings_s", "clean"),
                             number(last, "timings_s", "solve"),  number(last, "timings_s", "total"),
                             number(last, "solver", "analyze_s"), number(last, "solver", "factor_s"),
                             number(last, "solver", "solve_s")};
    for (int k = 0; k < 7; ++k) sums[k] += phase[k];
  }
  const double n = double(state.iterations());
  const char* names[7] = {"read_s", "clean_s", "solve_s", "cli_total_s", "analyze_s", "factor_s", "backsolve_s"};
  for (int k = 0; k < 7; ++k) state.counters[names[k]] = sums[k] / n;
  state.counters["vertices"] = last["input"].value("mesh_vertices", 0.0);
  state.counters["factorizations"] = last.contains("solver") ? last["solver"].value("factorizations", 0.0) : 0.0;
  state.counters["module"] = last.value("module", 0.0);
  if (last.contains("bounds") && last["bounds"].size() == 2) {
    state.counters["bound_lo"] = last["bounds"][0].get<double>();
    state.counters["bound_hi"] = last["bounds"][1].get<double>();
  }
  state.SetLabel(last.value("method", std::string("?")));
}

std::vector<int> parseLevels(const std::string& text) {
  std::vector<int> levels;
  std::stringstream s(text);
  for (std::string item; std::getline(s, item, ',');) levels.push_back(std::stoi(item));
  return levels;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> levels = {1, 2};
  // Own flags first; the rest goes to Google Benchmark.
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--work-dir=", 0) == 0)
      workDir = a.substr(11);
    else if (a.rfind("--cli=", 0) == 0)
      cliPath = a.substr(6);
    else if (a.rfind("--levels=", 0) == 0)
      levels = parseLevels(a.substr(9));
    else
      argv[kept++] = argv[i];
  }
  argc = kept;
  benchmark::AddCustomContext("conformod_cli", cliPath);
  benchmark::AddCustomContext("mesh_work_dir", workDir.string());
  for (bool hugePages : {false, true})
    for (int level : levels) {
      if (hugePages && level != levels.front()) continue;
      for (const Scan& scan : kScans) {
        const std::string name = std::string(hugePages ? "module_process_thp/" : "module_process/") + scan.name +
                                 "/sub" + std::to_string(level);
        benchmark::RegisterBenchmark(name.c_str(), [&scan, level, hugePages](benchmark::State& s) {
          moduleProcess(s, scan, level, hugePages);
        })
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond)
            ->Iterations(1)
            ->Repetitions(level >= 2 ? 3 : 5)
            ->ComputeStatistics("min", minimum)
            ->ReportAggregatesOnly(true);
      }
    }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
