// Restarts, resumes and run directories as a user meets them (issue 10,
// part 5; docs/reliability.md): file starts from partflow's own dense
// snapshots, overlapping lattice starts refused, snapshots and segments
// continued by --resume, finished runs extended, a record at start-up,
// --force starting clean, the derived dt of polydisperse runs, --threads
// validated and passive waiting by default, and summary.csv with the same
// columns for every model.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>

#include "run_binary.hpp"

namespace {

namespace fs = std::filesystem;
using partflow::test_support::run_binary;

/// A scratch path, removed again when the test ends.
class Scratch {
 public:
  explicit Scratch(const std::string& name)
      : path_(fs::temp_directory_path() / ("partflow_restart_" + std::to_string(getpid()) + "_" + name)) {
    fs::remove_all(path_);
  }
  ~Scratch() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }
  std::string str() const { return path_.string(); }
  fs::path operator/(const std::string& f) const { return path_ / f; }

 private:
  fs::path path_;
};

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in, nullptr, false);
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string write_file(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p.string();
}

/// A dense, soft 3D state as in examples/campbell2002_nu060.toml (nu = 0.6,
/// k* = 1e4, e = 0.7, mu = 0.5), smaller and shorter so that it runs in seconds.
std::string campbell_small(const fs::path& dir) {
  fs::create_directories(dir);
  return write_file(dir / "campbell.toml",
                    "[system]\ndimension = 3\nparticles = 250\nsolid_fraction = 0.6\n"
                    "[contact]\nk_star = 1e4\nrestitution = 0.7\nfriction = 0.5\ntangential_stiffness_ratio = 1.0\n"
                    "[run]\ninitial = \"random-grow\"\ngrow_strain = 0.5\nstrain = 1.5\nwarmup_strain = 0.5\n"
                    "[output]\nsnapshot_interval = 0.5\n");
}

double overlap_in_message(const std::string& out) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex("overlap by ([0-9.]+) of their diameter"))) return -1.0;
  return std::stod(m[1]);
}

