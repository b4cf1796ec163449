// Rung 7 tools (issue 13): the drag correlations that bracket Tenneti et al. (2011) and the
// realisation-averaging driver (mean and standard error over random assemblies).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "dns_test_support.hpp"
#include "partflow/dns/run.hpp"

namespace partflow::dns {
namespace {

TEST(DnsReferences, BeetstraAndHillKochLaddAgreeAfterConversionToTheTotalForce) {
  // Both Stokes limits are fits to lattice-Boltzmann data for random arrays; Beetstra's F_d lacks
  // the mean-pressure part (F_d = (1 - phi) F_total). Converted, the two agree within 1% at phi = 0.2
  // (5.243 and 5.216); without the conversion they would differ by 20%.
  EXPECT_NEAR(beetstra2007(0.2, 0.0) / hill_koch_ladd2001(0.2, 0.0), 1.0, 0.01);
  EXPECT_NEAR(beetstra2007(0.2, 0.0), 5.243, 0.002);  // 10 phi/(1-phi)^2 + (1-phi)^2 (1 + 1.5 sqrt(phi)), / 0.8
  // Dilute limit: one Stokes sphere.
  EXPECT_NEAR(beetstra2007(1e-6, 0.0), 1.0, 1e-2);
  EXPECT_NEAR(hill_koch_ladd2001(1e-6, 0.0), 1.0, 1e-2);
  // HKL's dense limit is Carman-Kozeny for the total force.
  EXPECT_NEAR(hill_koch_ladd2001(0.45, 0.0), 10 * 0.45 / std::pow(0.55, 3), 1e-12);
  // Tenneti et al. lie below both in the Stokes limit (5-7% at phi = 0.2) and Beetstra is far above
  // at phi = 0.4, Re_m = 100 (+24%), where HKL is within 1% of Tenneti (the issue: they differ by 7-35%).
  EXPECT_LT(tenneti2011(0.2, 0.01), 0.96 * hill_koch_ladd2001(0.2, 0.01));
  EXPECT_NEAR(beetstra2007(0.4, 100) / tenneti2011(0.4, 100), 1.24, 0.01);
  EXPECT_NEAR(hill_koch_ladd2001(0.4, 100) / tenneti2011(0.4, 100), 0.993, 0.005);
  // HKL's inertial branch, Re = Re_m / 2 = 10 > crossing 3.38: F2 + F3 Re = 5.924 + 10 * 0.1805.
  EXPECT_NEAR(hill_koch_ladd2001(0.2, 20), 7.729, 0.002);
  // Continuity of HKL at its crossing (phi = 0.2: Re_m = 6.77).
  EXPECT_NEAR(hill_koch_ladd2001(0.2, 6.765) / hill_koch_ladd2001(0.2, 6.77), 1.0, 2e-3);
}

TEST(DnsReferences, SchillerNaumannAndTheSlidesFits) {
  EXPECT_NEAR(schiller_naumann(100.0), 1.0 + 0.15 * std::pow(100.0, 0.687), 1e-12);
  EXPECT_NEAR(schiller_naumann(10.0), 1.7292, 1e-3);
  // ../shared/reference/prdns_correlations.csv
  EXPECT_NEAR(slides_kf_over_W2(0.2, 20), 0.5047, 1e-4);
  EXPECT_NEAR(slides_kf_over_W2(0.4, 100), 0.8040, 1e-4);
  EXPECT_NEAR(slides_b11(0.2, 20), 0.3882, 1e-4);
  EXPECT_NEAR(slides_b11(0.4, 100), 0.2670, 1e-4);
}

TEST(DnsReferences, ImpliedDissipationLengthsOfTheSlidesScalingAnalysis) {
  // By hand at phi = 0.2, Re_m = 20, F = 8.279, k_f/|W|^2 = 0.2765 (k/E = 0.553):
  // Taylor sqrt(0.553 / (18 * 0.2 * 0.8 * 8.279)) = 0.1523;
  // Kolmogorov 0.553^1.5 * 20 / (36 sqrt(2) * 0.2 * 0.64 * 8.279) = 0.1524.
  const DissipationLengths l = implied_dissipation_lengths(0.2, 20.0, 8.279, 0.2765);
  EXPECT_NEAR(l.taylor, 0.1523, 2e-4);
  EXPECT_NEAR(l.kolmogorov, 0.1524, 2e-4);
  // Kolmogorov's length is proportional to Re_m at fixed k/E and F, Taylor's independent of it.
  const DissipationLengths s = implied_dissipation_lengths(0.2, 0.01, 8.279, 0.2765);
  EXPECT_NEAR(s.kolmogorov / l.kolmogorov, 0.01 / 20.0, 1e-12);
  EXPECT_NEAR(s.taylor, l.taylor, 1e-12);
}

nlohmann::json fake_summary(double drag, double b11) {
  nlohmann::json s;
  s["drag"] = {{"mean", drag}, {"stderr", 1e-4}};
  s["k_f_over_W2"] = {{"mean", 0.3}, {"stderr", 1e-4}};
  s["re_m"] = {{"mean", 0.01}};
  s["anisotropy"]["xx"] = {{"mean", b11}};
  s["parallel_integral_length_over_D"] = 0.75;
  s["derived"] = {{"solid_fraction", 0.2}};
  return s;
}

TEST(DnsRealisations, MeanAndStandardErrorOverRealisations) {
  // The three Stokes realisations of docs/validation/prdns.md: 6.03, 6.52, 6.32 -> 6.29 +- 0.142.
  const auto r = combine_realisations({fake_summary(6.03, 0.27), fake_summary(6.52, 0.28), fake_summary(6.32, 0.29)});
  const auto& F = r["quantities"]["drag"];
  EXPECT_EQ(r["realisations"], 3);
  EXPECT_NEAR(F["mean"].get<double>(), 6.29, 1e-12);
  // sd with N - 1 = sqrt(0.1214 / 2) = 0.24637; / sqrt(3)
  EXPECT_NEAR(F["stderr"].get<double>(), std::sqrt(0.1214 / 2.0 / 3.0), 1e-9);
  EXPECT_EQ(F["values"].size(), 3u);
  EXPECT_NEAR(r["quantities"]["anisotropy.xx"]["mean"].get<double>(), 0.28, 1e-12);
  EXPECT_NEAR(r["quantities"]["anisotropy.xx"]["stderr"].get<double>(), 0.01 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(r["quantities"]["parallel_integral_length_over_D"]["stderr"].get<double>(), 0.0, 1e-15);
  // References at the realisations' phi and Re_m, errors of the mean.
  EXPECT_NEAR(r["reference"]["tenneti_2011"].get<double>(), tenneti2011(0.2, 0.01), 1e-12);
  EXPECT_NEAR(r["reference"]["relative_error_tenneti"].get<double>(), 6.29 / tenneti2011(0.2, 0.01) - 1, 1e-12);
  EXPECT_FALSE(r["reference"]["drag_within_bracket"].get<bool>());
  // One realisation: no error bar.
  EXPECT_TRUE(combine_realisations({fake_summary(6.0, 0.3)})["quantities"]["drag"]["stderr"].is_null());
}

#ifdef PARTFLOW_BINARY
namespace fs = std::filesystem;

TEST(DnsCli, RealisationsAreRunAveragedAndReused) {
  if (!fs::exists(PARTFLOW_BINARY)) GTEST_SKIP() << "partflow not built";
  const fs::path dir = fs::temp_directory_path() / "partflow_dns_cli_realisations";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Two spheres at phi = 0.1, D/dx = 5 (14^3 cells), a short Stokes run: a smoke test of the driver.
  const fs::path cfg = dir / "case.toml";
  std::ofstream(cfg)
      << "[dns.particles]\narrangement = \"random\"\ncount = 2\nsolid_fraction = 0.1\nseed = 7\n"
         "[dns.grid]\ncells_per_diameter = 5\n[dns.run]\nend_time = 0.05\n[dns.output]\nfields = false\n";
  const fs::path out = dir / "out";
  ASSERT_EQ(run_partflow("dns " + cfg.string() + " --threads 1 -q --realisations 3 --out " + out.string()), 0);
  const auto r = nlohmann::json::parse(std::ifstream(out / "realisations.json"));
  EXPECT_EQ(r["seeds"], nlohmann::json({7, 8, 9}));
  double sum = 0.0;
  std::vector<double> drags;
  for (int seed : {7, 8, 9}) {
    const auto s = nlohmann::json::parse(std::ifstream(out / ("seed_" + std::to_string(seed)) / "summary.json"));
    drags.push_back(s["drag"]["mean"].get<double>());
    sum += drags.back();
    // Each realisation's config.toml is its own case.
    EXPECT_EQ(load_dns_config_file((out / ("seed_" + std::to_string(seed)) / "config.toml").string()).seed,
              static_cast<std::uint64_t>(seed));
  }
  EXPECT_NE(drags[0], drags[1]);  // different assemblies
  EXPECT_NEAR(r["quantities"]["drag"]["mean"].get<double>(), sum / 3.0, 1e-12);
  EXPECT_GT(r["quantities"]["drag"]["stderr"].get<double>(), 0.0);
  EXPECT_TRUE(r["reference"].contains("beetstra_2007_total_force"));
  // The same command again reuses the finished realisations (nothing is rerun).
  const auto stamp = fs::last_write_time(out / "seed_8" / "summary.json");
  ASSERT_EQ(run_partflow("dns " + cfg.string() + " --threads 1 -q --realisations 3 --out " + out.string()), 0);
  EXPECT_EQ(fs::last_write_time(out / "seed_8" / "summary.json"), stamp);
  // A different case into the same directory is refused before anything runs.
  const fs::path cfg2 = dir / "case2.toml";
  std::ofstream(cfg2) << "[dns.particles]\narrangement = \"random\"\ncount = 2\nsolid_fraction = 0.12\nseed = 7\n"
                         "[dns.grid]\ncells_per_diameter = 5\n[dns.run]\nend_time = 0.05\n";
  EXPECT_EQ(run_partflow("dns " + cfg2.string() + " -q --realisations 3 --out " + out.string()), 2);
  // Bad uses: not a random arrangement; N out of range.
  EXPECT_EQ(run_partflow("dns -q --realisations 3 --out " + (dir / "sc").string()), 2);
  EXPECT_EQ(run_partflow("dns " + cfg.string() + " -q --realisations -2 --out " + (dir / "neg").string()), 2);
  EXPECT_FALSE(fs::exists(dir / "sc" / "realisations.json"));
  fs::remove_all(dir);
}
#endif

}  // namespace
}  // namespace partflow::dns
