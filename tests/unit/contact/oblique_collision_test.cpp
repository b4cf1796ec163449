// Oblique collisions with friction, impulses measured in the contact frame
// step by step. Sliding regime: |F_t| = mu F_n at every step, so the
// tangential impulse is mu times the normal one. Sticking regime: the
// tangential spring holds for most of the contact, so the contact-point
// velocity follows the undamped tangential oscillator, v_t(end) = v_t(0)
// cos(omega_t T_bc) with omega_t^2 = K_s (1/m_i + 1/m_j + R_i^2/I_i +
// R_j^2/I_j) (Walton's tangential restitution for the spring-slider). Both: each spin change equals the torque
// impulse, and the angular momentum changes only by the O(delta) moment of
// the contact forces applied at arm R (Babic eq 2 uses the full radius, as
// LAMMPS gran/hooke/history does: docs/theory.md). With contact.torque_arm =
// "contact_point" (arms R - delta/2, LAMMPS pair granular) both forces act at
// one point and the angular momentum is conserved to round-off; a single
// force pass on an unequal pair checks both torques and the moment balance.
#include <gtest/gtest.h>

#include <cmath>

#include "../test_support.hpp"

namespace partflow {
namespace {

struct Oblique {
  double normal_impulse = 0, tangential_impulse = 0;  // on j, contact frame (t = z x n)
  double absolute_tangential_impulse = 0;
  double spin_change_j = 0, torque_impulse_j = 0;
  double arm_moment_j = 0;     // sum dt a_j F_t: the torque impulse on j is -this
  double internal_moment = 0;  // sum dt (a_i + a_j - |r|) F_t: the angular momentum changes by -this
  int contact_steps = 0, sliding_steps = 0;
  double max_overlap = 0;
  double angular_momentum_change = 0;
  double tangential_velocity_before = 0, tangential_velocity_after = 0;
  double mass = 0, inertia = 0;
};

template <int Dim>
void expect_balanced(const Vec<Dim>& on_i, const Vec<Dim>& on_j) {
  for (int a = 0; a < Dim; ++a) EXPECT_EQ(on_i[a], -on_j[a]);
}

template <int Dim>
double spin_z(const Spin<Dim>& w) {
  return w[spin_components<Dim> - 1];
}

template <int Dim>
double angular_momentum_z(const ParticleData<Dim>& p) {
  double l = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    l += p.mass[i] * (p.position[i][0] * p.velocity[i][1] - p.position[i][1] * p.velocity[i][0]) +
         p.inertia[i] * spin_z<Dim>(p.angular_velocity[i]);
  return l;
}

/// Tangential velocity of j's contact point relative to i's along t = (-n_y, n_x).
template <int Dim>
double contact_tangential_velocity(const ParticleData<Dim>& p) {
  Vec<Dim> r = p.position[1] - p.position[0];
  const double len = norm(r);
  const double nx = r[0] / len, ny = r[1] / len;
  const double vx = p.velocity[1][0] - p.velocity[0][0], vy = p.velocity[1][1] - p.velocity[0][1];
  // Spin contribution: w x (-R n) for j minus w x (R n) for i, along t.
  const double spin_part = -0.5 * (spin_z<Dim>(p.angular_velocity[1]) + spin_z<Dim>(p.angular_velocity[0]));
  return -ny * vx + nx * vy + spin_part;
}

/// Torque arm of a particle of radius R at overlap delta (the test's own
/// reading of contact.torque_arm).
double arm(TorqueArm a, double radius, double overlap) {
  return a == TorqueArm::radius ? radius : radius - 0.5 * overlap;
}

template <int Dim>
Oblique collide(double friction, double tangential_speed, TorqueArm torque_arm = TorqueArm::radius) {
  // The tangential velocity comes from equal spins, not from translation, so
  // that the contact normal barely rotates during the contact.
  // e = 1: the normal force is purely elastic, so both friction limits
  // coincide and J_t = mu J_n holds exactly while sliding.
  RunConfig c = test_support::contact_config(Dim, 1.0, friction);
  c.run.dt_fraction = 1.0 / 1000.0;
  c.contact.torque_arm = torque_arm;
  Vec<Dim> xi = test_support::uniform<Dim>(5.0), xj = xi;
  xj[0] += 1.0 + 1e-9;
  Vec<Dim> vi{}, vj{};
  vj[0] = -1.0;
  Spin<Dim> w{};
  w[spin_components<Dim> - 1] = -tangential_speed;  // contact point: -R (w_i + w_j) = +tangential_speed
  PreparedRun<Dim> sim_run = prepare<Dim>(c, test_support::make_particles<Dim>({{xi, vi, 1.0, w}, {xj, vj, 1.0, w}}),
                                          test_support::still_box<Dim>(10.0));
  Simulation<Dim>& sim = sim_run.simulation;
  const auto& p = sim.particles();
  const double dt = sim_run.plan.engine.dt;
  Oblique o;
  o.mass = p.mass[1];
  o.inertia = p.inertia[1];
  o.tangential_velocity_before = contact_tangential_velocity<Dim>(p);
  const double l0 = angular_momentum_z(p), w0 = spin_z<Dim>(p.angular_velocity[1]);
  bool touched = false;
  for (int s = 0; s < 200000; ++s) {
    sim.step();
    Vec<Dim> r = p.position[1] - p.position[0];
    const double len = norm(r);
    const double nx = r[0] / len, ny = r[1] / len;
    const double fn = p.force[1][0] * nx + p.force[1][1] * ny;
    const double ft = -ny * p.force[1][0] + nx * p.force[1][1];
    o.normal_impulse += dt * fn;
    o.tangential_impulse += dt * ft;
    o.absolute_tangential_impulse += dt * std::abs(ft);
    o.torque_impulse_j += dt * spin_z<Dim>(p.torque[1]);
    if (len < 1.0) {
      const double overlap = 1.0 - len, a = arm(torque_arm, 0.5, overlap);
      o.arm_moment_j += dt * a * ft;
      o.internal_moment += dt * (2.0 * a - len) * ft;
      touched = true;
      ++o.contact_steps;
      o.max_overlap = std::max(o.max_overlap, 1.0 - len);
      if (std::abs(ft) >= friction * fn * (1.0 - 1e-9)) ++o.sliding_steps;
    } else if (touched) {
      break;
    }
  }
  o.spin_change_j = spin_z<Dim>(p.angular_velocity[1]) - w0;
  o.angular_momentum_change = angular_momentum_z(p) - l0;
  o.tangential_velocity_after = contact_tangential_velocity<Dim>(p);
  return o;
}

template <int Dim>
void common_checks(const Oblique& o) {
  // Velocity Verlet applies each step's torque in two half kicks, so the
  // spin change equals the summed torque impulse to round-off; the torque
  // on j is the moment of F_t at arm -a_j n: tau_z = -a_j F_t.
  EXPECT_NEAR(o.spin_change_j, o.torque_impulse_j / o.inertia, 1e-10);
  EXPECT_NEAR(o.torque_impulse_j, -o.arm_moment_j, 1e-12);
  // Arms of R instead of |r|/2 leave an internal moment -delta n x F_t:
  // |dL| <= delta_max int |F_t| dt, and velocity Verlet makes dL exactly
  // -sum dt (a_i + a_j - |r|) F_t (zero for the contact-point arms).
  EXPECT_LE(std::abs(o.angular_momentum_change), o.max_overlap * o.absolute_tangential_impulse + 1e-12);
  EXPECT_NEAR(o.angular_momentum_change, -o.internal_moment, 1e-6 * o.max_overlap * o.absolute_tangential_impulse);
  // J_n = 2 m_eff v_n = m for e = 1, to the O(dt^2) of the integrator and
  // the slight rotation of the normal as friction sets the pair moving in y.
  EXPECT_NEAR(o.normal_impulse, o.mass, 2e-3 * o.mass);
}

template <int Dim>
void sliding_regime() {
  const Oblique o = collide<Dim>(0.1, 2.0);
  EXPECT_EQ(o.sliding_steps, o.contact_steps);
  EXPECT_NEAR(-o.tangential_impulse, 0.1 * o.normal_impulse, 1e-9);
  common_checks<Dim>(o);
  // Sliding keeps the sign of the tangential velocity (no reversal).
  EXPECT_GT(o.tangential_velocity_after * o.tangential_velocity_before, 0.0);
}

template <int Dim>
void sticking_regime() {
  const Oblique o = collide<Dim>(1.0, 0.001);
  // The slider engages only as the normal force vanishes at the very end.
  EXPECT_LT(o.sliding_steps, o.contact_steps / 10);
  EXPECT_LT(std::abs(o.tangential_impulse), 0.5 * 1.0 * o.normal_impulse);
  common_checks<Dim>(o);
  // Equal particles: omega_t^2 = K_s (2/m + 2 R^2/I), omega_n^2 = 2 k/m,
  // contact time pi/omega_n (e = 1). The late sliding and the discrete
  // contact time shift the phase slightly: 0.02 in v_t(end)/v_t(0).
  const double r2_over_i = 0.25 / o.inertia;
  const double omega_t = std::sqrt(0.8 * 1e4 * (2.0 / o.mass + 2.0 * r2_over_i));
  const double omega_n = std::sqrt(2.0 * 1e4 / o.mass);
  EXPECT_NEAR(o.tangential_velocity_after / o.tangential_velocity_before, std::cos(omega_t * pi / omega_n), 0.02);
}

/// The sliding collision with the contact-point arm: the torque arm is
/// R - delta/2, and the angular momentum is conserved to round-off, while
/// the radius arm changes it by about delta_max J_t.
template <int Dim>
void contact_point_arm() {
  const Oblique radius = collide<Dim>(0.1, 2.0);
  const Oblique point = collide<Dim>(0.1, 2.0, TorqueArm::contact_point);
  common_checks<Dim>(point);
  const double bound = point.max_overlap * point.absolute_tangential_impulse;
  EXPECT_LT(std::abs(point.angular_momentum_change), 1e-6 * bound);
  EXPECT_GT(std::abs(radius.angular_momentum_change), 0.3 * bound);
  // The shorter arm takes less spin out of j: by int delta/2 F_t dt, ~ 0.3 % here.
  EXPECT_GT(std::abs(radius.spin_change_j) - std::abs(point.spin_change_j), 0.1 * bound / point.inertia);
}

/// One force pass on an unequal, overlapping pair (d = 1 and 1.6) with a
/// tangential velocity: the force on j is F = F_n n + F_t, the torques are
/// a (F x n) with a = R - delta/2 for each particle (contact_point) or R
/// (radius), and only the contact-point arms balance the moment of the
/// forces, x_i x F_i + x_j x F_j + T_i + T_j = 0.
template <int Dim>
void unequal_pair_torques(TorqueArm torque_arm) {
  RunConfig c = test_support::contact_config(Dim, 0.7, 0.5);
  c.contact.tangential_damping_ratio = 0.3;
  c.contact.torque_arm = torque_arm;
  const double ri = 0.5, rj = 0.8, delta = 0.03;
  Vec<Dim> xi = test_support::uniform<Dim>(4.0), xj = xi;
  Vec<Dim> n{};
  n[0] = 0.6;
  n[1] = 0.8;
  xj += (ri + rj - delta) * n;
  Vec<Dim> vj{};
  vj[0] = 0.7;  // mostly tangential
  Spin<Dim> wi{}, wj{};
  wi[spin_components<Dim> - 1] = 1.5;
  wj[0] = -0.4;  // (in 2D the same z spin; in 3D an x spin as well)
  PreparedRun<Dim> run =
      prepare<Dim>(c, test_support::make_particles<Dim>({{xi, {}, 2.0 * ri, wi}, {xj, vj, 2.0 * rj, wj}}),
                   test_support::still_box<Dim>(10.0));
  const auto& p = run.simulation.particles();  // forces of the construction's force pass
  const Vec<Dim> f = p.force[1];
  expect_balanced(p.force[0], f);
  const double ft = norm(f - dot(f, n) * n);
  ASSERT_GT(ft, 0.05 * norm(f));  // a real tangential force
  const Spin<Dim> fxn = torque_of(f, n);
  const double ai = arm(torque_arm, ri, delta), aj = arm(torque_arm, rj, delta);
  Spin<Dim> moment = p.torque[0] + p.torque[1];
  moment += torque_of(p.position[0], p.force[0]);
  moment += torque_of(p.position[1], p.force[1]);
  for (int a = 0; a < spin_components<Dim>; ++a) {
    EXPECT_NEAR(p.torque[0][a], ai * fxn[a], 1e-13 * norm(f));
    EXPECT_NEAR(p.torque[1][a], aj * fxn[a], 1e-13 * norm(f));
    const double expected = torque_arm == TorqueArm::contact_point ? 0.0 : delta * fxn[a];
    EXPECT_NEAR(moment[a], expected, 1e-12 * norm(f));
  }
}

TEST(ObliqueCollision, ContactPointArmConservesAngularMomentum2D) { contact_point_arm<2>(); }
TEST(ObliqueCollision, ContactPointArmConservesAngularMomentum3D) { contact_point_arm<3>(); }
TEST(ObliqueCollision, UnequalPairTorqueArms2D) {
  unequal_pair_torques<2>(TorqueArm::radius);
  unequal_pair_torques<2>(TorqueArm::contact_point);
}
TEST(ObliqueCollision, UnequalPairTorqueArms3D) {
  unequal_pair_torques<3>(TorqueArm::radius);
  unequal_pair_torques<3>(TorqueArm::contact_point);
}
TEST(ObliqueCollision, SlidingRegime2D) { sliding_regime<2>(); }
TEST(ObliqueCollision, SlidingRegime3D) { sliding_regime<3>(); }
TEST(ObliqueCollision, StickingRegime2D) { sticking_regime<2>(); }
TEST(ObliqueCollision, StickingRegime3D) { sticking_regime<3>(); }

}  // namespace
}  // namespace partflow
