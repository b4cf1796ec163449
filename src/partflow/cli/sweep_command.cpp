// `partflow sweep`: the command line of studies/sweep_runner (docs/sweeps.md).
#include "partflow/cli/sweep_command.hpp"

#include <unistd.h>

#include <filesystem>
#include <iostream>

#include "partflow/studies/sweep_runner.hpp"
#include "partflow/version.hpp"

namespace partflow {

SweepCommand add_sweep_command(CLI::App& app) {
  auto* sweep = app.add_subcommand("sweep", "Run a grid of cases (a sweep file) on every core or over MPI ranks");
  sweep->description(
      "Run every point of a sweep file: a base configuration plus axes over any configuration key (lists,\n"
      "linear/log ranges, cross product or zipped axes, replicate seeds); docs/sweeps.md.\n"
      "Each point is a normal run directory DIR/points/NAME; DIR/sweep.csv and DIR/sweep.h5 hold one row per\n"
      "point (parameters, every averaged observable with its standard error, complete flag, wall time).\n"
      "Rerunning skips finished points and resumes stopped ones; SIGINT/SIGTERM checkpoint every running point.\n"
      "  partflow sweep examples/sweeps/campbell2002_regimes_small.toml --list\n"
      "  partflow sweep examples/sweeps/campbell2002_regimes_small.toml --out kstar --jobs 2\n"
      "  mpirun -n 64 partflow sweep big.toml --out big          (rank 0 hands out points)\n"
      "  partflow sweep collect kstar                             (rebuild the table)\n"
      "Exit codes: 0 every point done, 1 some point failed, 2 bad input (nothing ran), 3 stopped (rerun to continue).");
  auto opts = std::make_shared<SweepOptions>();
  auto changed = std::make_shared<std::string>("refuse");
  sweep->add_option("SWEEP", opts->sweep_path, "sweep file (TOML: [sweep], [base], [[axis]])");
  sweep->add_option("--out,-o", opts->out_dir, "output directory (default: the sweep file's name without .toml)");
  sweep->add_option("--jobs,-j", opts->jobs, "points at a time (default: cores / threads; under MPI: per rank, 1)")
      ->check(CLI::PositiveNumber);
  sweep->add_option("--threads,-t", opts->threads, "threads of each point's run (default: sweep.threads, else 1)")
      ->check(CLI::PositiveNumber);
  sweep->add_flag("--list", opts->list, "print the points (name, status, seed, cost, parameters) and run nothing");
  sweep
      ->add_option("--changed", *changed,
                   "a point whose configuration changed since it ran: refuse (default, exit 2) or rerun it")
      ->check(CLI::IsMember({"refuse", "rerun"}))
      ->capture_default_str();
  sweep->add_flag("--no-wait{false}", opts->wait_others,
                  "do not wait for points another sweep process is running (job arrays)");
  sweep->add_flag("--quiet,-q", opts->quiet, "no progress on stderr");
  auto* collect = sweep->add_subcommand("collect", "Rebuild DIR/sweep.csv and DIR/sweep.h5 from the run directories");
  auto collect_dir = std::make_shared<std::string>();
  collect->add_option("DIR", *collect_dir, "sweep output directory")->required();
  return [=]() -> int {
    try {
      if (collect->parsed()) return collect_sweep(*collect_dir, opts->quiet);
      if (opts->sweep_path.empty()) {
        std::cerr << "partflow sweep: error: give a sweep file (partflow sweep --help)\n";
        return 2;
      }
      opts->rerun_changed = *changed == "rerun";
      opts->executable = std::filesystem::read_symlink("/proc/self/exe").string();
      return run_sweep(*opts);
    } catch (const std::exception& e) {  // a full disk, an unwritable directory: the points already done stay
      std::cerr << "partflow sweep: failed: " << e.what() << "\n";
      return 1;
    }
  };
}

namespace {

/// A subcommand that hands its arguments, unparsed, to `python3 -m MODULE`
/// with the source tree's python/ on PYTHONPATH.
SweepCommand python_command(CLI::App& app, const std::string& name, const std::string& module,
                            const std::string& summary, const std::string& description) {
  auto* cmd = app.add_subcommand(name, summary);
  cmd->description(description);
  cmd->prefix_command();  // everything after the name goes to the Python module as it is
  cmd->set_help_flag();
  return [cmd, module, name]() -> int {
    namespace fs = std::filesystem;
    const fs::path pkg = fs::path(build_info::source_dir) / "python";
    // Debian's interpreter carries python3-numpy/-h5py/-scipy/-matplotlib; one earlier on PATH may not.
    const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    std::vector<std::string> argv = {python, "-m", module};
    for (const auto& e : cmd->remaining()) argv.push_back(e);
    const char* old = std::getenv("PYTHONPATH");
    const std::string path = pkg.string() + (old && *old ? ":" + std::string(old) : "");
    setenv("PYTHONPATH", path.c_str(), 1);
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    execvp(cargv[0], cargv.data());
    std::cerr << "partflow " << name << ": cannot run " << python
              << " (apt-get install python3-numpy python3-h5py python3-scipy python3-matplotlib)\n";
    return 1;
  };
}

}  // namespace

SweepCommand add_analyze_command(CLI::App& app) {
  return python_command(
      app, "analyze", "partflow.analyze",
      "Scaling exponents, regimes (Campbell 2002) and power-law fits of a sweep table (python3, SciPy)",
      "Runs python/partflow/analyze.py (Debian's python3 with numpy, h5py, scipy) on a sweep directory:\n"
      "per point the local slope of log tau* against log k* at fixed solid fraction, the exponent n of\n"
      "sigma ~ gammadot^n with its standard error, the regime of Campbell (2002) section 4 and t_c/T_bc;\n"
      "per solid fraction the weighted power-law fit tau* = a x^(-n) with its 95% interval and chi2.\n"
      "  partflow analyze kstar\n"
      "  partflow analyze babic --x contact.B --at system.solid_fraction   (Babic Table 4)");
}

SweepCommand add_plot_command(CLI::App& app) {
  return python_command(
      app, "plot", "partflow.plot", "Figures of a sweep table (python3, matplotlib): curves, error bars, regime maps",
      "Runs python/partflow/plot.py on a sweep directory: any column against any other, one curve per value\n"
      "of a third, error bars from the standard errors, log axes where the values span a factor 30; or the\n"
      "regime map (solid fraction against k*, coloured by regime, t_c/T_bc at each point). PNG or PDF.\n"
      "  partflow plot kstar --y stress.inertial.xy --x derived.k_star --curves system.solid_fraction\n"
      "  partflow plot kstar --regime-map --out regimes.pdf");
}

}  // namespace partflow
