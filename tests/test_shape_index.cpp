// The shape index end to end: add / unchanged / updated / relabelled, a batch with a corrupt file, jobs=2 equals
// jobs=1, resuming after SIGKILL mid-batch, nearest neighbours against brute force, classification, the matrix,
// and the CLI (compare, index add/query/classify/list/stats/export/matrix).

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "conformod/errors.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/invariants/mobius.h"
#include "conformod/shape/content_hash.h"
#include "conformod/shape/shape_index.h"
#include "support/test_support.h"

namespace conformod {
namespace {
namespace fs = std::filesystem;

bool sanitized() { return std::getenv("CONFORMOD_SANITIZED") != nullptr; }

std::string cornerText(const GeneratedSurface& g, int shift = 0) {
  std::string s;
  for (int k = 0; k < 4; ++k) s += (k ? "," : "") + std::to_string(g.marked[(k + shift) % 4]);
  return s;
}

/// Writes rectangles of width 1 and heights 0.5 + 0.1 k as OBJ files, and DIR/corners.tsv with their corners
/// (module h = height with those corners; automatic corners give other values).
std::vector<std::string> writeRectangles(const std::string& dir, int count, int n) {
  std::vector<std::string> paths;
  std::ofstream corners(dir + "/corners.tsv");
  for (int k = 0; k < count; ++k) {
    const double b = 0.5 + 0.1 * k;
    const auto g = rectangleMesh(1.0, b, n, std::max(2, static_cast<int>(std::lround(n * b))));
    const std::string p = dir + "/rect" + std::to_string(k) + ".obj";
    writeObj(p, g.V, g.F);
    corners << "rect" << k << ".obj\t" << cornerText(g) << "\n";
    paths.push_back(p);
  }
  return paths;
}
std::string rectCorners(const std::string& dir, int k) {
  const CornersFile file = CornersFile::read(dir + "/corners.tsv");  // find() points into it: keep it alive
  const auto* c = file.find("rect" + std::to_string(k) + ".obj");
  return cornerListToString(*c);
}

void writeAnnulus(const std::string& path, double R1, double R2, double L) {
  const auto g = coneFrustumMesh(R1, R2, L, 24);  // needs L > R2 - R1
  writeObj(path, g.V, g.F);
}

/// A row without the fields that legitimately differ between runs (id, timings, time stamp). `exact`: invariants
/// bit for bit (same process); otherwise to 12 significant digits (another process may round BLAS sums
/// differently in the last bits).
std::string rowKey(const IndexEntry& e, bool exact = true) {
  std::string k = e.path + "|" + e.contentHash + "|" + e.request + "|" + e.label + "|" + (e.ok ? "ok" : "error") + "|" +
                  e.errorKind + "|" + e.errorMessage + "|" + std::to_string(e.vertices) + "|" + std::to_string(e.faces);
  if (e.ok) {
    k += "|" + e.descriptor.classKey();
    for (double x : e.descriptor.invariants) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.12g", x);
      k += "|" + (exact ? hashToHex(fnv1a64({reinterpret_cast<const char*>(&x), 8})) : std::string(buf));
    }
    if (e.descriptor.bounds) k += "|" + std::to_string(e.descriptor.bounds->lo) + "," + std::to_string(e.descriptor.bounds->hi);
  }
  return k;
}
std::vector<std::string> rowKeys(const ShapeIndex& index, bool exact = true) {
  std::vector<std::string> keys;
  for (const auto& e : index.entries()) keys.push_back(rowKey(e, exact));
  std::sort(keys.begin(), keys.end());
  return keys;
}

TEST(ShapeIndex, AddIsKeyedByContentAndRequest) {
  const std::string dir = test::scratchDir("add");
  auto paths = writeRectangles(dir, 3, 8);
  ShapeIndex index(dir + "/i.db");
  IndexAddOptions opt;
  opt.label = "rect";
  auto s = index.add(paths, opt);
  EXPECT_EQ(s.added, 3);
  EXPECT_EQ(s.failed, 0);
  ASSERT_EQ(index.size(), 3);
  for (const auto& e : index.entries()) {
    EXPECT_TRUE(e.ok);
    EXPECT_EQ(e.label, "rect");
    EXPECT_EQ(e.request, "corners=auto");
    EXPECT_EQ(e.contentHash, hashFile(e.path).hex());
    EXPECT_TRUE(fs::path(e.path).is_absolute());
    EXPECT_EQ(e.version, "0.1.0");
    EXPECT_GT(e.totalSeconds, 0);
  }
  // Re-adding unchanged files: a no-op (ids and rows kept).
  const auto before = rowKeys(index);
  s = index.add(paths);
  EXPECT_EQ(s.unchanged, 3);
  EXPECT_EQ(rowKeys(index), before);
  // A new label only relabels.
  opt.label = "box";
  s = index.add({paths[0]}, opt);
  EXPECT_EQ(s.relabelled, 1);
  EXPECT_EQ(index.entry(s.outcomes[0].id)->label, "box");
  // A copy elsewhere is the same content: unchanged, one entry.
  fs::copy_file(paths[1], dir + "/copy.obj");
  s = index.add({dir + "/copy.obj"});
  EXPECT_EQ(s.unchanged, 1);
  EXPECT_NE(s.outcomes[0].message.find("same content"), std::string::npos);
  EXPECT_EQ(index.size(), 3);
  // A changed file replaces its row (same path and request; label kept when none is given).
  const double oldModule = index.entries({})[2].descriptor.invariants[0];
  const auto g = rectangleMesh(1.0, 3.0, 6, 18);
  writeObj(paths[2], g.V, g.F);
  s = index.add({paths[2]});
  ASSERT_EQ(s.updated, 1);
  EXPECT_EQ(index.size(), 3);
  const auto updated = index.entry(s.outcomes[0].id);
  EXPECT_EQ(updated->label, "rect");
  EXPECT_EQ(updated->contentHash, hashFile(paths[2]).hex());
  EXPECT_EQ(updated->descriptor.invariants[0], describeFile(paths[2]).descriptor.invariants[0]);
  EXPECT_NE(updated->descriptor.invariants[0], oldModule);
  // Other requests (explicit corners: the rectangle's, and the quarter turn) are separate entries: h and 1/h.
  CornersFile corners = CornersFile::parse("rect2.obj\t" + cornerText(g) + "\n", "c.tsv");
  CornersFile turned = CornersFile::parse("rect2.obj\t" + cornerText(g, 1) + "\n", "c.tsv");
  opt = {};
  opt.cornersFile = &corners;
  s = index.add({paths[2]}, opt);
  ASSERT_EQ(s.added, 1);
  EXPECT_EQ(index.entry(s.outcomes[0].id)->request, "corners=" + cornerText(g));
  EXPECT_NEAR(index.entry(s.outcomes[0].id)->descriptor.invariants[0], 3.0, 1e-9);
  opt.cornersFile = &turned;
  s = index.add({paths[2]}, opt);
  ASSERT_EQ(s.added, 1);
  EXPECT_NEAR(index.entry(s.outcomes[0].id)->descriptor.invariants[0], 1.0 / 3.0, 1e-9);
  EXPECT_EQ(index.size(), 5);
}

TEST(ShapeIndex, CorruptFileBecomesAnErrorRowAndTheBatchGoesOn) {
  const std::string dir = test::scratchDir("corrupt");
  auto paths = writeRectangles(dir, 3, 6);
  std::ofstream(dir + "/bad.obj") << "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\nf 1 2 9\n";
  std::ofstream(dir + "/torn.obj") << "v 0 0 0\nv 1 0";
  writeAnnulus(dir + "/ring.obj", 1.0, 2.0, 1.5);
  const std::vector<std::string> batch = {paths[0], dir + "/bad.obj", paths[1], dir + "/missing.obj",
                                          dir + "/torn.obj", dir + "/ring.obj", paths[2]};
  ShapeIndex index(dir + "/i.db");
  IndexAddOptions opt;
  CornersFile cf = CornersFile::parse("ring.obj 1,2,3,4\n", "c");  // corners on an annulus: invalid request
  opt.cornersFile = &cf;
  std::vector<std::size_t> progress;
  opt.progress = [&](const IndexProgress& p) { progress.push_back(p.done); };
  const auto s = index.add(batch, opt);
  EXPECT_EQ(s.added, 3);
  EXPECT_EQ(s.failed, 4);
  EXPECT_EQ(progress, (std::vector<std::size_t>{1, 2, 3, 4, 5, 6, 7}));
  ASSERT_EQ(index.size(), 7);
  std::map<std::string, IndexEntry> byName;
  for (const auto& e : index.entries()) byName[fs::path(e.path).filename().string()] = e;
  EXPECT_FALSE(byName["bad.obj"].ok);
  EXPECT_EQ(byName["bad.obj"].errorKind, "invalid_input");
  EXPECT_NE(byName["bad.obj"].errorMessage.find("bad.obj"), std::string::npos);
  EXPECT_EQ(byName["missing.obj"].errorKind, "invalid_input");
  EXPECT_TRUE(byName["missing.obj"].contentHash.empty());
  EXPECT_EQ(byName["torn.obj"].errorKind, "invalid_input");
  EXPECT_EQ(byName["ring.obj"].errorKind, "topology");
  EXPECT_NE(byName["ring.obj"].errorMessage.find("annulus"), std::string::npos) << byName["ring.obj"].errorMessage;
  EXPECT_TRUE(byName["rect1.obj"].ok);
  const auto st = index.stats();
  EXPECT_EQ(st.ok, 3);
  EXPECT_EQ(st.errors, 4);
  EXPECT_EQ(st.byErrorKind.at("invalid_input"), 3);
  // Re-running: a bad file with a hash is not retried (unchanged), the unreadable one is (it has no hash).
  const auto again = index.add(batch, opt);
  EXPECT_EQ(again.unchanged, 6);
  EXPECT_EQ(again.failed, 1);
  EXPECT_EQ(index.size(), 7);
}

TEST(ShapeIndex, TwoJobsGiveTheSameRowsAsOne) {
  const std::string dir = test::scratchDir("jobs");
  auto paths = writeRectangles(dir, sanitized() ? 6 : 12, sanitized() ? 8 : 20);
  std::ofstream(dir + "/bad.obj") << "not a mesh\n";
  paths.insert(paths.begin() + 3, dir + "/bad.obj");
  paths.push_back(paths[1]);  // a duplicate in the same batch
  ShapeIndex one(dir + "/one.db"), two(dir + "/two.db");
  IndexAddOptions opt;
  opt.label = "r";
  opt.jobs = 1;
  const auto s1 = one.add(paths, opt);
  opt.jobs = 2;
  const auto s2 = two.add(paths, opt);
  EXPECT_EQ(s1.added, s2.added);
  EXPECT_EQ(s1.failed, s2.failed);
  EXPECT_EQ(s2.unchanged, 1);
  EXPECT_EQ(rowKeys(one), rowKeys(two));
  EXPECT_EQ(one.size(), static_cast<long long>(paths.size() - 1));
}

TEST(ShapeIndex, KilledMidBatchResumesToTheSameRows) {
  const std::string dir = test::scratchDir("kill");
  const int count = sanitized() ? 10 : 16;
  const auto paths = writeRectangles(dir, count, sanitized() ? 30 : 50);
  std::vector<std::string> args = {"index", "add", dir + "/killed.db"};
  args.insert(args.end(), paths.begin(), paths.end());
  args.push_back("--label");
  args.push_back("rect");

  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<std::string> copy = args;
    std::vector<char*> argv;
    std::string exe = CONFORMOD_CLI_PATH;
    argv.push_back(exe.data());
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (!std::freopen("/dev/null", "w", stdout) || !std::freopen("/dev/null", "w", stderr)) _exit(127);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  // Wait until a few rows are committed, then SIGKILL (no chance to clean up).
  long long committed = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(dir + "/killed.db")) {
      try {
        committed = ShapeIndex(dir + "/killed.db", ShapeIndex::Mode::ReadOnly).size();
      } catch (const Error&) {
        committed = 0;  // schema not created yet
      }
    }
    if (committed >= 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the batch finished before it could be killed";
  ShapeIndex killed(dir + "/killed.db");
  const long long afterKill = killed.size();
  EXPECT_GE(afterKill, 3);  // nothing committed was lost
  EXPECT_LT(afterKill, count);
  for (const auto& e : killed.entries()) EXPECT_TRUE(e.ok);

  // Resume with the same command: the committed files are unchanged, the rest are added.
  const auto resumed = test::runCli(args);
  ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
  EXPECT_NE(resumed.out.find(std::to_string(afterKill) + " unchanged"), std::string::npos) << resumed.out;
  ShapeIndex clean(dir + "/clean.db");
  IndexAddOptions opt;
  opt.label = "rect";
  clean.add(paths, opt);
  EXPECT_EQ(rowKeys(killed, false), rowKeys(clean, false));
}

TEST(ShapeIndex, CancelStopsStartingFilesAndKeepsCommittedOnes) {
  const std::string dir = test::scratchDir("cancel");
  const auto paths = writeRectangles(dir, 6, 6);
  ShapeIndex index(dir + "/i.db");
  std::atomic<bool> cancel{false};
  IndexAddOptions opt;
  opt.cancel = &cancel;
  opt.progress = [&](const IndexProgress& p) {
    if (p.done == 2) cancel = true;
  };
  const auto s = index.add(paths, opt);
  EXPECT_TRUE(s.cancelled);
  EXPECT_EQ(s.outcomes.size(), 2u);
  EXPECT_EQ(index.size(), 2);
  cancel = false;
  opt.progress = nullptr;
  const auto rest = index.add(paths, opt);
  EXPECT_EQ(rest.unchanged, 2);
  EXPECT_EQ(rest.added, 4);
}

IndexEntry synthetic(std::mt19937& rng, int i, const std::string& label) {
  std::uniform_real_distribution<double> logm(-2, 2), rel(1e-4, 1e-2);
  IndexEntry e;
  e.contentHash = hashToHex(fnv1a64("synthetic" + std::to_string(i)));
  e.path = "/synthetic/" + std::to_string(i) + ".obj";
  e.request = "corners=auto";
  e.label = label;
  e.ok = true;
  ShapeDescriptor& d = e.descriptor;
  d.kind = ModuleKind::Quadrilateral;
  d.loopCount = 1;
  const double m = std::exp(logm(rng)), r = rel(rng);
  d.invariants = {m};
  d.bounds = Interval{m * (1 - r), m * (1 + r)};
  d.uncertainty = {m * r};
  d.quality = 2 * r;
  d.loops = {{0, 10, 4.0, "boundary", 0}};
  d.corners = std::array<long long, 4>{0, 1, 2, 3};
  return e;
}

TEST(ShapeIndex, NearestMatchesBruteForceAndSkipsOtherClasses) {
  const std::string dir = test::scratchDir("nearest");
  std::mt19937 rng(99);
  std::vector<IndexEntry> entries;
  for (int i = 0; i < 500; ++i) entries.push_back(synthetic(rng, i, ""));
  IndexEntry ring;  // another class: never a neighbour of a quadrilateral
  ring.contentHash = hashToHex(7);
  ring.request = "corners=auto";
  ring.path = "/ring.obj";
  ring.ok = true;
  ring.descriptor.kind = ModuleKind::Annulus;
  ring.descriptor.loopCount = 2;
  ring.descriptor.invariants = {1.0};
  ring.descriptor.uncertainty = {0};
  entries.push_back(ring);
  ShapeIndex index(dir + "/i.db");
  index.put(entries);
  const ShapeDescriptor query = synthetic(rng, 10000, "").descriptor;
  for (DistanceMetric metric : {DistanceMetric::Log, DistanceMetric::L2}) {
    std::vector<std::pair<double, std::string>> brute;
    for (int i = 0; i < 500; ++i) brute.push_back({shapeDistance(query, entries[i].descriptor, metric), entries[i].path});
    std::sort(brute.begin(), brute.end());
    ComparisonOptions opt;
    opt.metric = metric;
    const auto ns = index.nearest(query, 7, opt);
    ASSERT_EQ(ns.size(), 7u);
    for (int r = 0; r < 7; ++r) {
      EXPECT_EQ(ns[r].entry.path, brute[r].second);
      EXPECT_DOUBLE_EQ(ns[r].distance, brute[r].first);
      EXPECT_EQ(ns[r].comparison.distance, ns[r].distance);
    }
  }
  // Excluding the query's own content.
  const auto self = index.nearest(entries[5].descriptor, 1);
  EXPECT_EQ(self[0].distance, 0.0);
  EXPECT_EQ(self[0].comparison.equivalent, Equivalence::Yes);
  const auto others = index.nearest(entries[5].descriptor, 1, {}, entries[5].contentHash);
  EXPECT_NE(others[0].entry.contentHash, entries[5].contentHash);
}

TEST(ShapeIndex, ClassifyVotesAmongLabelledNeighbours) {
  const std::string dir = test::scratchDir("classify");
  ShapeIndex index(dir + "/i.db");
  std::vector<IndexEntry> entries;
  std::mt19937 rng(3);
  auto at = [&](double m, const std::string& label, int i) {
    IndexEntry e = synthetic(rng, i, label);
    e.descriptor.invariants = {m};
    e.descriptor.bounds = Interval{m * 0.999, m * 1.001};
    e.descriptor.uncertainty = {m * 0.001};
    return e;
  };
  int i = 0;
  for (double m : {0.50, 0.52, 0.55, 0.58}) entries.push_back(at(m, "thin", i++));
  for (double m : {1.9, 2.0, 2.1}) entries.push_back(at(m, "tall", i++));
  entries.push_back(at(1.0, "", i++));  // unlabelled: never votes
  index.put(entries);
  ShapeDescriptor q = at(1.8, "", 100).descriptor;
  auto c = index.classify(q, 3);
  EXPECT_EQ(c.label, "tall");
  EXPECT_EQ(c.votes, 3);
  q = at(0.9, "", 101).descriptor;  // nearest labelled: 0.58, 0.55, 0.52 (log scale) — the unlabelled 1.0 is skipped
  c = index.classify(q, 3);
  EXPECT_EQ(c.label, "thin");
  for (const auto& n : c.neighbours) EXPECT_FALSE(n.entry.label.empty());
  // k = 7: 4 thin vs 3 tall.
  EXPECT_EQ(index.classify(q, 7).tally.at("tall"), 3);
  ShapeDescriptor ring;
  ring.kind = ModuleKind::Annulus;
  ring.loopCount = 2;
  ring.invariants = {0.5};
  ring.uncertainty = {0};
  EXPECT_THROW(index.classify(ring, 3), InvalidRequestError);
}

/// A valid random circle domain with `holes` disjoint holes, stored in the identity labelling.
IndexEntry syntheticCircleDomain(std::mt19937& rng, int i, int holes) {
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<Circle> h;
  while (static_cast<int>(h.size()) < holes) {
    const Complex z = std::polar(0.8 * std::sqrt(unit(rng)), 2 * M_PI * unit(rng));
    const double r = 0.03 + 0.1 * unit(rng);
    bool ok = std::abs(z) + r < 0.97;
    for (const Circle& c : h) ok = ok && std::abs(z - c.center) > r + c.radius + 0.02;
    if (ok) h.push_back({z, r});
  }
  std::vector<int> order(holes);
  for (int k = 0; k < holes; ++k) order[k] = k;
  IndexEntry e;
  e.contentHash = hashToHex(fnv1a64("circles" + std::to_string(i)));
  e.path = "/circles/" + std::to_string(i) + ".obj";
  e.request = "outer=-1";
  e.ok = true;
  ShapeDescriptor& d = e.descriptor;
  d.kind = ModuleKind::CircleDomain;
  d.loopCount = holes + 1;
  d.invariants = normalizeCircleDomainInOrder(h, order).invariants;
  d.uncertainty.assign(d.invariants.size(), 1e-4);
  d.uncertaintySource = "richardson";
  for (int k = 0; k <= holes; ++k) d.loops.push_back({k, 10, 1.0, k == 0 ? "outer" : "free", 0});
  return e;
}

TEST(ShapeIndex, MatchedNearestWithPruningMatchesBruteForce) {
  const std::string dir = test::scratchDir("nearest_matched");
  std::mt19937 rng(5);
  std::vector<IndexEntry> entries;
  for (int i = 0; i < 300; ++i) entries.push_back(syntheticCircleDomain(rng, i, 4));
  ShapeIndex index(dir + "/i.db");
  index.put(entries);
  const ShapeDescriptor query = syntheticCircleDomain(rng, 1000, 4).descriptor;
  std::vector<std::pair<double, std::string>> brute;
  for (const auto& e : entries) brute.push_back({shapeDistance(query, e.descriptor, DistanceMetric::Matched), e.path});
  std::sort(brute.begin(), brute.end());
  const auto ns = index.nearest(query, 9, {});  // the default metric: matched for circle domains
  ASSERT_EQ(ns.size(), 9u);
  for (int r = 0; r < 9; ++r) {
    EXPECT_EQ(ns[r].entry.path, brute[r].second);
    EXPECT_DOUBLE_EQ(ns[r].distance, brute[r].first);
    EXPECT_EQ(ns[r].comparison.metric, DistanceMetric::Matched);
    EXPECT_DOUBLE_EQ(ns[r].comparison.distance, ns[r].distance);
  }
  const DistanceMatrix m = index.matrix({});
  for (std::size_t i = 0; i < 20; ++i)
    for (std::size_t j = 0; j < 20; ++j)
      EXPECT_NEAR(m.distances[i * m.entries.size() + j],
                  shapeDistance(m.entries[i].descriptor, m.entries[j].descriptor, DistanceMetric::Matched), 1e-12);
}

TEST(ShapeIndex, MatrixIsSymmetricWithZeroDiagonalAndEmptyAcrossClasses) {
  const std::string dir = test::scratchDir("matrix");
  ShapeIndex index(dir + "/i.db");
  std::mt19937 rng(5);
  std::vector<IndexEntry> entries;
  for (int i = 0; i < 6; ++i) entries.push_back(synthetic(rng, i, i < 3 ? "a" : "b"));
  entries[5].descriptor.kind = ModuleKind::Annulus;
  entries[5].descriptor.loopCount = 2;
  entries[5].descriptor.corners.reset();
  index.put(entries);
  const auto m = index.matrix({});
  ASSERT_EQ(m.entries.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i)
    for (std::size_t j = 0; j < 6; ++j) {
      if ((i == 5) != (j == 5)) {
        EXPECT_TRUE(std::isnan(m.at(i, j)));
        continue;
      }
      EXPECT_EQ(m.at(i, j), m.at(j, i));
      if (i == j) EXPECT_EQ(m.at(i, j), 0.0);
      else EXPECT_DOUBLE_EQ(m.at(i, j), shapeDistance(m.entries[i].descriptor, m.entries[j].descriptor));
    }
  EntryFilter f;
  f.label = "a";
  EXPECT_EQ(index.matrix(f).entries.size(), 3u);
}

// ---- CLI ------------------------------------------------------------------------------------------------------

TEST(ShapeCli, CompareReportsDistanceAndVerdict) {
  const std::string dir = test::scratchDir("cli_compare");
  const auto paths = writeRectangles(dir, 3, 10);  // heights 0.5, 0.6, 0.7
  // Same shape re-embedded: scaled and moved.
  const auto g = rectangleMesh(1.0, 0.5, 10, 5);
  Eigen::MatrixX3d V = (g.V * 2.5).rowwise() + Eigen::RowVector3d(1, 2, 3);
  writeObj(dir + "/scaled.obj", V, g.F);
  const std::string corners = std::to_string(g.marked[0]) + "," + std::to_string(g.marked[1]) + "," +
                              std::to_string(g.marked[2]) + "," + std::to_string(g.marked[3]);
  auto r = test::runCli({"compare", paths[0], dir + "/scaled.obj", "--corners", corners, "--json"});  // same grid
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["distance"].get<double>(), 0.0, 1e-9);
  EXPECT_EQ(j["equivalent"], true);
  EXPECT_EQ(j["verdict"], "yes");
  EXPECT_EQ(j["class"], "quadrilateral/1");
  r = test::runCli({"compare", paths[0], paths[2], "--corners-a", rectCorners(dir, 0), "--corners-b", rectCorners(dir, 2),
                    "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["distance"].get<double>(), std::log(0.7 / 0.5), 1e-9);
  EXPECT_NEAR(j["distances"]["l2"].get<double>(), 0.2, 1e-9);
  EXPECT_EQ(j["equivalent"], false);
  r = test::runCli({"compare", paths[0], paths[2]});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("auto"), std::string::npos);  // warned about automatic corners
  // Undecided: wide brackets on a coarse mesh and a strict tolerance.
  r = test::runCli({"compare", paths[0], dir + "/scaled.obj", "--corners", corners, "--tolerance", "0", "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["equivalent"].is_null());
  // Different classes: exit 4 with a reason.
  writeAnnulus(dir + "/ring.obj", 1.0, 2.0, 1.5);
  r = test::runCli({"compare", paths[0], dir + "/ring.obj"});
  EXPECT_EQ(r.exitCode, 4);
  EXPECT_NE(r.err.find("cannot compare a quadrilateral (1 loop) with an annulus (2 loops)"), std::string::npos) << r.err;
  r = test::runCli({"compare", paths[0], dir + "/nope.obj"});
  EXPECT_EQ(r.exitCode, 3);
  r = test::runCli({"compare", paths[0], paths[1], "--metric", "cosine"});
  EXPECT_EQ(r.exitCode, 2);
}

TEST(ShapeCli, IndexSubcommands) {
  const std::string dir = test::scratchDir("cli_index");
  auto paths = writeRectangles(dir, 4, 8);
  const std::string db = dir + "/s.db";
  const std::string cf = dir + "/corners.tsv";
  std::vector<std::string> add = {"index", "add", db, paths[0], paths[1], "--label", "short", "--jobs", "2",
                                  "--corners-file", cf};
  auto r = test::runCli(add);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("2 added"), std::string::npos) << r.out;
  r = test::runCli({"index", "add", db, paths[2], paths[3], "--label", "tall", "--json", "--corners-file", cf});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["added"], 2);
  r = test::runCli(add);
  EXPECT_NE(r.out.find("2 unchanged"), std::string::npos) << r.out;

  r = test::runCli({"index", "query", db, paths[1], "-k", "2", "--json", "--corners", rectCorners(dir, 1)});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["neighbours"].size(), 2u);
  EXPECT_EQ(j["query"]["in_index"], true);
  EXPECT_EQ(j["neighbours"][0]["distance"], 0.0);
  EXPECT_EQ(j["neighbours"][0]["equivalent"], true);
  EXPECT_NEAR(j["neighbours"][1]["distance"].get<double>(), std::log(0.7 / 0.6), 1e-9);  // rect2 (rect0 is further)

