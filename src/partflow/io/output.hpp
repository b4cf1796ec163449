// io/output owns the files a run writes: summary.json (the interface other
// tools rely on: docs/outputs.md), summary.csv, timeseries.h5 and the
// resolved config. Every file is written to a temporary name and renamed,
// so a reader never sees half a file.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "partflow/io/config.hpp"
#include "partflow/measure/distributions.hpp"
#include "partflow/measure/spectrum.hpp"
#include "partflow/measure/summary.hpp"
#include "partflow/measure/time_series.hpp"
#include "partflow/sim/run_plan.hpp"

namespace partflow {

struct RunInfo {
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  int threads = 1;
  std::size_t particles = 0;
  std::vector<double> box;
  bool complete = true;
  std::size_t neighbor_builds = 0;
  double solid_fraction = 0.0;  // of the particles actually run (final sizes), also for file starts
  std::string started;          // UTC time the run (this segment) started, ISO 8601
  std::string host;
  std::string command_line;     // as the CLI received it; empty when run as a library
  std::string omp_wait_policy;  // OMP_WAIT_POLICY as the run saw it (the CLI defaults it to passive)
  std::string force_kernel;     // run.force_kernel as asked for ("automatic", "scalar", "simd")
  std::string force_pass;       // the pass the steps that do not sample ran: "simd" or "scalar"
  std::string simd_target;      // the instruction set the SIMD pass's run-time dispatch picked ("AVX3", ...)
  // Every segment of the run (the first start and each --resume), oldest
  // first, as DIR/run.json records them: start/end step and strain, wall
  // time, threads, command line, host. Empty: this one segment only.
  nlohmann::json segments = nlohmann::json::array();
};

/// summary.json as a document: the typed summary (measure/summary), the
/// run's facts, the resolved config and the derived record. No physics is
/// computed here.
nlohmann::json summary_json(const RunConfig& c, const RunPlan& plan, const Summary& summary, const RunInfo& info,
                            const Spectrum& shear_stress_spectrum);

/// The "distributions" object of summary.json (docs/outputs.md).
nlohmann::json distributions_json(const DistributionTables& t);

/// Write text to dir/name atomically (temporary file, flush, rename).
void write_file_atomic(const std::string& dir, const std::string& name, const std::string& text);

/// summary.csv of a summary.json document: a header row and one row, with
/// the same columns for every model and dimension (docs/outputs.md).
std::string summary_csv(const nlohmann::json& summary);

/// Remove what partflow writes in a run directory (`partflow run --force`):
/// summary, time series, config, checkpoint, run.json, snapshots, picture,
/// diagnostics and their temporaries. Other files are left untouched.
void remove_run_outputs(const std::string& dir);

/// Write summary.json, summary.csv, config.toml and timeseries.h5 into dir.
void write_run_outputs(const std::string& dir, const RunConfig& c, const nlohmann::json& summary, const TimeSeries& ts,
                       const Spectrum& shear_stress_spectrum);

/// Write the time series, the cumulative averages of Babic eq 16 and the
/// tau_xy spectrum as HDF5 datasets /timeseries/<name>, /cumulative/<name>,
/// /spectrum/stress_xy/<name>.
void write_timeseries_h5(const std::string& path, const TimeSeries& ts, const Spectrum& shear_stress_spectrum);

std::string version_string();

}  // namespace partflow
