// The pressure-controlled cell (sim/pressure_control.hpp, docs/theory.md
// "Pressure-controlled shear"): the affine rescale keeps the Lees-Edwards
// images consistent (a pair through the image layer maps as a pair inside
// the cell does, with the velocities of the new profile); the neighbor list
// follows a shrinking cell; the controller law; a controlled run settles
// at the solid fraction whose fixed-volume tau_yy it was given; a
// checkpointed controlled run resumes bit-identically.
#include "partflow/sim/pressure_control.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "../cli/run_binary.hpp"
#include "../test_support.hpp"
#include "partflow/run/run_case.hpp"

namespace partflow {
namespace {

using test_support::Body;
using test_support::make_particles;

template <int Dim>
Vec<Dim> vec(double x, double y, double z = 0.0) {
  Vec<Dim> v{};
  v[0] = x, v[1] = y;
  if constexpr (Dim == 3) v[2] = z;
  return v;
}

/// Separation and relative velocity of j seen from i, as the force kernel forms them.
template <int Dim>
std::pair<Vec<Dim>, Vec<Dim>> relative(const ParticleData<Dim>& p, const LeesEdwardsBox<Dim>& box, int i, int j) {
  Vec<Dim> r = p.position[j] - p.position[i];
  double image_vx;
  box.minimum_image(r, image_vx);
  Vec<Dim> dv = p.velocity[j] - p.velocity[i];
  dv[0] += image_vx;
  return {r, dv};
}

template <int Dim>
void rescale_keeps_images_consistent(double factor) {
  const double g = 0.7, L = 10.0, offset = 3.7;
  LeesEdwardsBox<Dim> box(test_support::uniform<Dim>(L), g);
  box.set_lees_edwards_offset(offset);
  // 0 near the top and 1 near the bottom touch through the image layer
  // above (x_1 + offset - x_0 = 0.4 after wrapping, y_1 + L - y_0 = 0.7);
  // 2 and 3 have the same separation inside the cell.
  const std::vector<Vec<Dim>> x = {vec<Dim>(2.0, 9.6, 5.0), vec<Dim>(8.7, 0.3, 5.2), vec<Dim>(4.0, 4.0, 5.0),
                                   vec<Dim>(4.4, 4.7, 5.2)};
  const std::vector<Vec<Dim>> peculiar = {vec<Dim>(0.1, -0.2, 0.05), vec<Dim>(-0.3, 0.15, 0.0),
                                          vec<Dim>(0.1, -0.2, 0.05), vec<Dim>(-0.3, 0.15, 0.0)};
  std::vector<Body<Dim>> bodies;
  for (std::size_t i = 0; i < x.size(); ++i) {
    Vec<Dim> v = peculiar[i];
    v[0] += box.imposed_velocity(x[i][1]);
    bodies.push_back({x[i], v});
  }
  ParticleData<Dim> p = make_particles<Dim>(bodies);
  const auto [r_across, dv_across] = relative(p, box, 0, 1);
  ASSERT_NEAR(r_across[0], 0.4, 1e-12);
  ASSERT_NEAR(r_across[1], 0.7, 1e-12);

  rescale_height(p, box, factor);

  EXPECT_DOUBLE_EQ(box.length(1), factor * L);
  EXPECT_DOUBLE_EQ(box.lees_edwards_offset(), offset);  // the x shift is continuous
  const auto [r1, dv1] = relative(p, box, 0, 1);
  const auto [r2, dv2] = relative(p, box, 2, 3);
  for (int a = 0; a < Dim; ++a) {
    const double want = a == 1 ? factor * r_across[1] : r_across[a];
    EXPECT_NEAR(r1[a], want, 1e-12) << "across the boundary, axis " << a;
    EXPECT_NEAR(r2[a], want, 1e-12) << "inside the cell, axis " << a;
    // Relative velocity: the new profile's gammadot r_y' plus the peculiar difference.
    const double v_want = (a == 0 ? g * factor * r_across[1] : 0.0) + peculiar[1][a] - peculiar[0][a];
    EXPECT_NEAR(dv1[a], v_want, 1e-12) << "across the boundary, axis " << a;
    EXPECT_NEAR(dv2[a], v_want, 1e-12) << "inside the cell, axis " << a;
  }
  // Each particle keeps its velocity relative to the imposed profile of the new cell.
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_NEAR(p.position[i][1], factor * x[i][1], 1e-12) << i;
    EXPECT_NEAR(p.velocity[i][0] - box.imposed_velocity(p.position[i][1]), peculiar[i][0], 1e-12) << i;
  }
}

TEST(PressureControl, RescaleKeepsLeesEdwardsImagesConsistent2D) {
  rescale_keeps_images_consistent<2>(0.96);
  rescale_keeps_images_consistent<2>(1.03);
}
TEST(PressureControl, RescaleKeepsLeesEdwardsImagesConsistent3D) {
  rescale_keeps_images_consistent<3>(0.96);
  rescale_keeps_images_consistent<3>(1.03);
}

TEST(PressureControl, LawIsLinearInTheRelativeErrorAndBounded) {
  const double rate = 2.0, p = 5.0;
  EXPECT_DOUBLE_EQ(height_strain_rate(p, p, rate), 0.0);
  EXPECT_DOUBLE_EQ(height_strain_rate(6.0, p, rate), rate * 0.2);   // too compressed: the cell grows
  EXPECT_DOUBLE_EQ(height_strain_rate(4.0, p, rate), -rate * 0.2);  // too loose: it shrinks
  EXPECT_DOUBLE_EQ(height_strain_rate(0.0, p, rate), -rate);
  EXPECT_DOUBLE_EQ(height_strain_rate(-3.0, p, rate), -rate);  // tensile: as no stress
  EXPECT_DOUBLE_EQ(height_strain_rate(1e3, p, rate), rate);    // a spike moves the cell at most at gammadot / T
}

RunConfig small_2d(const std::string& extra) {
  return load_config(std::string(R"(
[system]
dimension = 2
particles = 64
solid_fraction = 0.6
[contact]
B = 0.01
[run]
strain = 1.0
)") + extra,
                     "test.toml", {});
}

TEST(PressureControl, NeighborListFollowsAShrinkingCell) {
  // A target far above the start's stress (tau_yy* ~ 2.4 at C = 0.6) with
  // a short time constant: the cell shrinks at up to gammadot / T = 5
  // gammadot, a box strain of the skin / (range + skin) = 0.17 in ~80
  // steps, while shear alone would ask for a list build after ~380. After
  // every step every touching pair must be in the list.
  const RunConfig c = small_2d("[shear]\npressure = 50\npressure_time = 0.2\n");
  PreparedRun<2> run = prepare<2>(c);
  Simulation<2>& sim = run.simulation;
  const double l0 = sim.box().length(1);
  for (int s = 0; s < 400; ++s) {
    sim.step();
    const auto& p = sim.particles();
    const auto& nl = sim.neighbors();
    std::vector<std::vector<std::uint32_t>> listed(p.size());
    for (std::size_t k = 0; k < nl.pairs(); ++k) listed[nl.first[k]].push_back(nl.partner[k]);
    for (std::uint32_t i = 0; i < p.size(); ++i)
      for (std::uint32_t j = i + 1; j < p.size(); ++j) {
        Vec<2> r = p.position[j] - p.position[i];
        double vx;
        sim.box().minimum_image(r, vx);
        if (norm(r) < p.radius[i] + p.radius[j]) {
          ASSERT_NE(std::find(listed[i].begin(), listed[i].end(), j), listed[i].end())
              << "touching pair " << i << ", " << j << " missing from the list at step " << s;
        }
      }
  }
  EXPECT_LT(sim.box().length(1), 0.9 * l0);  // the cell did shrink
  EXPECT_GT(sim.pressure_control().measured_stress(), 0.0);
}

double mean_of(const nlohmann::json& s, const char* a, const char* b = nullptr, const char* c = nullptr) {
  const nlohmann::json* v = &s.at(a);
  if (b) v = &v->at(b);
  if (c) v = &v->at(c);
  return v->at("mean").get<double>();
}
double stderr_of(const nlohmann::json& s, const char* a, const char* b = nullptr, const char* c = nullptr) {
  const nlohmann::json* v = &s.at(a);
  if (b) v = &v->at(b);
  if (c) v = &v->at(c);
  return v->at("stderr").get<double>();
}

TEST(PressureControl, SettlesAtTheSolidFractionOfItsTarget) {
  // Polydisperse disks (N = 200, p = 0.2, random-grow start, B = 0.01) at
  // C = 0.7: the fixed cell's tau_yy*, given as the target, must bring a
  // controlled cell started at C = 0.6 back to C = 0.7 within errors. The
  // error combines the controlled run's own and the target's, turned into
  // a solid fraction by d ln tau_yy / dC >= 9 (Babic 1990 Table 2,
  // B = 0.01: ln(6.06/2.41)/0.1 = 9.2 below 0.7, ln(11.34/6.06)/0.05 = 12.5
  // above). Monodisperse disks are no test: at this pressure their cell
  // finds a second, layered state near C = 0.8 (docs/theory.md).
  const std::string base = R"(
[system]
dimension = 2
particles = 200
solid_fraction = 0.7
polydispersity = 0.2
[contact]
B = 0.01
[run]
initial = "random-grow"
grow_strain = 1.0
strain = 50.0
warmup_strain = 15.0
)";
  const nlohmann::json fixed = run_case(load_config(base, "fixed.toml", {}), std::nullopt).summary;
  const double p = mean_of(fixed, "stress", "inertial", "yy"), dp = stderr_of(fixed, "stress", "inertial", "yy");
  const nlohmann::json held =
      run_case(
          load_config(base, "held.toml",
                      {"system.solid_fraction=0.6", "shear.pressure=" + std::to_string(p), "shear.pressure_time=1"}),
          std::nullopt)
          .summary;
  const double phi = mean_of(held, "pressure_control", "solid_fraction");
  const double dphi = stderr_of(held, "pressure_control", "solid_fraction");
  const double sigma = std::hypot(dphi, dp / p / 9.0);
  EXPECT_NEAR(phi, 0.7, 3.0 * sigma) << "tau_yy* target " << p << " +- " << dp << ", phi " << phi << " +- " << dphi;
  EXPECT_LT(sigma, 0.01);  // the test can tell a 2% error in the solid fraction
  // The controller holds the target on average (linear law, docs/theory.md).
  const double held_p = mean_of(held, "stress", "inertial", "yy"),
               held_dp = stderr_of(held, "stress", "inertial", "yy");
  EXPECT_NEAR(held_p, p, 3.0 * held_dp) << held_p << " +- " << held_dp;
  EXPECT_LT(held_dp / p, 0.02);
}

