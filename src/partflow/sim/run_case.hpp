// One complete run: set up, step with sampling, reduce, and (optionally)
// write the outputs. Used by `partflow run`, the validation command and the
// tests, so that all three run exactly the same code.
#pragma once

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
};

/// Run the configured case to the end. With an output directory, writes
/// config.toml, timeseries.h5, summary.csv and summary.json there.
CaseResult run_case(const RunConfig& config, const std::optional<std::string>& output_dir,
                    const ProgressCallback& progress = {});

/// Print the derived parameters (k, C_n, T_bc, dt, steps, B, k_star).
std::string describe_derived(const RunConfig& config);

}  // namespace partflow
