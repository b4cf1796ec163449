// One complete run: set up, step with sampling, reduce, and (optionally)
// write the outputs. Used by `partflow run`, the validation command and the
// tests, so that all three run exactly the same code.
#pragma once

#include <csignal>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "partflow/io/config.hpp"
#include "partflow/measure/time_series.hpp"

namespace partflow {

/// Called now and then with (steps done, total steps); the CLI prints progress.
using ProgressCallback = std::function<void(std::int64_t, std::int64_t)>;

struct CaseResult {
  nlohmann::json summary;
  TimeSeries series;
  bool complete = true;  // false: stopped early (interrupt or stop_at_step), resumable
};

/// How a run is driven beyond its configuration.
struct RunControl {
  bool resume = false;               // continue from output_dir/checkpoint.bin
  std::int64_t stop_at_step = 0;     // > 0: checkpoint and stop after this step, as if interrupted
  const volatile std::sig_atomic_t* interrupted = nullptr;  // set by SIGINT/SIGTERM: checkpoint and stop
};

/// The checkpoint file of a run directory.
std::string checkpoint_path(const std::string& output_dir);

/// The resolved configuration stored in a checkpoint (for --resume).
std::string checkpoint_config(const std::string& output_dir);

/// Run the configured case to the end (or until stopped, see RunControl).
/// With an output directory, writes config.toml, timeseries.h5, summary.csv
/// and summary.json there, and checkpoints every output.checkpoint_interval
/// seconds of wall time, when stopped, and at the end.
CaseResult run_case(const RunConfig& config, const std::optional<std::string>& output_dir,
                    const ProgressCallback& progress = {}, const RunControl& control = {});

/// Print the derived parameters (k, C_n, T_bc, dt, steps, B, k_star).
std::string describe_derived(const RunConfig& config);

}  // namespace partflow
