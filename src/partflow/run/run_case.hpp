// One complete run: prepare, step with sampling, reduce, and (optionally)
// write the outputs. Used by `partflow run`, the validation command and the
// tests, so that all three run exactly the same code.
#pragma once

#include <csignal>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "partflow/io/config.hpp"
#include "partflow/measure/time_series.hpp"
#include "partflow/sim/run_plan.hpp"

namespace partflow {

/// Called now and then with (steps done, total steps); the CLI prints progress.
using ProgressCallback = std::function<void(std::int64_t, std::int64_t)>;

/// Called once, after the run is prepared and before the first step, with
/// the derived record (the CLI prints it and scales its progress line by it).
using StartCallback = std::function<void(const RunPlan&)>;

struct CaseResult {
  nlohmann::json summary;
  TimeSeries series;
  bool complete = true;  // false: stopped early (interrupt or stop_at_step), resumable
};

/// How a run is driven beyond its configuration.
struct RunControl {
  bool resume = false;            // continue from output_dir/checkpoint.bin
  std::int64_t stop_at_step = 0;  // > 0: checkpoint and stop after this step, as if interrupted
  const volatile std::sig_atomic_t* interrupted = nullptr;  // set by SIGINT/SIGTERM: checkpoint and stop
  std::string command_line;                                 // recorded in summary.json (provenance)
  // With resume: the resolved configuration the checkpoint holds, when it
  // differs from the run's (a finished run extended to a longer run length);
  // empty: the same.
  std::string checkpoint_config;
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
                    const ProgressCallback& progress = {}, const RunControl& control = {},
                    const StartCallback& on_start = {});

}  // namespace partflow