  const auto g = rectangleMesh(1.0, 0.82, 9, 7);  // unseen, between the two groups but nearer "tall"
  writeObj(dir + "/new.obj", g.V, g.F);
  r = test::runCli({"index", "classify", db, dir + "/new.obj", "-k", "1", "--json", "--corners", cornerText(g)});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["label"], "tall");

  r = test::runCli({"index", "list", db, "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["entries"].size(), 4u);
  r = test::runCli({"index", "stats", db, "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["ok"], 4);
  EXPECT_EQ(j["by_label"]["tall"], 2);

  r = test::runCli({"index", "export", db, "--csv", dir + "/all.csv"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::ifstream csv(dir + "/all.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("id,path,content_hash,", 0), 0u);
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 4);

  r = test::runCli({"index", "matrix", db, "--csv", dir + "/m.csv", "--label", "tall"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::ifstream m(dir + "/m.csv");
  std::getline(m, header);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 4);  // id,label,path + 2 columns
  r = test::runCli({"index", "query", db, paths[0]});  // auto corners: a request not in the index, computed
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("rank"), std::string::npos);
  r = test::runCli({"index", "query", dir + "/none.db", paths[0]});
  EXPECT_EQ(r.exitCode, 3);
  EXPECT_FALSE(fs::exists(dir + "/none.db"));
  r = test::runCli({"index", "add", db, paths[0], "--corners-file", dir + "/missing.tsv"});
  EXPECT_EQ(r.exitCode, 3);
  r = test::runCli({"index", "frobnicate", db});
  EXPECT_EQ(r.exitCode, 2);
}

}  // namespace
}  // namespace conformod
