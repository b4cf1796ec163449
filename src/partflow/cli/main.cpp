// partflow command line: `partflow run`, `partflow --version`.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "partflow/cli/progress.hpp"
#include "partflow/contact/contact_parameters.hpp"
#include "partflow/io/config.hpp"
#include "partflow/io/output.hpp"
#include "partflow/sim/run_case.hpp"

namespace {

constexpr int exit_bad_input = 2;

double mean_of(const nlohmann::json& s, const char* a, const char* b, const char* c = nullptr) {
  const auto& v = c ? s[a][b][c] : s[a][b];
  return v.is_null() || v["mean"].is_null() ? NAN : v["mean"].get<double>();
}
double stderr_of(const nlohmann::json& s, const char* a, const char* b, const char* c = nullptr) {
  const auto& v = c ? s[a][b][c] : s[a][b];
  return v.is_null() || v["stderr"].is_null() ? NAN : v["stderr"].get<double>();
}

int run_command(const std::string& config_path, const std::string& out_dir, const std::vector<std::string>& sets,
                bool force, bool quiet, int threads) {
  partflow::RunConfig cfg;
  try {
    cfg = config_path.empty() ? partflow::load_config(partflow::default_config_toml(), "<built-in default>", sets)
                              : partflow::load_config_file(config_path, sets);
  } catch (const partflow::ConfigError& e) {
    std::cerr << "partflow: error: " << e.what() << "\n";
    return exit_bad_input;
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(fs::path(out_dir) / "summary.json") && !force) {
    std::cerr << "partflow: error: --out " << out_dir
              << ": the directory already holds a finished run (summary.json); choose another --out or pass --force "
                 "to overwrite it\n";
    return exit_bad_input;
  }
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    std::cerr << "partflow: error: --out " << out_dir << ": cannot create the output directory (" << ec.message()
              << ")\n";
    return exit_bad_input;
  }
#ifdef _OPENMP
  if (threads > 0) omp_set_num_threads(threads);
  else if (cfg.run.threads > 0) omp_set_num_threads(cfg.run.threads);
#endif
  if (!quiet) {
    std::cerr << "partflow " << partflow::version_string() << ": " << cfg.source << " -> " << out_dir << "\n"
              << partflow::describe_derived(cfg);
  }
  partflow::CaseResult result;
  try {
    const double dt_strain = [&] {
      const double m = cfg.system.density * (cfg.system.dimension == 2
                                                  ? partflow::particle_volume<2>(cfg.system.diameter)
                                                  : partflow::particle_volume<3>(cfg.system.diameter));
      return partflow::derive_parameters(cfg, m).dt * cfg.shear_rate;
    }();
    partflow::Progress progress(dt_strain, cfg.output.progress_interval * 5.0, quiet);
    result = partflow::run_case(cfg, out_dir, [&](std::int64_t done, std::int64_t total) { progress(done, total); });
  } catch (const partflow::ConfigError& e) {
    std::cerr << "partflow: error: " << e.what() << "\n";
    return exit_bad_input;
  } catch (const std::exception& e) {
    std::cerr << "partflow: run failed: " << e.what() << "\n";
    return 1;
  }
  const auto& s = result.summary;
  std::printf("%dD, N = %zu, solid fraction %s, B = %.4g, k_star = %.4g: %lld steps in %.2f s\n",
              cfg.system.dimension, s["particles"].get<std::size_t>(),
              cfg.system.solid_fraction ? std::to_string(*cfg.system.solid_fraction).c_str() : "from file",
              s["derived"]["B"].get<double>(), s["derived"]["k_star"].get<double>(),
              static_cast<long long>(s["steps"].get<std::int64_t>()), s["wall_time_s"].get<double>());
  std::printf("  tau_xy* = %.4g +- %.2g   tau_xx* = %.4g +- %.2g   tau_yy* = %.4g +- %.2g   (tau / rho d^2 gammadot^2)\n",
              mean_of(s, "stress", "inertial", "xy"), stderr_of(s, "stress", "inertial", "xy"),
              mean_of(s, "stress", "inertial", "xx"), stderr_of(s, "stress", "inertial", "xx"),
              mean_of(s, "stress", "inertial", "yy"), stderr_of(s, "stress", "inertial", "yy"));
  std::printf("  stress ratio tau_xy/tau_yy = %.4g +- %.2g   coordination number = %.4g +- %.2g\n",
              s["stress_ratio"]["mean"].get<double>(),
              s["stress_ratio"]["stderr"].is_null() ? NAN : s["stress_ratio"]["stderr"].get<double>(),
              s["coordination_number"]["mean"].get<double>(),
              s["coordination_number"]["stderr"].is_null() ? NAN : s["coordination_number"]["stderr"].get<double>());
  if (config_path.empty() && sets.empty())
    std::printf("  Babic, Shen & Shen (1990) Table 2 for this case (B = 0.01, C = 0.8): tau21* = 4.58, tau11* = 6.27, "
                "tau22* = 16.16, c = 0.850\n");
  std::printf("  outputs in %s/ (summary.json, summary.csv, timeseries.h5, config.toml)\n", out_dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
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
      "Exit codes: 0 done, 1 failed while running, 2 bad input (nothing was run).");
  std::string config_path, out_dir = "partflow-run";
  std::vector<std::string> sets;
  bool force = false, quiet = false;
  int threads = 0;
  run->add_option("CONFIG", config_path, "TOML configuration file (default: the built-in Babic case)");
  run->add_option("--out,-o", out_dir, "output directory (created if missing)")->capture_default_str();
  run->add_option("--set,-s", sets, "override a key: section.key=value (repeatable)");
  run->add_flag("--force", force, "overwrite an output directory that holds a finished run");
  run->add_flag("--quiet,-q", quiet, "no start-up report or progress on stderr");
  run->add_option("--threads,-t", threads, "OpenMP threads (default: run.threads, else all cores)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : exit_bad_input;
  }
  if (run->parsed()) return run_command(config_path, out_dir, sets, force, quiet, threads);
  std::cout << app.help();
  return 0;
}
