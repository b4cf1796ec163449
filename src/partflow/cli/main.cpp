// partflow command line: `partflow run`, `partflow --version`.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "partflow/cli/dns_command.hpp"
#include "partflow/cli/progress.hpp"
#include "partflow/cli/sweep_command.hpp"
#include "partflow/io/config.hpp"
#include "partflow/io/config_keys.hpp"
#include "partflow/io/output.hpp"
#include "partflow/io/summary_reader.hpp"
#include "partflow/run/prepare.hpp"
#include "partflow/run/run_case.hpp"
#include "partflow/studies/babic1990.hpp"
#include "partflow/version.hpp"

namespace {

constexpr int exit_bad_input = 2;

/// SIGINT/SIGTERM: finish the step, checkpoint, write a partial summary, exit.
volatile std::sig_atomic_t interrupted = 0;
extern "C" void on_signal(int) { interrupted = 1; }

constexpr int exit_stopped = 3;  // stopped before the end; `partflow run --resume DIR` continues

struct RunOptions {
  std::string config_path, out_dir = "partflow-run", resume_dir;
  std::vector<std::string> sets;
  bool force = false, quiet = false, out_given = false;
  int threads = 0;
  std::int64_t stop_at_step = 0;
  std::string command_line;  // provenance in summary.json
};

int run_command(RunOptions o) {
  namespace fs = std::filesystem;
  const bool resume = !o.resume_dir.empty();
  if (resume) o.out_dir = o.resume_dir;
  partflow::RunConfig cfg;
  partflow::RunControl control;
  const auto holds_run = [](const fs::path& d) {
    return fs::exists(d / "summary.json") || fs::exists(partflow::checkpoint_path(d.string())) ||
           fs::exists(d / "run.json");
  };
  try {
    if (resume) {
      if (!o.config_path.empty())
        throw partflow::ConfigError("--resume " + o.out_dir +
                                    ": continues with the configuration stored in the "
                                    "checkpoint; give no CONFIG with it");
      // --set with --resume extends the run: only the run length may change.
      for (const std::string& set : o.sets) {
        const std::string key = set.substr(0, set.find('='));
        if (key != "run.strain" && key != "run.steps")
          throw partflow::ConfigError("--resume " + o.out_dir + ": --set " + set +
                                      ": only run.strain or run.steps may be given with --resume (to extend the "
                                      "run); the rest of the configuration is the checkpoint's");
      }
      if (!fs::exists(partflow::checkpoint_path(o.out_dir))) {
        if (fs::exists(fs::path(o.out_dir) / "run.json"))
          throw partflow::ConfigError("--resume " + o.out_dir +
                                      ": the run there stopped before its first checkpoint (see run.json); start it "
                                      "again with --force --out " +
                                      o.out_dir + " and the same configuration (config.toml)");
        throw partflow::ConfigError("--resume " + o.out_dir +
                                    ": no checkpoint.bin there (was the run started with this "
                                    "--out?)");
      }
      std::ifstream in(fs::path(o.out_dir) / "summary.json");
      if (in && nlohmann::json::parse(in, nullptr, false).value("complete", false) && o.sets.empty())
        throw partflow::ConfigError("--resume " + o.out_dir +
                                    ": the run there is already complete (summary.json); to extend it give a "
                                    "longer run, e.g. --resume " +
                                    o.out_dir + " --set run.strain=...");
      control.checkpoint_config = partflow::checkpoint_config(o.out_dir);
      cfg = partflow::load_config(control.checkpoint_config, partflow::checkpoint_path(o.out_dir), o.sets);
    } else {
      cfg = o.config_path.empty() ? partflow::load_config(partflow::default_config_toml(), "<built-in default>", o.sets)
                                  : partflow::load_config_file(o.config_path, o.sets);
      // The start file by its absolute path, so that config.toml and the
      // checkpoint (--resume) find it from any working directory.
      if (!cfg.run.initial_file.empty() && fs::path(cfg.run.initial_file).is_relative()) {
        cfg.run.initial_file = fs::absolute(cfg.run.initial_file).lexically_normal().string();
        cfg.resolved_toml = partflow::config_keys::resolved_toml(cfg);
      }
    }
  } catch (const partflow::ConfigError& e) {
    std::cerr << "partflow: error: " << e.what() << "\n";
    return exit_bad_input;
  } catch (const std::exception& e) {
    std::cerr << "partflow: error: --resume " << o.out_dir << ": " << e.what() << "\n";
    return exit_bad_input;
  }
  // Without --out, a fresh directory partflow-run, partflow-run-2, ... so
  // that repeating a command never trips over an earlier result.
  if (!resume && !o.out_given && !o.force) {
    const std::string base = o.out_dir;
    for (int k = 2; holds_run(o.out_dir); ++k) o.out_dir = base + "-" + std::to_string(k);
  }
  const std::string& out_dir = o.out_dir;
  std::error_code ec;
  if (!resume && !o.force) {
    if (holds_run(out_dir)) {
      std::cerr << "partflow: error: --out " << out_dir
                << ": the directory already holds a run (summary.json, checkpoint.bin or run.json); choose another "
                   "--out, pass --resume "
                << out_dir << " to continue an unfinished one, or --force to overwrite it\n";
      return exit_bad_input;
    }
  }
  // --force: a clean start. What partflow wrote there is removed (snapshots
  // and picture included); other files are left alone (docs/reliability.md).
  if (!resume && o.force && fs::is_directory(out_dir)) partflow::remove_run_outputs(out_dir);
  const bool quiet = o.quiet;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    std::cerr << "partflow: error: --out " << out_dir << ": cannot create the output directory (" << ec.message()
              << ")\n";
    return exit_bad_input;
  }
#ifdef _OPENMP
  if (o.threads > 0)
    omp_set_num_threads(o.threads);
  else if (cfg.run.threads > 0)
    omp_set_num_threads(cfg.run.threads);
#endif
  partflow::CaseResult result;
  try {
    // The start-up report and the progress line use the run's own derived
    // record, made once from the actual particles (run/prepare).
    std::optional<partflow::Progress> progress;
    const auto on_start = [&](const partflow::RunPlan& plan) {
      if (!quiet)
        std::cerr << "partflow " << partflow::version_string() << ": " << cfg.source << " -> " << out_dir << "\n"
                  << partflow::describe(cfg, plan);
      progress.emplace(plan.engine.dt * plan.schedule.shear_rate, cfg.output.progress_interval * 5.0, quiet);
    };
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    control.resume = resume;
    control.stop_at_step = o.stop_at_step;
    control.interrupted = &interrupted;
    control.command_line = o.command_line;
    result = partflow::run_case(
        cfg, out_dir, [&](std::int64_t done, std::int64_t total) { (*progress)(done, total); }, control, on_start);
  } catch (const partflow::ConfigError& e) {
    std::cerr << "partflow: error: " << e.what() << "\n";
    return exit_bad_input;
  } catch (const std::exception& e) {
    std::cerr << "partflow: run failed: " << e.what() << "\n";
    return 1;
  }
  const auto& s = result.summary;
  if (!result.complete) {
    std::fprintf(
        stderr, "partflow: stopped at step %lld of %lld; checkpoint written. Continue with: partflow run --resume %s\n",
        static_cast<long long>(s["steps"].get<std::int64_t>()),
        static_cast<long long>(s["derived"]["total_steps"].get<std::int64_t>()), out_dir.c_str());
    return exit_stopped;
  }
  std::printf("%dD, N = %zu, solid fraction %s, B = %.4g, k_star = %.4g: %lld steps in %.2f s\n", cfg.system.dimension,
              s["particles"].get<std::size_t>(),
              cfg.system.solid_fraction ? std::to_string(*cfg.system.solid_fraction).c_str() : "from file",
              s["derived"]["B"].get<double>(), s["derived"]["k_star"].get<double>(),
              static_cast<long long>(s["steps"].get<std::int64_t>()), s["wall_time_s"].get<double>());
  std::printf(
      "  tau_xy* = %.4g +- %.2g   tau_xx* = %.4g +- %.2g   tau_yy* = %.4g +- %.2g   (tau / rho d^2 gammadot^2)\n",
      partflow::summary_number(s, "stress.inertial.xy"), partflow::summary_stderr(s, "stress.inertial.xy"),
      partflow::summary_number(s, "stress.inertial.xx"), partflow::summary_stderr(s, "stress.inertial.xx"),
      partflow::summary_number(s, "stress.inertial.yy"), partflow::summary_stderr(s, "stress.inertial.yy"));
  std::printf("  stress ratio tau_xy/tau_yy = %.4g +- %.2g   coordination number = %.4g +- %.2g\n",
              partflow::summary_number(s, "stress_ratio"), partflow::summary_stderr(s, "stress_ratio"),
              partflow::summary_number(s, "coordination_number"), partflow::summary_stderr(s, "coordination_number"));
  if (const auto& short_ones = s["too_short"]; short_ones.is_array() && !short_ones.empty()) {
    std::string names;
    for (std::size_t k = 0; k < short_ones.size() && k < 6; ++k)
      names += (k ? ", " : "") + short_ones[k].get<std::string>();
    if (short_ones.size() > 6) names += ", ...";
    std::fprintf(stderr,
                 "partflow: warning: the run is too short for the correlation time of %zu quantities (%s): fewer "
                 "than 10 independent samples, so their error bars are lower bounds; run longer (summary.json: "
                 "too_short, correlation_time)\n",
                 short_ones.size(), names.c_str());
  }
  // The paper's row, read from data/reference, whenever this run is one of its cases.
  try {
    std::printf("%s", partflow::babic1990_comparison(cfg, s, partflow::default_reference_dir()).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "partflow: no paper comparison: %s\n", e.what());
  }
  std::printf("  outputs in %s/ (summary.json, summary.csv, timeseries.h5, config.toml)\n", out_dir.c_str());
  // 2D runs with snapshots also get a picture of the last configuration with
  // its contact forces (Babic fig 17 style), where Debian's matplotlib is.
  const fs::path script = fs::path(partflow::build_info::source_dir) / "scripts" / "plot_configuration.py";
  if (cfg.system.dimension == 2 && fs::exists(fs::path(out_dir) / "snapshots.h5") && fs::exists(script) &&
      fs::exists("/usr/bin/python3")) {
    const std::string png = (fs::path(out_dir) / "configuration.png").string();
    const std::string cmd =
        "/usr/bin/python3 '" + script.string() + "' '" + out_dir + "' -o '" + png + "' > /dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) std::printf("  configuration picture: %s\n", png.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Passive OpenMP waiting unless the user chose (docs/reliability.md): a
  // spinning barrier on a machine whose cores are busy made 2 threads 3x
  // slower than one (N = 5000 on 2 busy cores: 1 thread 1.6 s, 2 spinning
  // 4.9 s, 2 passive 1.3 s). The OpenMP runtime reads OMP_WAIT_POLICY when it
  // is loaded, before main, so partflow re-executes itself once with it set;
  // if that fails it goes on with the runtime's default.
  if (!std::getenv("OMP_WAIT_POLICY")) {
    ::setenv("OMP_WAIT_POLICY", "passive", 1);
    ::execv("/proc/self/exe", argv);
    ::unsetenv("OMP_WAIT_POLICY");  // not re-executed: the runtime waits as it was loaded (summary.json says so)
  }
  CLI::App app{
      "partflow: homogeneous simple-shear DEM of disks (2D) and spheres (3D) with Lees-Edwards images.\n"
      "Measures stresses and structure in the scalings of Babic, Shen & Shen (1990) and Campbell (2002).\n\n"
      "  partflow run                       the built-in default (Babic 1990, B = 0.01, C = 0.8), seconds\n"
      "  partflow run case.toml --out dir   a configured case (keys: docs/config.md)\n"
      "  partflow run --set contact.B=0.001 --set system.solid_fraction=0.7\n",
      "partflow"};
  app.set_version_flag("--version", std::string("partflow ") + partflow::version_string());
  app.require_subcommand(0, 1);

  auto* run = app.add_subcommand("run", "Run one shear case and write summary.json, summary.csv and timeseries.h5");
  run->description(
      "Run one simple-shear case.\n"
      "Without CONFIG runs the built-in default, a 2D case of Babic et al. (1990) (N = 30, C = 0.8, B = 0.01,\n"
      "e = 0.8, mu = 0.5), which finishes in seconds. Every key of CONFIG (TOML) is documented in docs/config.md;\n"
      "--set overrides any of them, e.g. --set contact.k_star=1e5 --set run.strain=50.\n"
      "Results: DIR/summary.json (time averages with standard errors; docs/outputs.md), DIR/summary.csv,\n"
      "DIR/timeseries.h5 (every sample and the cumulative averages of Babic eq 16), DIR/config.toml (resolved).\n"
      "SIGINT/SIGTERM (Ctrl-C, a batch system's kill) checkpoint and stop; `partflow run --resume DIR` continues.\n"
      "Exit codes: 0 done, 1 failed while running, 2 bad input (nothing was run), 3 stopped early (resumable).");
  RunOptions ro;
  for (int a = 0; a < argc; ++a) ro.command_line += (a ? " " : "") + std::string(argv[a]);
  run->add_option("CONFIG", ro.config_path, "TOML configuration file (default: the built-in Babic case)");
  auto* out_option = run->add_option("--out,-o", ro.out_dir,
                                     "output directory (created if missing; without --out: partflow-run, or "
                                     "partflow-run-2, ... if that holds a run)");
  run->add_option("--set,-s", ro.sets, "override a key: section.key=value (repeatable)");
  run->add_option("--resume", ro.resume_dir,
                  "continue the stopped or killed run in DIR from its last checkpoint (same build and threads: "
                  "bit-identical to an uninterrupted run); with --set run.strain=S (or run.steps) a finished run "
                  "is extended");
  run->add_flag("--force", ro.force,
                "start clean in an output directory that holds another run: what partflow wrote there is removed, "
                "other files are kept");
  run->add_flag("--quiet,-q", ro.quiet, "no start-up report or progress on stderr");
  run->add_option("--threads,-t", ro.threads, "OpenMP threads, 0 or 1..1024 (default: run.threads, else all cores)")
      ->check(CLI::Validator(
          [](const std::string& v) -> std::string {
            // As run.threads (io/config_keys.cpp): 0 = all cores, else 1..1024.
            std::size_t used = 0;
            long n = -1;
            try {
              n = std::stol(v, &used);
            } catch (const std::exception&) {
              used = 0;
            }
            if (used != v.size() || n < 0 || n > 1024)
              return "value " + v + " is out of range: 0 (all cores, or OMP_NUM_THREADS) or 1..1024";
            return "";
          },
          "0..1024", "threads"));
  run->add_option("--stop-at-step", ro.stop_at_step, "checkpoint and stop after this step, as an interruption would")
      ->group("");

  auto* config = app.add_subcommand("config", "Show the configuration keys: partflow config --keys");
  bool list_keys = false;
  config->add_flag("--keys", list_keys, "list every key with its type, default, units, allowed values and help")
      ->required();

  auto* validate = app.add_subcommand("validate", "Reproduce a paper's tables and compare (docs/validation/)");
  validate->require_subcommand(1);
  auto* babic = validate->add_subcommand(
      "babic1990", "Babic, Shen & Shen (1990) Tables 1-4: 30 cases of 2D shear, N = 30, compared with the paper");
  babic->description(
      "Run the 30 cases of Babic et al. (1990) Tables 1-3 (B = 0.001, 0.01, 0.0707 x C = 0.5 ... 0.9) with the\n"
      "paper's set-up, each as a child `partflow run`, in parallel over the cores, and compare every tabulated\n"
      "quantity with the paper (ratio and standard error), the Table 4 power-law fits and the phase change.\n"
      "Finished cases are kept: rerunning resumes. Writes DIR/results.json, the report (markdown) and figures.\n"
      "  partflow validate babic1990 --report docs/validation/babic1990.md\n"
      "  partflow validate babic1990 --points 0.0707:0.5,0.01:0.8 --length 1 --limit total");
  partflow::Babic1990Options bopt;
  std::string points_text, limit_text = "both";
  babic->add_option("--out,-o", bopt.output_dir, "directory for the cases and results.json")->capture_default_str();
  babic->add_option("--report", bopt.report_path, "where to write the markdown report (default DIR/babic1990.md)");
  babic->add_option("--points", points_text,
                    "subset of cases as B:C pairs, e.g. 0.0707:0.5,0.01:0.8 (default: all 30)");
  babic->add_option("--limit", limit_text, "friction limit(s) to run: elastic (the paper's eq A22), total, or both")
      ->check(CLI::IsMember({"elastic", "total", "both"}))
      ->capture_default_str();
  babic->add_option("--length", bopt.length, "run length as a multiple of the paper's")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  babic->add_option("--jobs,-j", bopt.jobs, "concurrent runs (default: number of cores)");
  babic->add_option("--seed", bopt.seed, "random seed of every case")->capture_default_str();
  babic->add_option("--reference", bopt.reference_dir, "folder with babic1990_tables.csv and babic1990_powerlaw.csv");
  babic->add_flag("--quiet,-q", bopt.quiet, "no progress on stderr and no report on stdout");

  const auto dns = partflow::add_dns_command(app);  // `partflow dns` (src/partflow/dns/)
  const auto sweep_command = partflow::add_sweep_command(app);
  const auto analyze_command = partflow::add_analyze_command(app);
  const auto plot_command = partflow::add_plot_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : exit_bad_input;
  }
  if (dns.parsed()) return dns.run();
  if (run->parsed()) {
    ro.out_given = out_option->count() > 0;
    return run_command(ro);
  }
  if (config->parsed()) return partflow::print_config_keys(std::cout), 0;
  if (app.got_subcommand("sweep")) return sweep_command();
  if (app.got_subcommand("analyze")) return analyze_command();
  if (app.got_subcommand("plot")) return plot_command();
  if (babic->parsed()) {
    if (limit_text == "elastic") bopt.limits = {partflow::FrictionLimit::elastic};
    if (limit_text == "total") bopt.limits = {partflow::FrictionLimit::total};
    std::stringstream ss(points_text);
    std::string item;
    while (std::getline(ss, item, ',')) {
      const auto colon = item.find(':');
      try {
        if (colon == std::string::npos) throw std::invalid_argument(item);
        bopt.points.emplace_back(std::stod(item.substr(0, colon)), std::stod(item.substr(colon + 1)));
      } catch (const std::exception&) {
        std::cerr << "partflow: error: --points: \"" << item << "\" is not B:C, e.g. 0.0707:0.5\n";
        return exit_bad_input;
      }
    }
    try {
      return partflow::run_babic1990(bopt, std::filesystem::read_symlink("/proc/self/exe").string());
    } catch (const std::exception& e) {
      std::cerr << "partflow validate: " << e.what() << "\n";
      return 1;
    }
  }
  std::cout << app.help();
  return 0;
}
