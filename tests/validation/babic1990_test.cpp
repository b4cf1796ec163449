// Babic, Shen & Shen (1990), J. Fluid Mech. 219, Tables 1-3: a reduced but
// real version of `partflow validate babic1990` (the full table, longer
// runs and both friction limits are in docs/validation/babic1990.md).
//
// Tolerances: the agreement bands of data/reference (tight points: 5% on
// the stresses, 7% on c, from long runs of an independent code; 5% on the
// other columns of babic1990_quantity_bands.csv), widened by half a unit of
// the table's last printed digit and by 2 standard errors of our run:
// |ours - paper| <= band |paper| + rounding + 2 se. The tight points run
// 10x the paper's length at B = 0.0707 and 24x at B = 0.01, so that the
// standard error is below 1% and a 5% band means at most about 7%.
#include "partflow/studies/babic1990.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "partflow/io/config.hpp"
#include "partflow/io/summary_reader.hpp"
#include "partflow/run/run_case.hpp"
#include "partflow/studies/reference_table.hpp"

namespace partflow {
namespace {

const ReferenceTable& table() {
  static const ReferenceTable t =
      read_reference_table(std::string(PARTFLOW_SOURCE_DIR) + "/data/reference/babic1990_tables.csv");
  return t;
}

const ReferenceTable& quantity_bands() {
  static const ReferenceTable t =
      read_reference_table(std::string(PARTFLOW_SOURCE_DIR) + "/data/reference/babic1990_quantity_bands.csv");
  return t;
}

struct PaperValue {
  double value, rounding;
};
PaperValue paper(double B, double C, const std::string& column) {
  if (const auto r = table().row_of(B, C)) return {table().at(*r, column), table().half_unit(*r, column)};
  ADD_FAILURE() << "no row B = " << B << ", C = " << C;
  return {NAN, NAN};
}

nlohmann::json run(double B, double C, std::int64_t steps, FrictionLimit limit = FrictionLimit::elastic) {
  return run_case(load_config(babic1990_case_config(B, C, limit, steps, 1), "babic1990", {}), std::nullopt).summary;
}

struct Value {
  double mean, se;
};
Value get(const nlohmann::json& s, const std::string& dotted) {
  return {summary_number(s, dotted), summary_stderr(s, dotted)};
}

void expect_within(const Value& ours, const PaperValue& paper, double band, const std::string& what) {
  EXPECT_TRUE(babic1990_within_band(ours.mean, ours.se, paper.value, paper.rounding, band))
      << what << ": ours " << ours.mean << " +- " << ours.se << ", paper " << paper.value << " (ours/paper "
      << ours.mean / paper.value << ", band " << band << ", rounding " << paper.rounding << ")";
  EXPECT_LT(ours.se, 0.01 * std::abs(ours.mean)) << what << ": the run is too short for the band to mean ~7%";
}

void tight_point(double B, double C, std::int64_t steps) {
  const auto s = run(B, C, steps);
  SCOPED_TRACE(::testing::Message() << "B = " << B << ", C = " << C);
  expect_within(get(s, "stress.inertial.xy"), paper(B, C, "tau21"), 0.05, "tau21*");
  expect_within(get(s, "stress.inertial.xx"), paper(B, C, "tau11"), 0.05, "tau11*");
  expect_within(get(s, "stress.inertial.yy"), paper(B, C, "tau22"), 0.05, "tau22*");
  expect_within(get(s, "coordination_number"), paper(B, C, "c"), 0.07, "c");
  int judged = 0;
  for (std::size_t r = 0; r < quantity_bands().size(); ++r) {
    const std::string& q = quantity_bands().text(r, "quantity");
    const double band = quantity_bands().at(r, "band");
    if (std::isnan(band)) continue;
    expect_within(get(s, babic1990_summary_key(q)), paper(B, C, q), band, q);
    ++judged;
  }
  EXPECT_GE(judged, 10);
  // Energy balance (eq 17) within 1% in steady state; its error is the
  // boundary-term split of measure/summary.hpp, which matches the seed
  // scatter.
  const Value eb = get(s, "energy_balance_residual");
  EXPECT_LE(std::abs(eb.mean), 0.01 + 2.0 * eb.se) << "energy balance " << eb.mean << " +- " << eb.se;
  EXPECT_LT(eb.se, 0.005);
}

// Run lengths: 10x the paper's steps_k at B = 0.0707 (100k), 24x at
// B = 0.01, C = 0.5 (200k): about 40 s on one core together.
TEST(Babic1990, TightPointB00707C05) { tight_point(0.0707, 0.5, 1000000); }
TEST(Babic1990, TightPointB00707C07) { tight_point(0.0707, 0.7, 1000000); }
TEST(Babic1990, TightPointB001C05) { tight_point(0.01, 0.5, 4800000); }

TEST(Babic1990, BinaryCollisionRegimeAtSmallB) {
  // At B = 0.001, C = 0.5 nearly all contacts are binary collisions, so
  // c/(f t_c) = 1 (paper: 0.978). 400k steps (40% of the paper's run).
  const auto s = run(0.001, 0.5, 400000);
  const Value r = get(s, "c_over_f_tc");
  EXPECT_NEAR(r.mean, 1.0, 0.05 + 3.0 * r.se);
  const Value eb = get(s, "energy_balance_residual");
  EXPECT_LE(std::abs(eb.mean), 0.02 + 2.0 * eb.se);
}

TEST(Babic1990, PhaseChangeInCoordinationNumber) {
  // Babic section 4: c jumps between C = 0.825 and 0.85 at B = 0.01 (paper:
  // 0.833 -> 1.927) but not at B = 0.0707 (2.57 -> 2.81).
  const double jump_001 = get(run(0.01, 0.85, 200000), "coordination_number").mean /
                          get(run(0.01, 0.825, 200000), "coordination_number").mean;
  const double jump_00707 = get(run(0.0707, 0.85, 50000), "coordination_number").mean /
                            get(run(0.0707, 0.825, 50000), "coordination_number").mean;
  EXPECT_GT(jump_001, 1.5) << "no jump at B = 0.01";
  EXPECT_LT(jump_00707, 1.25) << "a jump at B = 0.0707";
}

}  // namespace
}  // namespace partflow

namespace partflow {
namespace {

TEST(Babic1990, RollingCycleAtTheDensestPoint) {
  // Babic section 5, fig 22: at C = 0.9, B = 0.001 the disks roll in layers
  // and tau_xy has a dominant angular frequency of 16.3 gammadot (period
  // 0.383/gammadot, about 2D/(gammadot b)). 600k steps (the paper ran 500k)
  // give a frequency resolution of 2 pi / 24 = 0.26 gammadot; the peak must
  // lie within 5% of 16.3 in both the periodogram and the Parzen estimate.
  RunConfig c = load_config(babic1990_case_config(0.001, 0.9, FrictionLimit::elastic, 600000, 1), "babic1990",
                            {"output.sample_interval=0.005"});
  const auto s = run_case(c, std::nullopt).summary;
  const auto& spec = s["spectrum"]["stress_xy"];
  EXPECT_NEAR(spec["dominant_frequency_periodogram"].get<double>(), 16.3, 0.05 * 16.3);
  EXPECT_NEAR(spec["dominant_frequency_smoothed"].get<double>(), 16.3, 0.05 * 16.3);
}

}  // namespace
}  // namespace partflow
