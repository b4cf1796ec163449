// The solidlike / fluidlike stress split (seed 000, slide "order
// parameter": solidlike stress from solidlike contacts, fluidlike stress
// from the other contacts plus streaming) on a hand-built state: which
// contact goes where, that the parts sum to the total in the time series,
// and the summary's solidlike fraction with its error.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "../test_support.hpp"
#include "partflow/measure/observables.hpp"
#include "partflow/measure/summary.hpp"
#include "partflow/measure/time_series.hpp"

namespace partflow {
namespace {

template <int Dim>
PairSample<Dim> touching(const Vec<Dim>& r, const Vec<Dim>& force, bool sliding, std::int64_t age) {
  PairSample<Dim> p;
  p.branch = r;
  p.radius_sum = norm(r) + 0.01;
  p.contact = ContactForce<Dim>{};
  p.contact.force = force;
  p.contact.sliding = sliding;
  p.age_steps = age;
  p.touching = true;
  return p;
}

template <int Dim>
Vec<Dim> v3(double x, double y, double z) {
  Vec<Dim> v{};
  v[0] = x, v[1] = y;
  if constexpr (Dim == 3) v[2] = z;
  return v;
}

/// The sample of a state with three touching pairs, one of each kind, and
/// moving particles; `scale` varies the solidlike pair's force between samples.
template <int Dim>
InstantSample<Dim> sample(double scale, std::int64_t solidlike_age) {
  const auto solid = touching<Dim>(v3<Dim>(0.6, 0.7, 0.2), v3<Dim>(-2.0 * scale, 3.0 * scale, 1.0 * scale), false, 50);
  const auto sliding = touching<Dim>(v3<Dim>(0.0, -0.95, 0.1), v3<Dim>(0.5, -4.0, 0.2), true, 200);
  const auto young = touching<Dim>(v3<Dim>(0.9, 0.1, -0.3), v3<Dim>(1.5, 0.25, -0.5), false, 5);
  const std::vector<PairSample<Dim>> pairs = {solid, sliding, PairSample<Dim>{}, young};
  const auto particles = test_support::make_particles<Dim>(
      {{v3<Dim>(1, 1, 1), v3<Dim>(0.3, -0.4, 0.2)}, {v3<Dim>(2, 3, 1), v3<Dim>(-0.1, 0.5, 0.0)}});
  const LeesEdwardsBox<Dim> box(test_support::uniform<Dim>(4.0), 1.0);
  InstantSample<Dim> s;
  accumulate_particles(particles, box, s);
  accumulate_contacts(pairs, pairs.size(), solidlike_age, s);
  normalise(s, box.volume());
  // By hand: the solidlike part is the first pair alone, the fluidlike
  // contact part the sliding and the young pair.
  const double v = box.volume();
  for (int a = 0; a < Dim; ++a)
    for (int b = 0; b < Dim; ++b) {
      EXPECT_NEAR(s.solidlike_contact_flux[a][b], solid.branch[a] * solid.contact.force[b] / v, 1e-15);
      EXPECT_NEAR(s.fluidlike_contact_flux[a][b],
                  (sliding.branch[a] * sliding.contact.force[b] + young.branch[a] * young.contact.force[b]) / v, 1e-15);
    }
  return s;
}

template <int Dim>
void split_sums_to_total() {
  const Scales sc = scales_of(1.0, 1.0, 1.0);
  TimeSeries ts;
  for (int k = 0; k < 40; ++k) {
    const InstantSample<Dim> s = sample<Dim>(1.0 + 0.1 * std::sin(k), 20);
    EXPECT_EQ(s.solidlike_contacts, 1);
    append_sample(ts, k + 1, s, ContactEvents{}, 0.01, 2, 0.0, sc);
  }
  for (const auto& [name, ab] : tensor_components<Dim>()) {
    const auto& total = *ts.column("stress.inertial." + name);
    const auto& solid = *ts.column("stress_solidlike.inertial." + name);
    const auto& fluid = *ts.column("stress_fluidlike.inertial." + name);
    const auto& kinetic = *ts.column("stress_kinetic.inertial." + name);
    for (std::size_t k = 0; k < total.size(); ++k) {
      EXPECT_NEAR(solid[k] + fluid[k], total[k], 1e-13 * (1.0 + std::abs(total[k]))) << name << " sample " << k;
      EXPECT_NE(fluid[k], kinetic[k]) << name;  // the fluidlike part holds contacts too
    }
  }
  SummaryInputs in;
  in.dimension = Dim;
  in.dt = 0.001;
  in.binary_collision_time = 0.01;
  in.shear_rate = 1.0;
  in.sample_strain = 0.01;
  const Summary sum = summarise<Dim>(ts, in);
  for (const auto& [name, ab] : tensor_components<Dim>()) {
    const MeanEstimate& f = sum.values.at("solidlike_fraction." + name);
    const MeanEstimate& solid = sum.values.at("stress_solidlike.inertial." + name);
    const MeanEstimate& total = sum.values.at("stress.inertial." + name);
    EXPECT_NEAR(f.mean, solid.mean / total.mean, 1e-12) << name;
    EXPECT_TRUE(std::isfinite(f.stderr_) && f.stderr_ > 0.0) << name;
    EXPECT_TRUE(sum.values.count("stress_fluidlike.inertial." + name)) << name;
  }
}

TEST(StressSplit, SolidlikeAndFluidlikeSumToTheTotal2D) { split_sums_to_total<2>(); }
TEST(StressSplit, SolidlikeAndFluidlikeSumToTheTotal3D) { split_sums_to_total<3>(); }

TEST(StressSplit, AgeDecidesBetweenSolidlikeAndFluidlike) {
  // With the age threshold above every contact's age, nothing is solidlike.
  const InstantSample<2> s = [] {
    InstantSample<2> out;
    const std::vector<PairSample<2>> pairs = {touching<2>(v3<2>(0.6, 0.8, 0), v3<2>(-2, 3, 0), false, 50)};
    accumulate_contacts(pairs, pairs.size(), 100, out);
    return out;
  }();
  EXPECT_EQ(s.solidlike_contacts, 0);
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      EXPECT_EQ(s.solidlike_contact_flux[a][b], 0.0);
      EXPECT_EQ(s.fluidlike_contact_flux[a][b], s.contact_flux[a][b]);
    }
}

}  // namespace
}  // namespace partflow
