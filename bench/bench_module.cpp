// Whole-process benchmark of `conformod module MESH --corners auto --json` on real scans, midpoint-subdivided
// (1-to-4, the same piecewise-linear surface) to 68K–775K vertices. The reported time is the wall time of the
// whole process (exec, file read, cleaning, solves, JSON, exit); counters carry the CLI's own timings_s phases
// and solver stats from its JSON. Subdivided meshes are written once into --work-dir (never into the repository).
//
//   bench_module [--work-dir=DIR] [--quick] [--cli=PATH] [google benchmark flags]
// DIR defaults to bench/meshes beside the CLI in the build folder; --quick keeps the meshes below 200K vertices;
// --cli times another conformod binary (e.g. an older build, for before/after tables).
// Baseline in the same run: module_process_small_pages runs the same CLI with CONFORMOD_HUGE_PAGES=0, i.e.
// without the huge-page malloc it re-executes itself with (cli/main.cpp). Only that child's environment differs.

#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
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
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/torus_generators.h"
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
  const char* file;  ///< in CONFORMOD_MESH_DIR; nullptr: the generated 100K-vertex torus of revolution (R, r) = (2, 1)
};
/// A scan and how many times it is subdivided; `large` cases (over 200K vertices) are left out by --quick.
struct Case {
  Scan scan;
  int levels;
  bool large;
};
const Case kCases[] = {
    {{"face_bff", "disk_face_bff.obj"}, 1, false},                       //  68K, quadrilateral
    {{"sophie_mouth", "annulus_face_sophie_mouth_choi.obj"}, 1, false},  //  83K, annulus
    {{"amoeba", "annulus_amoeba_planar_choi.obj"}, 2, false},            // 115K, annulus
    {{"brain_cortex", "disk_brain_cortex_choi.obj"}, 1, false},          // 194K, quadrilateral
    {{"face_bff", "disk_face_bff.obj"}, 2, true},                        // 273K
    {{"amoeba", "annulus_amoeba_planar_choi.obj"}, 3, true},             // 459K
    {{"brain_cortex", "disk_brain_cortex_choi.obj"}, 2, true},           // 775K
    {{"torus", nullptr}, 0, false},                                      // 100K, closed genus 1 (tau + box)
};

fs::path workDir = fs::path(CONFORMOD_CLI_PATH).parent_path() / "bench" / "meshes";
std::string cliPath = CONFORMOD_CLI_PATH;

/// The scan subdivided `levels` times, written once (atomically) into workDir.
fs::path subdividedMesh(const Scan& scan, int levels) {
  if (!scan.file) {
    const fs::path out = workDir / "torus_R2_r1_448x224.obj";
    if (fs::exists(out)) return out;
    const conformod::GeneratedSurface t = conformod::torusOfRevolutionMesh(2, 1, 448, 224);  // 100,352 vertices
    fs::create_directories(workDir);
    conformod::writeObj(out.string(), t.V, t.F);
    return out;
  }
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
  double cpuSeconds = 0;  ///< the child's user + system time (wait4): the better guide on a loaded machine
};

/// This process's environment; with `smallPages`, CONFORMOD_HUGE_PAGES=0 (the CLI then keeps glibc's defaults).
std::vector<std::string> childEnvironment(bool smallPages) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    if (entry.rfind("CONFORMOD_HUGE_PAGES=", 0) != 0) env.push_back(entry);
  }
  if (smallPages) env.push_back("CONFORMOD_HUGE_PAGES=0");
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
  struct rusage usage {};
  wait4(pid, &status, 0, &usage);
  r.cpuSeconds = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                 1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  r.wallSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

double number(const nlohmann::json& j, const char* a, const char* b) {
  if (!j.contains(a) || !j[a].contains(b) || !j[a][b].is_number()) return 0.0;
  return j[a][b].get<double>();
}

