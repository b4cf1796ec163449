// studies/ owns multi-run studies built on `partflow run`: the validation
// against published tables, sweeps, fits. It runs cases as child processes
// (isolation, parallelism over cores, resumability) and reads their
// summary.json; it must not reach into the engine's internals.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace partflow {

/// A CSV table with '#' comment lines and a header row, numeric cells.
struct ReferenceTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;

  double at(std::size_t row, const std::string& column) const;
  bool has(const std::string& column) const;
};

/// Throws std::runtime_error naming the file and line on malformed input.
ReferenceTable read_reference_table(const std::string& path);

/// Least-squares fit of y = a x^(-n) in log-log space; returns {a, n}.
std::pair<double, double> fit_power_law(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace partflow
