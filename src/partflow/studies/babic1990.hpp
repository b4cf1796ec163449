// The Babic, Shen & Shen (1990) validation: the 30 cases of Tables 1-3
// (B = 0.001, 0.01, 0.0707 x C = 0.5 ... 0.9), run with the paper's set-up,
// compared quantity by quantity with the tables, with the power-law fits
// of Table 4 and the phase change in coordination number.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "partflow/contact/tangential.hpp"
#include "partflow/io/config.hpp"

namespace partflow {

struct Babic1990Options {
  std::string output_dir = "validation-babic1990";
  std::string reference_dir;                      // holds babic1990_tables.csv, babic1990_powerlaw.csv
  std::string report_path;                        // default: output_dir/babic1990.md
  std::vector<std::pair<double, double>> points;  // (B, C); empty = all 30
  std::vector<FrictionLimit> limits = {FrictionLimit::elastic, FrictionLimit::total};
  double length = 3.0;  // run length as a multiple of the paper's (Tables 1-3, steps_k)
  int jobs = 0;         // concurrent runs; 0 = number of cores
  std::uint64_t seed = 1;
  bool quiet = false;
};

/// The configuration text of one case (Babic section 3.2 set-up).
std::string babic1990_case_config(double B, double C, FrictionLimit limit, std::int64_t steps, std::uint64_t seed);

/// Run (or resume) every case as a child process of `executable`, then
/// write results.json, the markdown report and, if python3 is available, the
/// figures. Returns 0 when every case ran, 1 otherwise.
int run_babic1990(const Babic1990Options& options, const std::string& executable);

/// The summary.json key that measures a column of Tables 1-3 ("tau21" ->
/// "stress.inertial.xy", "Gamma_fr" -> "dissipation.friction_eq13", ...);
/// throws std::invalid_argument for a column partflow does not report.
std::string babic1990_summary_key(const std::string& paper_column);

/// The agreement rule of the report and of the validation tests:
/// |ours - paper| <= band |paper| + rounding + 2 se, with `rounding` half a
/// unit of the table's last printed digit (ReferenceTable::half_unit).
bool babic1990_within_band(double ours, double se, double paper, double rounding, double band);

/// The directory of the shipped reference tables (data/reference).
std::string default_reference_dir();

/// When `c` is one of the paper's cases (2D, N = 30, linear contacts given
/// by B, e = 0.8, mu = 0.5, K_s/K_n = 0.8, zeta_s = 0, monodisperse, and
/// (B, C) a row of Tables 1-3), the lines that compare the run's summary
/// with that row, with the run's standard errors and a one-line verdict;
/// an empty string for any other configuration.
std::string babic1990_comparison(const RunConfig& c, const nlohmann::json& summary, const std::string& reference_dir);

/// Build the markdown report from the collected results (results.json).
std::string babic1990_report(const nlohmann::json& results, const std::string& reference_dir);

}  // namespace partflow
