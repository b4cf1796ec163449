#include "partflow/studies/babic1990.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>
#include <tuple>

#include "partflow/io/config.hpp"
#include "partflow/io/output.hpp"
#include "partflow/io/summary_reader.hpp"
#include "partflow/run/prepare.hpp"
#include "partflow/studies/reference_table.hpp"
#include "partflow/studies/sweep_runner.hpp"
#include "partflow/studies/sweep_spec.hpp"
#include "partflow/version.hpp"

namespace partflow {
namespace {

namespace fs = std::filesystem;

struct Quantity {
  const char* paper;    // column of babic1990_tables.csv
  const char* summary;  // dotted key in summary.json
  const char* label;
};

// Babic Tables 1-3, column by column, with the summary key that measures it.
const std::vector<Quantity>& quantities() {
  static const std::vector<Quantity> q = {
      {"tau21", "stress.inertial.xy", "tau21*"},
      {"tau11", "stress.inertial.xx", "tau11*"},
      {"tau22", "stress.inertial.yy", "tau22*"},
      {"c", "coordination_number", "c"},
      {"T_t", "energy.translational", "T_t*"},
      {"T_r", "energy.rotational", "T_r*"},
      {"V", "energy.potential", "V*"},
      {"Gamma_nd", "dissipation.normal_damping", "Gamma_nd*"},
      {"Gamma_fr", "dissipation.friction_eq13", "Gamma_fr*"},  // eq 13 third term, F_s |qdot|, as the paper defines it
      {"Gamma", "dissipation.total", "Gamma*"},
      {"Omega", "mean_spin", "Omega*"},
      {"f", "collision_frequency", "f*"},
      {"c_over_ftc", "c_over_f_tc", "c/(f t_c)"},
      {"E11", "fabric.xx", "E11"},
      {"E22", "fabric.yy", "E22"},
      {"E21", "fabric.xy", "E21"},
      {"beta_s", "slip_fraction", "beta_s"},
  };
  return q;
}

const Quantity& quantity(const std::string& paper_column) {
  for (const auto& q : quantities())
    if (paper_column == q.paper) return q;
  throw std::invalid_argument("no Babic quantity " + paper_column);
}

/// The report's tables, grouped by what they measure (Babic Tables 1-3).
const std::vector<std::vector<std::string>>& report_groups() {
  static const std::vector<std::vector<std::string>> groups = {
      {"tau21", "tau11", "tau22", "c"},                      // stresses and coordination
      {"T_t", "T_r", "V", "Gamma", "Gamma_nd", "Gamma_fr"},  // energies and dissipation
      {"Omega", "f", "c_over_ftc"},                          // spin and collisions
      {"E11", "E22", "E21", "beta_s"},                       // fabric and slip
  };
  return groups;
}

std::string fmt(double x, int digits = 3) {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

/// The agreement class of a point (data/reference/babic1990_agreement.csv).
struct Agreement {
  std::string cls;  // "" when the point has no class
  double tolerance = NAN, tolerance_c = NAN;
};

Agreement agreement_of(const ReferenceTable& classes, double B, double C) {
  const auto r = classes.row_of(B, C);
  if (!r) return {};
  return {classes.text(*r, "class"), classes.at(*r, "tolerance"), classes.at(*r, "tolerance_c")};
}

/// The Table 1-3 columns beyond the stresses and c, judged at the tight
/// points by the bands of data/reference/babic1990_quantity_bands.csv.
std::string other_columns_section(const std::vector<const nlohmann::json*>& cases, const ReferenceTable& table,
                                  const ReferenceTable& classes, const ReferenceTable& bands) {
  std::ostringstream md;
  md << "### Other columns at the tight points (babic1990_quantity_bands.csv)\n\n";
  std::ostringstream judged, not_judged;
  for (std::size_t b = 0; b < bands.size(); ++b) {
    const double band = bands.at(b, "band");
    if (std::isfinite(band))
      judged << (judged.tellp() > 0 ? ", " : "") << quantity(bands.text(b, "quantity")).label << " (" << fmt(100 * band)
             << "%)";
    else
      not_judged << "- " << quantity(bands.text(b, "quantity")).label << ": " << bands.text(b, "reason") << "\n";
  }
  md << "Judged: " << judged.str()
     << ", each widened by half a unit of the table's last digit and 2 standard errors. Reported, not judged:\n\n"
     << not_judged.str() << "\n| B | C | worst column | its |ours/paper - 1| | all within? |\n|---|---|---|---|---|\n";
  for (const auto* c : cases) {
    const double B = (*c)["B"].get<double>(), C = (*c)["C"].get<double>();
    const auto r = table.row_of(B, C);
    if (!(*c)["ok"].get<bool>() || !r || agreement_of(classes, B, C).cls != "tight") continue;
    const auto& s = (*c)["summary"];
    std::string worst_column;
    double worst = -1.0;
    bool within = true;
    for (std::size_t b = 0; b < bands.size(); ++b) {
      const double band = bands.at(b, "band");
      if (!std::isfinite(band)) continue;
      const Quantity& q = quantity(bands.text(b, "quantity"));
      const double paper = table.at(*r, q.paper);
      const double ours = summary_number(s, q.summary), se = summary_stderr(s, q.summary);
      if (std::abs(ours / paper - 1.0) > worst) worst = std::abs(ours / paper - 1.0), worst_column = q.label;
      if (!babic1990_within_band(ours, se, paper, table.half_unit(*r, q.paper), band)) within = false;
    }
    md << "| " << B << " | " << fmt(C) << " | " << worst_column << " | " << fmt(100 * worst, 3) << "% | "
       << (within ? "yes" : "**no**") << " |\n";
  }
  md << "\n";
  return md.str();
}

}  // namespace

std::string babic1990_case_config(double B, double C, FrictionLimit limit, std::int64_t steps, std::uint64_t seed) {
  std::ostringstream os;
  os.precision(10);
  // Babic section 3.2 and Appendix B: N = 30, R = 1 (our d = 1: only the
  // dimensionless groups matter), hexagonal start with a fluctuation v' and
  // the linear mean profile, e = 0.8, mu = 0.5, K_s/K_n = 0.8, zeta_s = 0,
  // dt = t_c/50. The first 10% of the run is excluded from the averages.
  os << "[system]\ndimension = 2\nparticles = 30\nsolid_fraction = " << C << "\n"
     << "[contact]\nmodel = \"linear\"\nB = " << B << "\nrestitution = 0.8\nfriction = 0.5\n"
     << "tangential_stiffness_ratio = 0.8\ntangential_damping_ratio = 0.0\nfriction_limit = \"" << to_string(limit)
     << "\"\n"
     << "[shear]\nrate = 1.0\n"
     << "[run]\nsteps = " << steps << "\ninitial = \"hexagonal\"\nfluctuation = 0.5\nseed = " << seed
     << "\ndt_fraction = 0.02\n";
  // The warm-up is the first 10% of the steps, in strain (monodisperse:
  // the plan's step is the same for every particle).
  const RunConfig c = load_config(os.str(), "babic1990", {});
  os << "warmup_strain = " << 0.1 * derive_plan(c, mean_particle_mass(c)).schedule.total_strain << "\n";
  return os.str();
}

bool babic1990_within_band(double ours, double se, double paper, double rounding, double band) {
  return std::abs(ours - paper) <= band * std::abs(paper) + rounding + 2.0 * se;
}

std::string babic1990_summary_key(const std::string& paper_column) { return quantity(paper_column).summary; }

std::string default_reference_dir() { return std::string(build_info::source_dir) + "/data/reference"; }

std::string babic1990_comparison(const RunConfig& c, const nlohmann::json& summary, const std::string& reference_dir) {
  const auto& k = c.contact;
  const bool babic_setup = c.system.dimension == 2 && c.system.particles && *c.system.particles == 30 &&
                           c.system.solid_fraction && c.system.polydispersity == 0.0 &&
                           k.model == NormalModel::linear && k.stiffness_spec == StiffnessSpec::B &&
                           k.restitution == 0.8 && k.friction == 0.5 && k.tangential_stiffness_ratio == 0.8 &&
                           k.tangential_damping_ratio == 0.0;
  if (!babic_setup) return "";
  const ReferenceTable table = read_reference_table(reference_dir + "/babic1990_tables.csv");
  const double B = k.stiffness_value, C = *c.system.solid_fraction;
  const auto row = table.row_of(B, C);
  if (!row) return "";
  const int table_number = B < 0.005 ? 1 : (B < 0.05 ? 2 : 3);
  std::ostringstream os;
  char line[256];
  std::snprintf(line, sizeof line,
                "  Babic, Shen & Shen (1990) Table %d, B = %g, C = %g (their tau21 is our tau_xy, tau11 tau_xx, "
                "tau22 tau_yy):\n",
                table_number, B, C);
  os << line;
  double worst_z = 0.0, worst_rel = 0.0;
  for (const std::string col : {"tau21", "tau11", "tau22", "c"}) {
    const Quantity& q = quantity(col);
    const double ours = summary_number(summary, q.summary), se = summary_stderr(summary, q.summary);
    const double paper = table.at(*row, col);
    const double z = (ours - paper) / se;
    if (std::abs(z) > std::abs(worst_z)) worst_z = z, worst_rel = ours / paper - 1.0;
    std::snprintf(line, sizeof line, "    %-7s ours %8.4g +- %-7.2g paper %8.4g   ours/paper %.3f  (%+.1f se)\n",
                  q.label, ours, se, paper, ours / paper, z);
    os << line;
  }
  // The paper gives no error bars; its runs were as long as ours at most
  // (Tables 1-3, steps_k), so |z| < 2 means agreement within our own scatter.
  if (std::abs(worst_z) < 2.0)
    os << "  verdict: agrees with the paper within 2 standard errors of this run\n";
  else {
    std::snprintf(line, sizeof line,
                  "  verdict: differs from the paper by up to %.1f standard errors (%+.0f%%); a longer run "
                  "(--set run.strain=...) or other seeds tell whether this is scatter\n",
                  std::abs(worst_z), 100.0 * worst_rel);
    os << line;
  }
  return os.str();
}

/// The cases as one sweep file (docs/sweeps.md): the base is the first
/// case, and every case is a point of zipped axes, so that the general
/// runner (studies/sweep_runner) runs, resumes and tabulates them.
static std::string babic1990_sweep_text(
    const std::vector<std::tuple<double, double, FrictionLimit, std::int64_t>>& cases, std::uint64_t seed) {
  std::ostringstream os;
  os.precision(10);
  const auto& [B0, C0, limit0, steps0] = cases.front();
  os << "# Generated by partflow validate babic1990.\n[sweep]\nseeds = \"replicate\"\n\n";
  std::istringstream base(babic1990_case_config(B0, C0, limit0, steps0, seed));
  std::string line;
  for (; std::getline(base, line);) {
    if (!line.empty() && line.front() == '[') line = "[base." + line.substr(1);
    os << line << "\n";
  }
  const auto axis = [&](const char* key, bool first, const auto& value_of) {
    os << "\n[[axis]]\nkey = \"" << key << "\"\n";
    if (!first) os << "zip = \"contact.B\"\n";
    os << "values = [";
    for (std::size_t k = 0; k < cases.size(); ++k) os << (k ? ", " : "") << value_of(cases[k]);
    os << "]\n";
  };
  axis("contact.B", true, [](const auto& c) { return std::to_string(std::get<0>(c)); });
  axis("system.solid_fraction", false, [](const auto& c) { return std::to_string(std::get<1>(c)); });
  axis("run.steps", false, [](const auto& c) { return std::to_string(std::get<3>(c)); });
  axis("run.warmup_strain", false, [&](const auto& c) {
    const RunConfig rc = load_config(
        babic1990_case_config(std::get<0>(c), std::get<1>(c), std::get<2>(c), std::get<3>(c), seed), "babic1990", {});
    std::ostringstream v;
    v.precision(17);
    v << rc.run.warmup_strain;
    return v.str();
  });
  axis("contact.friction_limit", false,
       [](const auto& c) { return std::string("\"") + to_string(std::get<2>(c)) + "\""; });
  return os.str();
}

int run_babic1990(const Babic1990Options& o, const std::string& executable) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string ref_dir = o.reference_dir.empty() ? default_reference_dir() : o.reference_dir;
  const ReferenceTable table = read_reference_table(ref_dir + "/babic1990_tables.csv");
  fs::create_directories(o.output_dir);

