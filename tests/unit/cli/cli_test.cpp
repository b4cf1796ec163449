// The command line as a user meets it: --help and --version, a run writing
// its outputs, and bad input refused with exit code 2 before anything runs.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "../bad_inputs.hpp"
#include "run_binary.hpp"

namespace {

using Result = partflow::test_support::BinaryResult;

Result run(const std::string& args) { return partflow::test_support::run_binary(args); }

std::filesystem::path scratch(const std::string& name) {
  // The process id keeps concurrent test runs (two checkouts) apart.
  auto p = std::filesystem::temp_directory_path() / ("partflow_cli_test_" + std::to_string(getpid()) + "_" + name);
  std::filesystem::remove_all(p);
  return p;
}

TEST(Cli, HelpTeaches) {
  const Result r = run("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("partflow run"), std::string::npos);
  const Result rr = run("run --help");
  EXPECT_EQ(rr.exit_code, 0);
  EXPECT_NE(rr.output.find("docs/config.md"), std::string::npos);
  EXPECT_NE(rr.output.find("--set"), std::string::npos);
}

TEST(Cli, Version) {
  const Result r = run("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("partflow 0."), std::string::npos);
}

TEST(Cli, RunWritesOutputsAndRefusesToOverwrite) {
  const auto dir = scratch("run");
  const Result r = run("run -q --set run.strain=3 --set run.warmup_strain=1 --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"summary.json", "summary.csv", "timeseries.h5", "config.toml"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  std::ifstream in(dir / "summary.json");
  const auto s = nlohmann::json::parse(in);
  EXPECT_TRUE(s["complete"].get<bool>());
  EXPECT_TRUE(s["stress"]["inertial"]["xy"]["mean"].is_number());
  EXPECT_TRUE(s["stress"]["elastic"]["yy"]["mean"].is_number());
  EXPECT_TRUE(s["stress_ratio"]["mean"].is_number());
  EXPECT_TRUE(s["coordination_number"]["stderr"].is_number());
  const Result again = run("run -q --set run.strain=3 --set run.warmup_strain=1 --out " + dir.string());
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.output.find("--force"), std::string::npos);
  EXPECT_EQ(run("run -q --force --set run.strain=2 --set run.warmup_strain=1 --out " + dir.string()).exit_code, 0);
}

TEST(Cli, ForceKernelKeyChoosesThePassAndSummaryRecordsIt) {
  // run.force_kernel reaches the engine: provenance says which pass ran, and
  // the two passes give the same bits for the linear law (the built-in 2D
  // case; docs/performance.md, "Same answers").
  std::map<std::string, nlohmann::json> summary;
  for (const char* kernel : {"scalar", "simd"}) {
    const auto dir = scratch(std::string("kernel-") + kernel);
    const Result r =
        run(std::string("run -q --force --set run.strain=2 --set run.warmup_strain=1 --set run.force_kernel=") +
            kernel + " --out " + dir.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in(dir / "summary.json");
    summary[kernel] = nlohmann::json::parse(in);
    const auto& p = summary[kernel]["provenance"];
    EXPECT_EQ(p["force_kernel"], kernel);
    EXPECT_EQ(p["force_pass"], kernel);
    EXPECT_TRUE(p["simd_target"].is_string() && !p["simd_target"].get<std::string>().empty());
  }
  for (const char* key : {"xy", "yy", "xx"})
    EXPECT_EQ(summary["scalar"]["stress"]["inertial"][key]["mean"], summary["simd"]["stress"]["inertial"][key]["mean"])
        << key;
}

TEST(Cli, BadInputExitsTwoWithOneMessageAndWritesNothing) {
  const auto dir = scratch("bad");
  const auto cfg = scratch("bad.toml");
  {
    std::ofstream f(cfg);
    f << "[system]\nparticles = 30\nsolid_fraction = 0.8\n[contact]\nB = 0.01\nrestitution = 1.5\n";
  }
  const Result r = run("run " + cfg.string() + " --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("contact.restitution"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1.5"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir));
  const Result missing = run("run /nonexistent/case.toml --out " + dir.string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("/nonexistent/case.toml"), std::string::npos);
  const Result unknown = run("run --set contact.restitutoin=0.5 --out " + dir.string());
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("did you mean contact.restitution"), std::string::npos) << unknown.output;
  EXPECT_EQ(run("run --no-such-flag").exit_code, 2);
}

}  // namespace

namespace {

TEST(Cli, InitialFileErrorsAreReported) {
  const auto dir = scratch("file_errors");
  std::filesystem::create_directories(dir);
  const auto cfg = dir / "case.toml", csv = dir / "start.csv";
  auto write_case = [&](const std::string& rows) {
    std::ofstream(csv) << rows;
    std::ofstream(cfg) << "[system]\nbox = [10.0, 10.0]\n[contact]\nstiffness = 1e4\n[run]\nsteps = 10\n"
                       << "initial = \"file\"\ninitial_file = \"" << csv.string() << "\"\n";
  };
  // Overlapping particles (by 40% of a diameter, beyond the default limit of
  // 0.25 for this stiffness: run.initial_max_overlap) are refused, naming both.
  write_case("x,y,vx,vy,wz,diameter\n1.0,1.0,0,0,0,1.0\n1.6,1.0,0,0,0,1.0\n");
  Result r = run("run " + cfg.string() + " --out " + (dir / "out1").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("particles 0 and 1 overlap"), std::string::npos) << r.output;
  // A missing column and a malformed number are refused with the file and line.
  write_case("x,y,vx,vy,diameter\n1.0,1.0,0,0,1.0\n3.0,1.0,0,0,1.0\n");
  r = run("run " + cfg.string() + " --out " + (dir / "out2").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no column \"wz\""), std::string::npos) << r.output;
  write_case("x,y,vx,vy,wz,diameter\n1.0,1.0,0,0,0,1.0\n3.0,one,0,0,0,1.0\n");
  r = run("run " + cfg.string() + " --out " + (dir / "out3").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(":3: value \"one\""), std::string::npos) << r.output;
  // Touching (a collision about to happen) is fine.
  write_case("x,y,vx,vy,wz,diameter\n1.0,1.0,1,0,0,1.0\n2.0,1.0,-1,0,0,1.0\n");
  r = run("run -q " + cfg.string() + " --out " + (dir / "out4").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

}  // namespace

namespace {

std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

TEST(Cli, EveryBadInputExitsTwoWithItsMessageAndWritesNothing) {
  // The same catalogue as the loader test, through the binary: exit code 2,
  // the message's parts on stderr, no output directory created.
  const auto dir = scratch("bad_catalogue");
  std::filesystem::create_directories(dir);
  int k = 0;
  for (const auto& bad : partflow::test_support::bad_inputs()) {
    std::ofstream(dir / "case.toml") << bad.text;
    const auto out = dir / ("out" + std::to_string(k++));
    std::string args = "run case.toml --out " + out.string();
    for (const auto& s : bad.sets) args += " --set " + shell_quoted(s);
    const Result r = partflow::test_support::run_binary(args, "cd " + dir.string() + " &&");
    SCOPED_TRACE(args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    for (const auto& part : bad.expected) EXPECT_NE(r.output.find(part), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

}  // namespace

namespace {

TEST(Cli, RepeatingTheDefaultCommandNeverFails) {
  // README's first command, twice in the same folder: the second run goes to
  // partflow-run-2 instead of refusing (only an explicit --out is protected).
  const auto dir = scratch("repeat");
  std::filesystem::create_directories(dir);
  const std::string cmd = "cd " + dir.string() + " && " + std::string(PARTFLOW_BINARY) +
                          " run -q --set run.strain=3 --set run.warmup_strain=1 > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "partflow-run" / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "partflow-run-2" / "summary.json"));
}

}  // namespace

namespace partflow {
namespace {

TEST(Cli, BabicValidationRunsOnTheSweepRunnerAndResumes) {
  // `partflow validate babic1990` is a sweep of the paper's cases plus the
  // comparison: one case at a tenth of the paper's length, both friction limits.
  const auto dir = scratch("validate");
  const std::string cmd = "validate babic1990 --points 0.01:0.8 --length 0.05 -q --out " + dir.string();
  const auto first = test_support::run_binary(cmd);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  std::ifstream in(dir / "results.json");
  const auto results = nlohmann::json::parse(in);
  ASSERT_EQ(results["cases"].size(), 2u);
  for (const auto& c : results["cases"]) {
    EXPECT_TRUE(c["ok"].get<bool>()) << c.dump();
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(c["dir"].get<std::string>()) / "summary.json"));
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "babic1990.md"));
  EXPECT_TRUE(std::filesystem::exists(dir / "sweep" / "sweep.csv"));
  // A rerun keeps the finished cases: the sweep log gains no new start.
  const auto count_starts = [&] {
    std::ifstream log(dir / "sweep" / "sweep.log");
    std::string line;
    int n = 0;
    while (std::getline(log, line)) n += line.find(" start ") != std::string::npos;
    return n;
  };
  const int starts = count_starts();
  EXPECT_EQ(starts, 2);
  ASSERT_EQ(test_support::run_binary(cmd).exit_code, 0);
  EXPECT_EQ(count_starts(), starts);
}

}  // namespace
}  // namespace partflow