TEST(PressureControl, CheckpointResumesBitIdentically) {
  namespace fs = std::filesystem;
  const auto tmp = fs::temp_directory_path() / ("partflow_pressure_" + std::to_string(getpid()));
  fs::remove_all(tmp);
  const std::string args =
      "run -q --set run.strain=8 --set run.warmup_strain=1 --set shear.pressure=5 --set "
      "shear.pressure_time=0.5 --out ";
  const auto full = tmp / "full", split = tmp / "split";
  ASSERT_EQ(test_support::run_binary(args + full.string()).exit_code, 0);
  const auto stopped = test_support::run_binary(args + split.string() + " --stop-at-step 9000");
  ASSERT_EQ(stopped.exit_code, 3) << stopped.output;
  const auto resumed = test_support::run_binary("run -q --resume " + split.string());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  const auto bytes = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(bytes(full / "checkpoint.bin"), bytes(split / "checkpoint.bin")) << "final states differ";
  const auto summary = [](const fs::path& d) {
    std::ifstream in(d / "summary.json");
    auto s = nlohmann::json::parse(in);
    for (const char* k : {"wall_time_s", "resumed", "threads", "provenance"}) s.erase(k);
    return s;
  };
  EXPECT_EQ(summary(full), summary(split));
  fs::remove_all(tmp);
}

}  // namespace
}  // namespace partflow