  struct Job {
    double B, C;
    FrictionLimit limit;
    std::int64_t steps;
    fs::path dir;
    bool ok = false;
  };
  std::vector<Job> jobs;
  for (FrictionLimit limit : o.limits)
    for (std::size_t r = 0; r < table.size(); ++r) {
      const double B = table.at(r, "B"), C = table.at(r, "C");
      if (!o.points.empty()) {
        bool wanted = false;
        for (auto [b, c] : o.points) wanted |= std::abs(b - B) < 1e-9 && std::abs(c - C) < 1e-9;
        if (!wanted) continue;
      }
      const auto steps = static_cast<std::int64_t>(std::llround(table.at(r, "steps_k") * 1000.0 * o.length));
      jobs.push_back({B, C, limit, steps, {}});
    }
  if (jobs.empty()) {
    std::fprintf(stderr, "partflow validate: no case matches --points\n");
    return 2;
  }
  // The cases run as a sweep on the general runner: resumable, one point
  // per core, each point's configuration checked against what it ran.
  std::vector<std::tuple<double, double, FrictionLimit, std::int64_t>> cases;
  for (const auto& j : jobs) cases.emplace_back(j.B, j.C, j.limit, j.steps);
  const std::string sweep_path = (fs::path(o.output_dir) / "babic1990_sweep.toml").string();
  write_file_atomic(o.output_dir, "babic1990_sweep.toml", babic1990_sweep_text(cases, o.seed));
  SweepOptions so;
  so.sweep_path = sweep_path;
  so.out_dir = (fs::path(o.output_dir) / "sweep").string();
  so.executable = executable;
  so.jobs = o.jobs;
  so.quiet = o.quiet;
  so.rerun_changed = true;  // a case whose configuration changed (another --length) is rerun
  const int sweep_rc = run_sweep(so);
  if (sweep_rc == 2 || sweep_rc == 3) return sweep_rc;
  const SweepSpec spec = load_sweep_file(sweep_path);
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    jobs[k].dir = fs::path(so.out_dir) / "points" / spec.points[k].name;
    std::ifstream in(jobs[k].dir / "summary.json");
    const auto s = in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
    jobs[k].ok = s.is_object() && s.value("complete", false);
  }
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t parallel = o.jobs > 0 ? static_cast<std::size_t>(o.jobs) : cores;

