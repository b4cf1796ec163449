// studies/ owns multi-run studies built on `partflow run`: the validation
// against published tables, sweeps, fits. It runs cases as child processes
// (isolation, parallelism over cores, resumability) and reads their
// summary.json; it must not reach into the engine's internals.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace partflow {

/// A CSV table with '#' comment lines and a header row. Cells are numbers
/// ("nan" for none) or, in text columns such as an agreement class, words.
struct ReferenceTable {
  std::string path;
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> cells;

  std::size_t size() const { return cells.size(); }
  /// The number in a cell; throws naming the file, row and column if it is text.
  double at(std::size_t row, const std::string& column) const;
  const std::string& text(std::size_t row, const std::string& column) const;
  /// Half a unit of the cell's last printed digit ("0.06" -> 0.005,
  /// "2325" -> 0.5, "1.2e3" -> 50): the rounding a transcribed table carries.
  double half_unit(std::size_t row, const std::string& column) const;
  /// The row whose B and C columns match (within 1e-9), if any.
  std::optional<std::size_t> row_of(double B, double C) const;
};

/// Throws std::runtime_error naming the file and line on malformed input.
ReferenceTable read_reference_table(const std::string& path);

/// Least-squares fit of y = a x^(-n) in log-log space; returns {a, n}.
std::pair<double, double> fit_power_law(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace partflow
