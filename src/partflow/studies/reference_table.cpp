#include "partflow/studies/reference_table.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace partflow {

namespace {
std::size_t column_index(const ReferenceTable& t, const std::string& column) {
  const auto it = std::find(t.columns.begin(), t.columns.end(), column);
  if (it == t.columns.end()) throw std::runtime_error(t.path + ": reference table has no column " + column);
  return static_cast<std::size_t>(it - t.columns.begin());
}
}  // namespace

const std::string& ReferenceTable::text(std::size_t row, const std::string& column) const {
  return cells.at(row).at(column_index(*this, column));
}

double ReferenceTable::at(std::size_t row, const std::string& column) const {
  const std::string& cell = text(row, column);
  try {
    std::size_t used = 0;
    const double v = std::stod(cell, &used);
    if (used == cell.size()) return v;
  } catch (const std::exception&) {
  }
  throw std::runtime_error(path + ": row " + std::to_string(row + 1) + ", column " + column + ": \"" + cell +
                           "\" is not a number");
}

double ReferenceTable::half_unit(std::size_t row, const std::string& column) const {
  at(row, column);  // a number, or the error naming the cell
  const std::string& cell = text(row, column);
  const auto exponent_at = cell.find_first_of("eE");
  const std::string mantissa = cell.substr(0, exponent_at);
  const int exponent = exponent_at == std::string::npos ? 0 : std::stoi(cell.substr(exponent_at + 1));
  const auto point = mantissa.find('.');
  const int decimals = point == std::string::npos ? 0 : static_cast<int>(mantissa.size() - point - 1);
  return 0.5 * std::pow(10.0, exponent - decimals);
}

std::optional<std::size_t> ReferenceTable::row_of(double B, double C) const {
  for (std::size_t r = 0; r < size(); ++r)
    if (std::abs(at(r, "B") - B) < 1e-9 && std::abs(at(r, "C") - C) < 1e-9) return r;
  return std::nullopt;
}

ReferenceTable read_reference_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the reference table");
  ReferenceTable t;
  t.path = path;
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (line.back() == ',') cells.emplace_back();  // a trailing empty cell
    if (t.columns.empty()) {
      t.columns = cells;
      continue;
    }
    if (cells.size() != t.columns.size())
      throw std::runtime_error(path + ":" + std::to_string(lineno) + ": " + std::to_string(cells.size()) +
                               " cells, header has " + std::to_string(t.columns.size()));
    t.cells.push_back(std::move(cells));
  }
  return t;
}

std::pair<double, double> fit_power_law(const std::vector<double>& x, const std::vector<double>& y) {
  // Babic et al. (1990) eqs 20-21: log tau* = log a - n log B.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double lx = std::log(x[k]), ly = std::log(y[k]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double intercept = (sy - slope * sx) / n;
  return {std::exp(intercept), -slope};
}

}  // namespace partflow