  nlohmann::json results;
  results["partflow_version"] = version_string();
  results["git_commit"] = build_info::git_commit;
  results["length_factor"] = o.length;
  results["seed"] = o.seed;
  results["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  results["jobs"] = parallel;
  {
    const std::time_t now = std::time(nullptr);
    char buf[64];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    results["date"] = buf;
  }
  bool all_ok = true;
  for (const auto& j : jobs) {
    nlohmann::json c = {
        {"B", j.B},  {"C", j.C}, {"friction_limit", to_string(j.limit)}, {"steps", j.steps}, {"dir", j.dir.string()},
        {"ok", j.ok}};
    if (j.ok) {
      std::ifstream in(j.dir / "summary.json");
      c["summary"] = nlohmann::json::parse(in);
      c["summary"].erase("config");
      c["summary"].erase("config_toml");
    }
    all_ok &= j.ok;
    results["cases"].push_back(c);
  }
  write_file_atomic(o.output_dir, "results.json", results.dump(1) + "\n");
  const std::string report = babic1990_report(results, ref_dir);
  const std::string report_path =
      o.report_path.empty() ? (fs::path(o.output_dir) / "babic1990.md").string() : o.report_path;
  {
    const fs::path rp(report_path);
    if (rp.has_parent_path()) fs::create_directories(rp.parent_path());
    write_file_atomic(rp.has_parent_path() ? rp.parent_path().string() : ".", rp.filename().string(), report);
  }
  // Figures in the manner of Babic figs 4-12 (python3-matplotlib).
  const fs::path script = fs::path(build_info::source_dir) / "scripts" / "plot_babic1990.py";
  if (fs::exists(script)) {
    const fs::path fig_dir = fs::path(report_path).parent_path() / "figures";
    // Debian's interpreter carries python3-matplotlib; a python3 earlier on
    // PATH (pyenv, venv) may not.
    const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    const std::string cmd = python + " '" + script.string() + "' '" +
                            (fs::path(o.output_dir) / "results.json").string() + "' '" + ref_dir + "' '" +
                            fig_dir.string() + "'";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "partflow validate: figures failed: %s\n", cmd.c_str());
  }
  if (!o.quiet) std::printf("%s", report.c_str());
  return all_ok ? 0 : 1;
}