TEST(Restart, FileStartFromOwnDenseSoftSnapshot) {
  const Scratch dir("dense"), second("dense_second");
  const std::string cfg = campbell_small(dir / "cfg");
  auto r = run_binary("run -q " + cfg + " --out " + (dir / "run").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string snap = (dir / "run" / "snapshots.h5").string();
  ASSERT_TRUE(fs::exists(snap));
  // A start file config: the dense state, continued at the same stiffness.
  const std::string start = write_file(dir / "cfg" / "start.toml",
                                       "[system]\ndimension = 3\n[contact]\nk_star = 1e4\nrestitution = 0.7\n"
                                       "friction = 0.5\ntangential_stiffness_ratio = 1.0\n[run]\ninitial = \"file\"\n"
                                       "initial_file = \"" +
                                           snap + "\"\nstrain = 0.2\nwarmup_strain = 0.05\n");
  // Its worst overlap, as the refusal of a tiny limit names it: beyond the
  // 0.05 d that was the fixed limit, i.e. such states were refused before.
  r = run_binary("run -q " + start + " --set run.initial_max_overlap=0.001 --out " + second.str());
  ASSERT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("run.initial_max_overlap = 0.001"), std::string::npos) << r.output;
  const double worst = overlap_in_message(r.output);
  EXPECT_GT(worst, 0.05) << r.output;
  EXPECT_FALSE(fs::exists(second / "summary.json"));
  // The default limit follows the stiffness (B = 0.0072 here: 40 x B/sqrt(2) = 0.20 d) and admits it.
  r = run_binary("run -q " + start + " --out " + second.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = read_json(second / "summary.json");
  EXPECT_TRUE(s["complete"].get<bool>());
  EXPECT_EQ(s["particles"].get<int>(), 250);
  // A stiffer contact (k* = 1e6: B = 7.2e-4, default limit the floor 0.05 d) refuses the same state.
  const Scratch third("dense_third");
  r = run_binary("run -q " + start + " --set contact.k_star=1e6 --out " + third.str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("run.initial_max_overlap = 0.05"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the default for B = "), std::string::npos) << r.output;
}

TEST(Restart, HexagonalStartWithOverlappingSizesIsRefused) {
  const Scratch dir("hex_poly");
  // C = 0.8: lattice spacing 1.065 d, so p = 0.2 overlaps (14.5% of d before it was refused).
  auto r = run_binary("run -q --set system.polydispersity=0.2 --set run.strain=1 --out " + dir.str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  for (const char* part : {"system.polydispersity", "0.2", "hexagonal", "system.solid_fraction = 0.8", "random-grow"})
    EXPECT_NE(r.output.find(part), std::string::npos) << part << "\n" << r.output;
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  EXPECT_FALSE(fs::exists(dir / "run.json"));  // refused before the run started
  // Sizes that fit the spacing run.
  r = run_binary("run -q --set system.polydispersity=0.05 --set run.strain=1 --out " + dir.str());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

/// A small 3D case with snapshots every 0.25 strain (3D: no picture is drawn at the end).
std::string small_3d(const Scratch& dir) {
  fs::create_directories(dir.path());
  return "run -q " + write_file(dir / "small3d.toml",
                                "[system]\ndimension = 3\nparticles = 100\nsolid_fraction = 0.5\n"
                                "[contact]\nk_star = 1e4\nrestitution = 0.7\n"
                                "[run]\ninitial = \"random-grow\"\ngrow_strain = 0.5\nstrain = 1.5\n"
                                "warmup_strain = 0.5\n[output]\nsnapshot_interval = 0.25\n");
}

std::vector<std::string> snapshot_files(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "snapshots")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

void expect_same_snapshots(const fs::path& a, const fs::path& b) {
  EXPECT_EQ(snapshot_files(a), snapshot_files(b));
  // The XDMF (times, counts) and the dump (every position, velocity, spin
  // and diameter at 12 digits); the HDF5 files carry creation times.
  for (const char* f : {"snapshots.xmf", "snapshots.dump"}) {
    EXPECT_FALSE(bytes(a / f).empty()) << f;
    EXPECT_TRUE(bytes(a / f) == bytes(b / f)) << f << " differs";
  }
}

TEST(Restart, ResumeContinuesTheSnapshotSeries) {
  const Scratch cfg("snap_cfg"), full("snap_full"), split("snap_split"), killed("snap_killed");
  const std::string small = small_3d(cfg);
  ASSERT_EQ(run_binary(small + " --out " + full.str()).exit_code, 0);
  EXPECT_EQ(snapshot_files(full.path()).size(), 7u);  // strain 0, 0.25, ..., 1.5
  ASSERT_EQ(run_binary(small + " --stop-at-step 1500 --out " + split.str()).exit_code, 3);
  auto r = run_binary("run -q --resume " + split.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_same_snapshots(full.path(), split.path());
  // Killed after writing snapshots that its last checkpoint does not know:
  // the resumed run drops them (and cuts the dump back) and writes them again.
  ASSERT_EQ(run_binary(small + " --stop-at-step 1000 --out " + killed.str()).exit_code, 3);
  fs::copy_file(killed / "checkpoint.bin", killed / "early.bin");
  ASSERT_EQ(run_binary("run -q --resume " + killed.str() + " --stop-at-step 2500").exit_code, 3);
  fs::rename(killed / "early.bin", killed / "checkpoint.bin");
  r = run_binary("run -q --resume " + killed.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_same_snapshots(full.path(), killed.path());
  // Segments: three of them, wall time summed, each with its strain range.
  const auto s = read_json(killed / "summary.json");
  const auto& seg = s["provenance"]["segments"];
  ASSERT_EQ(seg.size(), 3u) << seg.dump();
  EXPECT_EQ(seg[0]["start_step"].get<int>(), 0);
  EXPECT_EQ(seg[0]["end_step"].get<int>(), 1000);
  EXPECT_EQ(seg[1]["start_step"].get<int>(), 1000);
  EXPECT_EQ(seg[1]["end_step"].get<int>(), 1000);  // its work after the restored checkpoint is repeated
  EXPECT_EQ(seg[2]["start_step"].get<int>(), 1000);
  EXPECT_EQ(seg[2]["end_step"].get<std::int64_t>(), s["steps"].get<std::int64_t>());
  EXPECT_EQ(seg[2]["ended"], "complete");
  double wall = 0.0;
  for (const auto& g : seg) {
    wall += g["wall_time_s"].get<double>();
    EXPECT_NE(g["command_line"].get<std::string>().find("run -q"), std::string::npos);
    EXPECT_GE(g["threads"].get<int>(), 1);
  }
  EXPECT_DOUBLE_EQ(s["wall_time_s"].get<double>(), wall);
}

TEST(Restart, FinishedRunIsExtended) {
  const Scratch dir("extend");
  const std::string args = "run -q --set run.strain=3 --set run.warmup_strain=1 --out " + dir.str();
  ASSERT_EQ(run_binary(args).exit_code, 0);
  const auto before = read_json(dir / "summary.json");
  auto r = run_binary("run -q --resume " + dir.str());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--set run.strain="), std::string::npos) << r.output;  // says how to extend
  // Shorter than what is done, or another key: refused, the run untouched.
  r = run_binary("run -q --resume " + dir.str() + " --set run.strain=2");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("run.strain"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("already done"), std::string::npos) << r.output;
  r = run_binary("run -q --resume " + dir.str() + " --set contact.B=0.02");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("only run.strain or run.steps"), std::string::npos) << r.output;
  EXPECT_EQ(read_json(dir / "summary.json"), before);
  // Extended to strain 5: the averages now cover strain 1..5.
  r = run_binary("run -q --resume " + dir.str() + " --set run.strain=5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto after = read_json(dir / "summary.json");
  EXPECT_TRUE(after["complete"].get<bool>());
  EXPECT_NEAR(after["derived"]["total_strain"].get<double>(), 5.0, 1e-3);
  EXPECT_EQ(after["derived"]["warmup_steps"], before["derived"]["warmup_steps"]);
  EXPECT_GT(after["samples_averaged"].get<int>(), before["samples_averaged"].get<int>() * 3 / 2);
  const auto& seg = after["provenance"]["segments"];
  ASSERT_EQ(seg.size(), 2u);
  EXPECT_NEAR(seg[0]["end_strain"].get<double>(), 3.0, 1e-3);
  EXPECT_NEAR(seg[1]["start_strain"].get<double>(), 3.0, 1e-3);
  EXPECT_NEAR(seg[1]["end_strain"].get<double>(), 5.0, 1e-3);
  EXPECT_NE(bytes(dir / "config.toml").find("strain = 5"), std::string::npos);
}

TEST(Restart, StartFileIsStoredByItsAbsolutePath) {
  const Scratch dir("abs");
  fs::create_directories(dir / "first");
  // Stopped early (no picture drawn): its snapshot series holds the initial state.
  ASSERT_EQ(run_binary("run -q --set run.strain=1 --set output.snapshot_interval=1 --stop-at-step 1000 --out " +
                       (dir / "first").string())
                .exit_code,
            3);
  // Relative to the working directory, as the user typed it.
  write_file(dir / "start.toml",
             "[contact]\nB = 0.01\n[run]\ninitial = \"file\"\ninitial_file = \"first/snapshots.h5\"\n"
             "strain = 2\nwarmup_strain = 0.5\n");
  const std::string args = "run -q start.toml --out second";
  auto r = run_binary(args + " --stop-at-step 500", "cd " + dir.str() + " &&");
  ASSERT_EQ(r.exit_code, 3) << r.output;
  const std::string cfg = bytes(dir / "second" / "config.toml");
  EXPECT_NE(cfg.find("initial_file = '" + (dir / "first" / "snapshots.h5").string() + "'"), std::string::npos) << cfg;
  // Resumed from another working directory.
  r = run_binary("run -q --resume " + (dir / "second").string(), "cd / &&");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST(Restart, RecordWrittenAtStartUpSurvivesAKill) {
  const Scratch dir("record");
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = std::string(PARTFLOW_BINARY) + " run -q --set run.strain=1e5 --out " + dir.str();
    execl("/bin/sh", "sh", "-c", ("exec " + cmd + " > /dev/null 2>&1").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait (bounded) until the run has started, then kill it: long before its
  // first checkpoint (every 300 s of wall time by default).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!fs::exists(dir / "run.json") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(fs::exists(dir / "run.json"));
  EXPECT_FALSE(fs::exists(dir / "checkpoint.bin"));
  const auto record = read_json(dir / "run.json");
  ASSERT_FALSE(record.is_discarded());
  EXPECT_EQ(record["status"], "running");
  EXPECT_NE(record["segments"][0]["command_line"].get<std::string>().find("run.strain=1e5"), std::string::npos);
  EXPECT_NE(bytes(dir / "config.toml").find("strain = 100000"), std::string::npos);
  // The directory counts as holding a run; --resume explains what to do.
  auto r = run_binary("run -q --set run.strain=1 --out " + dir.str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = run_binary("run -q --resume " + dir.str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("before its first checkpoint"), std::string::npos) << r.output;
}

TEST(Restart, StopBeforeTheFirstAveragedSampleIsResumable) {
  // Stopped inside the warm-up (nothing to average yet): exit 3 with a
  // partial summary, not a failure ("map::at" before), and it resumes.
  const Scratch dir("early_stop");
  auto r = run_binary("run -q --set run.strain=1 --stop-at-step 10 --out " + dir.str());
  ASSERT_EQ(r.exit_code, 3) << r.output;
  const auto s = read_json(dir / "summary.json");
  EXPECT_FALSE(s["complete"].get<bool>());
  EXPECT_EQ(s["steps"].get<int>(), 10);
  EXPECT_EQ(read_json(dir / "run.json")["status"], "stopped");
  r = run_binary("run -q --resume " + dir.str());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST(Restart, FailedRunLeavesItsRecord) {
  const Scratch dir("failed");
  // B = 3: far too soft, a numerical blow-up.
  ASSERT_EQ(
      run_binary("run -q --set contact.B=3 --set run.strain=20 --set run.warmup_strain=1 --out " + dir.str()).exit_code,
      1);
  EXPECT_EQ(read_json(dir / "run.json")["status"], "failed");
  EXPECT_TRUE(fs::exists(dir / "config.toml"));
}

TEST(Restart, ForceStartsACleanDirectory) {
  const Scratch cfg("force_cfg"), dir("force");
  ASSERT_EQ(run_binary(small_3d(cfg) + " --out " + dir.str()).exit_code, 0);
  ASSERT_TRUE(fs::exists(dir / "snapshots.h5"));
  write_file(dir / "configuration.png", "old picture");
  write_file(dir / "notes.txt", "the user's own file");
  auto r = run_binary("run -q --force --set run.strain=2 --set run.warmup_strain=1 --out " + dir.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* gone : {"snapshots.h5", "snapshots.xmf", "snapshots.dump", "snapshots", "configuration.png"})
    EXPECT_FALSE(fs::exists(dir / gone)) << gone;
  EXPECT_EQ(bytes(dir / "notes.txt"), "the user's own file");
  const auto s = read_json(dir / "summary.json");
  EXPECT_EQ(s["provenance"]["segments"].size(), 1u);
  EXPECT_NEAR(s["derived"]["total_strain"].get<double>(), 2.0, 1e-3);
}

TEST(Restart, PolydisperseReportUsesTheDerivedStep) {
  const Scratch dir("poly");
  // p = 0.2: dt follows the lightest pair, so the step count exceeds a monodisperse estimate.
  const auto r = run_binary(
      "run --set system.polydispersity=0.2 --set run.initial=random-grow --set run.grow_strain=0.5 "
      "--set run.strain=3 --set run.warmup_strain=1 --out " +
      dir.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = read_json(dir / "summary.json");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("steps = ([0-9]+) \\(strain ([0-9.]+)\\)"))) << r.output;
  EXPECT_EQ(std::stoll(m[1]), s["steps"].get<std::int64_t>());
  EXPECT_EQ(std::stoll(m[1]), s["derived"]["total_steps"].get<std::int64_t>());
  EXPECT_NEAR(std::stod(m[2]), 3.0, 1e-3);
  const auto mono = read_json(dir / "summary.json")["derived"];
  EXPECT_LT(mono["dt"].get<double>(), mono["binary_collision_time"].get<double>() * 0.02 * 0.9);
}

TEST(Restart, ThreadsAreValidatedAndWaitPassively) {
  const Scratch dir("threads");
  for (const char* bad : {"-1", "2000", "two"}) {
    const auto r = run_binary("run -q -t " + std::string(bad) + " --out " + dir.str());
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("--threads"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("1..1024"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir.path()));
  }
  const std::string run = "run -q -t 1 --set run.strain=1 --set run.warmup_strain=0.5 --force --out " + dir.str();
  ASSERT_EQ(run_binary(run, "env -u OMP_WAIT_POLICY").exit_code, 0);
  EXPECT_EQ(read_json(dir / "summary.json")["provenance"]["omp_wait_policy"], "passive");
  ASSERT_EQ(run_binary(run, "OMP_WAIT_POLICY=active").exit_code, 0);  // the user's choice stands
  EXPECT_EQ(read_json(dir / "summary.json")["provenance"]["omp_wait_policy"], "active");
}

TEST(Restart, SummaryCsvHasTheSameColumnsForEveryModel) {
  const Scratch dir("csv");
  fs::create_directories(dir.path());
  const std::string power3d = write_file(dir / "p3.toml",
                                         "[system]\ndimension = 3\nparticles = 120\nsolid_fraction = 0.5\n"
                                         "[contact]\nmodel = \"power\"\nexponent = 1.5\nk_star = 1e4\n"
                                         "[run]\ninitial = \"random-grow\"\ngrow_strain = 0.3\nstrain = 0.6\n");
  const std::vector<std::string> cases = {"--set run.strain=1",                            // 2D linear, B
                                          "--set run.strain=1 --set contact.model=hertz "  // 2D Hertz, k*
                                          "--set contact.k_star=1e4",
                                          power3d};
  std::string first_header;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const fs::path out = dir / ("case" + std::to_string(k));
    const auto r = run_binary("run -q " + cases[k] + " --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << cases[k] << "\n" << r.output;
    std::ifstream in(out / "summary.csv");
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(row.begin(), row.end(), ','));
    EXPECT_EQ(header.rfind("complete,", 0), 0u) << header;
    EXPECT_EQ(row.rfind("true,", 0), 0u) << row;
    for (const char* col : {",config.contact.k_star,", ",config.contact.B,", ",config.contact.exponent,",
                            ",config.system.dimension,", ",derived.B,", ",stress.inertial.zz,"})
      EXPECT_NE(header.find(col), std::string::npos) << col;
    if (k == 0)
      first_header = header;
    else
      EXPECT_EQ(header, first_header) << cases[k];
  }
}

}  // namespace
