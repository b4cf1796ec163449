// Reliability of real runs (docs/reliability.md): checkpoint and resume are
// bit-identical to an uninterrupted run; SIGTERM stops cleanly and
// resumably; SIGKILL at random moments never corrupts what was written and
// the run still finishes bit-identically; numerical blow-ups stop with a
// diagnosis; threaded runs are reproducible.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <utility>

#include "run_binary.hpp"

namespace {

namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  // The process id keeps concurrent test runs (two checkouts) apart.
  auto p = fs::temp_directory_path() / ("partflow_reliability_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(p);
  return p;
}

int run(const std::string& args, std::string* output = nullptr, const std::string& env = "") {
  const auto r = partflow::test_support::run_binary(args, env);
  if (output) *output = r.output;
  return r.exit_code;
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

nlohmann::json summary_without_timing(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  auto s = nlohmann::json::parse(in);
  for (const char* k : {"wall_time_s", "resumed", "threads", "provenance"}) s.erase(k);
  return s;
}

/// A 3D random-grow case in a config file (the built-in default is 2D with B given).
std::string config_3d(int particles, const std::string& run_keys) {
  const auto path = fs::temp_directory_path() /
                    ("partflow_reliability_" + std::to_string(getpid()) + "_3d_" + std::to_string(particles) + ".toml");
  std::ofstream f(path);
  f << "[system]\ndimension = 3\nparticles = " << particles << "\nsolid_fraction = 0.6\n"
    << "[contact]\nk_star = 1e4\nrestitution = 0.7\n"
    << "[run]\ninitial = \"random-grow\"\n"
    << run_keys;
  return path.string();
}

const std::string small_2d = "--set run.strain=20 --set run.warmup_strain=2";
std::string small_3d() { return config_3d(200, "grow_strain = 0.5\nstrain = 2.0\nwarmup_strain = 1.0\n"); }

TEST(Reliability, ResumeIsBitIdentical) {
  // The third case renumbers the particles at every list build (spatial
  // sorting, on by default only for N >= 4096).
  for (const std::string& args : {small_2d, small_3d(), small_3d() + " --set neighbor.sort_above=0"}) {
    const auto a = fresh("full"), b = fresh("split");
    ASSERT_EQ(run("run -q " + args + " --out " + a.string()), 0);
    // Stop half-way as an interruption would, then resume.
    std::string out;
    ASSERT_EQ(run("run -q " + args + " --stop-at-step 2500 --out " + b.string(), &out), 3) << out;
    {
      std::ifstream in(b / "summary.json");
      EXPECT_FALSE(nlohmann::json::parse(in)["complete"].get<bool>());  // an interrupted run says so
    }
    ASSERT_EQ(run("run -q --resume " + b.string(), &out), 0) << out;
    EXPECT_EQ(bytes(a / "checkpoint.bin"), bytes(b / "checkpoint.bin")) << "final states differ";
    EXPECT_EQ(summary_without_timing(a), summary_without_timing(b));
    // A finished run is not resumed, and its directory is not overwritten by accident.
    EXPECT_EQ(run("run -q --resume " + a.string(), &out), 2);
    EXPECT_NE(out.find("already complete"), std::string::npos);
    EXPECT_EQ(run("run -q " + args + " --out " + a.string()), 2);
  }
}

pid_t start(const std::string& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = std::string(PARTFLOW_BINARY) + " " + args + " > /dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

/// The identity of a file's current version (an atomic rename gives a new inode), or none.
std::pair<ino_t, std::int64_t> version_of(const fs::path& p) {
  struct stat st {};
  if (stat(p.c_str(), &st) != 0) return {0, 0};
  return {st.st_ino, static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
}

/// Waits (polling every 2 ms, at most `timeout`) until `file` has a version other than `before`.
/// Returns false if the process `pid` exited first (its status in *status) or the time ran out.
bool wait_for_new_version(const fs::path& file, std::pair<ino_t, std::int64_t> before, pid_t pid, int* status,
                          std::chrono::seconds timeout = std::chrono::seconds(120)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto now = version_of(file);
    if (now.first != 0 && now != before) return true;
    if (waitpid(pid, status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

/// waitpid with a bound: SIGKILL and -1 if the process is still running after `timeout`.
int wait_bounded(pid_t pid, std::chrono::seconds timeout = std::chrono::seconds(120)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

TEST(Reliability, SigtermStopsCleanlyAndResumes) {
  // SIGTERM once the run is in its step loop (its first checkpoint, written
  // 0.05 s of wall time in, is there: the handlers are installed), never at
  // a fixed time that a slow or fast machine would miss. The run is far too
  // long to end first (2000 strain: tens of seconds).
  const auto dir = fresh("sigterm");
  const std::string args = "--set run.strain=2000 --set run.warmup_strain=2 --set output.checkpoint_interval=0.05";
  const pid_t pid = start("run -q " + args + " --out " + dir.string());
  int status = 0;
  ASSERT_TRUE(wait_for_new_version(dir / "checkpoint.bin", {0, 0}, pid, &status)) << "no checkpoint written";
  kill(pid, SIGTERM);
  status = wait_bounded(pid);
  ASSERT_TRUE(WIFEXITED(status)) << "not stopped cleanly by SIGTERM (status " << status << ")";
  EXPECT_EQ(WEXITSTATUS(status), 3);
  std::int64_t steps = 0;
  {
    std::ifstream in(dir / "summary.json");
    ASSERT_TRUE(in.good());
    const auto s = nlohmann::json::parse(in);
    EXPECT_FALSE(s["complete"].get<bool>());
    steps = s["steps"].get<std::int64_t>();
  }
  EXPECT_TRUE(fs::exists(dir / "checkpoint.bin"));
  // It resumes from the step it stopped at (stopped again 1000 steps later).
  std::string out;
  ASSERT_EQ(run("run -q --resume " + dir.string() + " --stop-at-step " + std::to_string(steps + 1000), &out), 3) << out;
  std::ifstream in(dir / "summary.json");
  EXPECT_EQ(nlohmann::json::parse(in)["steps"].get<std::int64_t>(), steps + 1000);
}

TEST(Reliability, SigkillAtRandomMomentsLosesNothing) {
  // Exactly `kills` SIGKILLs at random moments (during steps, checkpoint
  // writes, output writes): each one after the run (or its resumption) has
  // written a new checkpoint, plus a random 0-30 ms. Checkpoints come every
  // 5 strain (not by wall time), so every attempt advances the run by at
  // least 5 of its 200 strain, whatever the speed of the machine, and the
  // run cannot finish before the last kill. After each kill every file
  // present must be complete, and resuming until done must reproduce the
  // uninterrupted run exactly.
  const std::string args = small_2d +
                           " --set run.strain=200 --set output.checkpoint_strain=5"
                           " --set output.checkpoint_interval=0";
  const auto reference = fresh("kill_reference"), dir = fresh("kill");
  ASSERT_EQ(run("run -q " + args + " --out " + reference.string()), 0);
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> jitter_ms(0, 30);
  constexpr int kills = 6;
  for (int k = 0; k < kills; ++k) {
    const auto before = version_of(dir / "checkpoint.bin");
    const pid_t pid = start(k == 0 ? "run -q " + args + " --out " + dir.string() : "run -q --resume " + dir.string());
    int status = 0;
    ASSERT_TRUE(wait_for_new_version(dir / "checkpoint.bin", before, pid, &status))
        << "kill " << k << ": no new checkpoint (exit status " << status << ")";
    std::this_thread::sleep_for(std::chrono::milliseconds(jitter_ms(rng)));
    ASSERT_EQ(kill(pid, SIGKILL), 0);
    status = wait_bounded(pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << "kill " << k << ": the run ended before the kill (status " << status << ")";
    // Whatever exists is whole: a checkpoint that resumes, a summary that parses.
    if (fs::exists(dir / "summary.json")) {
      std::ifstream in(dir / "summary.json");
      EXPECT_FALSE(nlohmann::json::parse(in, nullptr, false).is_discarded());
    }
  }
  std::string out;
  ASSERT_EQ(run("run -q --resume " + dir.string(), &out), 0) << out;
  EXPECT_EQ(bytes(reference / "checkpoint.bin"), bytes(dir / "checkpoint.bin"));
  EXPECT_EQ(summary_without_timing(reference), summary_without_timing(dir));
}

TEST(Reliability, BlowUpIsDiagnosed) {
  // A contact far too soft for the shear rate (B = 3): particles pass
  // through each other; the run must stop and say why.
  const auto dir = fresh("blowup");
  std::string out;
  EXPECT_EQ(run("run -q --set contact.B=3 --set run.strain=20 --set run.warmup_strain=1 --out " + dir.string(), &out),
            1);
  EXPECT_NE(out.find("blow-up"), std::string::npos) << out;
  EXPECT_NE(out.find("dt_fraction"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(dir / "diagnostic" / "snapshots.h5"));
}

TEST(Reliability, ThreadedRunsAreReproducible) {
  // Large enough for the parallel loops (> 2048 particles, > 8192 pairs).
  // Each thread adds the forces of its own particles in a fixed order, so
  // two runs with the same thread count are byte-identical.
  const std::string args = config_3d(2500, "grow_strain = 0.2\nsteps = 1500\nwarmup_strain = 0.2\n");
  // Passive waiting: ctest runs tests side by side on two cores, and
  // spinning OpenMP barriers on an oversubscribed machine are 40x slower.
  const std::string env = "OMP_WAIT_POLICY=passive";
  const auto one = fresh("t1"), two = fresh("t2"), again = fresh("t2b");
  ASSERT_EQ(run("run -q --threads 1 " + args + " --out " + one.string(), nullptr, env), 0);
  ASSERT_EQ(run("run -q --threads 2 " + args + " --out " + two.string(), nullptr, env), 0);
  ASSERT_EQ(run("run -q --threads 2 " + args + " --out " + again.string(), nullptr, env), 0);
  EXPECT_EQ(bytes(two / "checkpoint.bin"), bytes(again / "checkpoint.bin"));
  // The same with spatial sorting (on by default only for N >= 4096).
  const auto sorted = fresh("t2s"), sorted_again = fresh("t2sb");
  const std::string sort = " --set neighbor.sort_above=0";
  ASSERT_EQ(run("run -q --threads 2 " + args + sort + " --out " + sorted.string(), nullptr, env), 0);
  ASSERT_EQ(run("run -q --threads 2 " + args + sort + " --out " + sorted_again.string(), nullptr, env), 0);
  EXPECT_EQ(bytes(sorted / "checkpoint.bin"), bytes(sorted_again / "checkpoint.bin"));
  // A different thread count adds the same pair forces in another order:
  // round-off differences that the chaotic dynamics amplify, so the
  // trajectories part, but the stresses must agree within their errors.
  // 4 combined standard errors: a false alarm once in ~16000 runs if the
  // two were independent samples (they are closer than that).
  const auto a = summary_without_timing(one), b = summary_without_timing(two);
  for (const char* component : {"xy", "yy"}) {
    const auto& sa = a["stress"]["inertial"][component];
    const auto& sb = b["stress"]["inertial"][component];
    const double se = std::hypot(sa["stderr"].get<double>(), sb["stderr"].get<double>());
    EXPECT_NEAR(sa["mean"].get<double>(), sb["mean"].get<double>(), 4.0 * se) << component;
  }
}

}  // namespace