std::string babic1990_report(const nlohmann::json& results, const std::string& reference_dir) {
  const ReferenceTable table = read_reference_table(reference_dir + "/babic1990_tables.csv");
  const ReferenceTable fits = read_reference_table(reference_dir + "/babic1990_powerlaw.csv");
  const ReferenceTable classes = read_reference_table(reference_dir + "/babic1990_agreement.csv");
  auto paper_row = [&](double B, double C) -> std::ptrdiff_t {
    const auto r = table.row_of(B, C);
    return r ? static_cast<std::ptrdiff_t>(*r) : -1;
  };
  std::ostringstream md;
  md << "# Validation: Babic, Shen & Shen (1990), Tables 1-4\n\n"
     << "Generated by `partflow validate babic1990` (partflow " << results["partflow_version"].get<std::string>()
     << ", commit " << results.value("git_commit", std::string("unknown")) << ", " << results["date"].get<std::string>()
     << ", " << fmt(results["wall_time_s"].get<double>(), 4) << " s wall time with " << results["jobs"]
     << " concurrent runs). Set-up of the paper (section 3.2, Appendix B): "
     << "N = 30 disks, hexagonal start, e = 0.8 (zeta_n = 0.0709), mu = 0.5, K_s/K_n = 0.8, zeta_s = 0, dt = t_c/50. "
     << "Run length: " << results["length_factor"]
     << " x the paper's (its steps_k column); the first 10% of each run is "
     << "excluded from the averages. Each cell: ours +- standard error (block averaging), the paper's value, and "
     << "ours/paper. The paper's elastic friction limit (eq A22, `friction_limit = \"elastic\"`) and the total-force "
     << "limit (`\"total\"`) are reported side by side.\n\n";

  std::map<std::string, std::vector<const nlohmann::json*>> by_limit;
  for (const auto& c : results["cases"]) by_limit[c["friction_limit"].get<std::string>()].push_back(&c);
  for (const auto& [limit, cases] : by_limit) {
    md << "## friction_limit = \"" << limit << "\"\n\n";
    std::vector<double> Bs;
    for (const auto* c : cases)
      if (std::find(Bs.begin(), Bs.end(), (*c)["B"].get<double>()) == Bs.end()) Bs.push_back((*c)["B"].get<double>());
    for (double B : Bs) {
      md << "### B = " << B << "\n\n";
      for (const auto& group : report_groups()) {
        md << "| C | class |";
        for (const auto& q : group) md << " " << quantity(q).label << " |";
        md << "\n|---|---|";
        for (std::size_t k = 0; k < group.size(); ++k) md << "---|";
        md << "\n";
        for (const auto* c : cases) {
          if ((*c)["B"].get<double>() != B) continue;
          const double C = (*c)["C"].get<double>();
          const auto r = paper_row(B, C);
          md << "| " << fmt(C) << " | " << agreement_of(classes, B, C).cls << " |";
          for (const auto& q : group) {
            const Quantity& qu = quantity(q);
            if (!(*c)["ok"].get<bool>()) {
              md << " failed |";
              continue;
            }
            const double ours = summary_number((*c)["summary"], qu.summary),
                         se = summary_stderr((*c)["summary"], qu.summary);
            const double paper = r >= 0 ? table.at(static_cast<std::size_t>(r), qu.paper) : NAN;
            md << " " << fmt(ours) << " +- " << fmt(se, 2) << " / " << fmt(paper) << " (" << fmt(ours / paper, 3)
               << ") |";
          }
          md << "\n";
        }
        md << "\n";
      }
    }
    // Agreement with the expectations of the validation issue.
    md << "### Agreement classes (tau21*, tau11*, tau22*; c at tight points)\n\n"
       << "tight: within 5%; loose: 15%; intermittent: 40%, each widened by half a unit of the table's last digit and "
          "by 2 standard errors of our run. "
       << "Disputed points are reported, not judged.\n\n| B | C | class | worst |ours/paper - 1| | within? | energy "
          "balance (eq 17) |\n|---|---|---|---|---|---|\n";
    for (const auto* c : cases) {
      const double B = (*c)["B"].get<double>(), C = (*c)["C"].get<double>();
      const Agreement agreement = agreement_of(classes, B, C);
      const std::string& cls = agreement.cls;
      if (!(*c)["ok"].get<bool>()) continue;
      const auto& s = (*c)["summary"];
      const auto r = paper_row(B, C);
      double worst = 0.0;
      bool within = true;
      std::vector<std::string> keys = {"tau21", "tau11", "tau22"};
      if (std::isfinite(agreement.tolerance_c)) keys.push_back("c");
      for (const auto& col : keys) {
        const Quantity& q = quantity(col);
        const double paper = table.at(static_cast<std::size_t>(r), col);
        const double ours = summary_number(s, q.summary), se = summary_stderr(s, q.summary);
        const double dev = std::abs(ours / paper - 1.0);
        worst = std::max(worst, dev);
        const double tol = col == "c" ? agreement.tolerance_c : agreement.tolerance;
        if (std::isfinite(tol) &&
            !babic1990_within_band(ours, se, paper, table.half_unit(static_cast<std::size_t>(r), col), tol))
          within = false;
      }
      md << "| " << B << " | " << fmt(C) << " | " << (cls.empty() ? "-" : cls) << " | " << fmt(100 * worst, 3) << "% | "
         << (cls.empty() || cls == "disputed" ? "-" : (within ? "yes" : "**no**")) << " | "
         << fmt(100 * summary_number(s, "energy_balance_residual"), 2) << "% +- "
         << fmt(100 * summary_stderr(s, "energy_balance_residual"), 2) << "% |\n";
    }
    md << "\n";
    md << other_columns_section(cases, table, classes,
                                read_reference_table(reference_dir + "/babic1990_quantity_bands.csv"));
    // Phase change (Babic section 4): jump in c between C = 0.825 and 0.85.
    md << "### Phase change in coordination number (C = 0.825 -> 0.85)\n\n| B | c(0.825) | c(0.85) | ratio | paper "
          "ratio |\n|---|---|---|---|---|\n";
    for (double B : {0.001, 0.01, 0.0707}) {
      double lo = NAN, hi = NAN;
      for (const auto* c : cases) {
        if (!(*c)["ok"].get<bool>() || std::abs((*c)["B"].get<double>() - B) > 1e-9) continue;
        const double C = (*c)["C"].get<double>();
        if (std::abs(C - 0.825) < 1e-9) lo = summary_number((*c)["summary"], "coordination_number");
        if (std::abs(C - 0.85) < 1e-9) hi = summary_number((*c)["summary"], "coordination_number");
      }
      const auto r1 = paper_row(B, 0.825), r2 = paper_row(B, 0.85);
      if (std::isfinite(lo) && std::isfinite(hi))
        md << "| " << B << " | " << fmt(lo) << " | " << fmt(hi) << " | " << fmt(hi / lo) << " | "
           << fmt(table.at(static_cast<std::size_t>(r2), "c") / table.at(static_cast<std::size_t>(r1), "c")) << " |\n";
    }
    md << "\n";
    // Table 4: tau_ij* = a B^-n over the three B values.
    md << "### Power-law fits tau_ij* = a B^(-n) (Table 4)\n\n| C | n21 | a21 | n11 | a11 | n22 | a22 "
          "|\n|---|---|---|---|---|---|---|\n";
    for (std::size_t r = 0; r < fits.size(); ++r) {
      const double C = fits.at(r, "C");
      std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> xy;
      for (const auto* c : cases) {
        if (!(*c)["ok"].get<bool>() || std::abs((*c)["C"].get<double>() - C) > 1e-9) continue;
        for (auto [col, key] :
             {std::pair{"21", "stress.inertial.xy"}, {"11", "stress.inertial.xx"}, {"22", "stress.inertial.yy"}}) {
          xy[col].first.push_back((*c)["B"].get<double>());
          xy[col].second.push_back(summary_number((*c)["summary"], key));
        }
      }
      md << "| " << fmt(C);
      for (const char* col : {"21", "11", "22"}) {
        const auto& [x, y] = xy[col];
        if (x.size() < 2) {
          md << " | - | -";
          continue;
        }
        const auto [a, n] = fit_power_law(x, y);
        md << " | " << fmt(n) << " (" << fmt(fits.at(r, std::string("n") + col)) << ") | " << fmt(a) << " ("
           << fmt(fits.at(r, std::string("a") + col)) << ")";
      }
      md << " |\n";
    }
    md << "\n(ours, paper in parentheses)\n\n";
  }
  md << "Figures: `figures/` next to this report (tau* vs C, tau* vs B, c vs C, in the manner of Babic figs 4-12).\n";
  return md.str();
}

}  // namespace partflow