/// `flags`: module options (default: automatic quadrilateral corners; circle domains pass their own).
void moduleProcess(benchmark::State& state, const Scan& scan, int levels, bool smallPages,
                   const std::vector<std::string>& flags = {"--corners", "auto"}) {
  fs::path mesh;
  try {
    mesh = subdividedMesh(scan, levels);
  } catch (const std::exception& e) {
    state.SkipWithError(("preparing mesh: " + std::string(e.what())).c_str());
    return;
  }
  std::vector<std::string> args = {cliPath, "module", mesh.string(), "--json"};
  args.insert(args.end(), flags.begin(), flags.end());
  const fs::path errPath = workDir / (mesh.stem().string() + ".stderr.txt");
  const std::vector<std::string> env = childEnvironment(smallPages);
  nlohmann::json last;
  double sums[7] = {};
  double cpu = 0;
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
    cpu += r.cpuSeconds;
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
  state.counters["cpu_s"] = cpu / n;
  state.counters["vertices"] = last["input"].value("mesh_vertices", 0.0);
  state.counters["factorizations"] = last.contains("solver") ? last["solver"].value("factorizations", 0.0) : 0.0;
  state.counters["module"] = last.value("module", 0.0);
  if (last.contains("bounds") && last["bounds"].size() == 2) {
    state.counters["bound_lo"] = last["bounds"][0].get<double>();
    state.counters["bound_hi"] = last["bounds"][1].get<double>();
  }
  if (last.contains("error_estimate") && last["error_estimate"].is_object())
    state.counters["estimate_s"] = last["error_estimate"].value("seconds", 0.0);
  state.SetLabel(last.value("method", std::string("?")));
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  // Own flags first; the rest goes to Google Benchmark.
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--work-dir=", 0) == 0)
      workDir = a.substr(11);
    else if (a.rfind("--cli=", 0) == 0)
      cliPath = a.substr(6);
    else if (a == "--quick")
      quick = true;
    else
      argv[kept++] = argv[i];
  }
  argc = kept;
  benchmark::AddCustomContext("conformod_cli", cliPath);
  benchmark::AddCustomContext("mesh_work_dir", workDir.string());
  for (bool smallPages : {false, true})
    for (const Case& c : kCases) {
      if ((quick && c.large) || (smallPages && c.large)) continue;  // the baseline on the sub-200K meshes only
      const std::string name = std::string(smallPages ? "module_process_small_pages/" : "module_process/") +
                               c.scan.name + "/sub" + std::to_string(c.levels);
      benchmark::RegisterBenchmark(name.c_str(), [&c, smallPages](benchmark::State& s) {
        moduleProcess(s, c.scan, c.levels, smallPages);
      })
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1)
          ->Repetitions(c.large ? 3 : 7)
          ->ComputeStatistics("min", minimum)
          ->ReportAggregatesOnly(true);
    }
  // Circle domains (issues #9, #13): every real scan with n >= 3 loops, with and without the error estimate's
  // second flow (the Euclidean flow dominates both; `cpu_s` is the child's CPU time).
  static const Scan kCircleDomains[] = {{"face_alex_4loops", "multi4_face_alex_eyes_mouth_choi.obj"},
                                        {"face_mask_4loops", "multi4_face_mask_eyes_mouth_choi.obj"},
                                        {"bunny_5loops", "multi5_stanford_bunny_scan_gpp.off"},
                                        {"lion_6loops", "multi6_chinese_lion_choi.obj"},
                                        {"beetle_11loops", "multi11_beetle_bff.obj"}};
  for (const Scan& scan : kCircleDomains)
    for (bool estimate : {true, false}) {
      const std::string name = std::string("circle_domain_process/") + scan.name + (estimate ? "/estimate" : "/no_estimate");
      benchmark::RegisterBenchmark(name.c_str(), [estimate, &scan](benchmark::State& s) {
        moduleProcess(s, scan, 0, false, estimate ? std::vector<std::string>{} : std::vector<std::string>{"--no-error-estimate"});
      })
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1)
          ->Repetitions(3)
          ->ComputeStatistics("min", minimum)
          ->ReportAggregatesOnly(true);
    }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
