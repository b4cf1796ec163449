// ContactLaw::evaluate on hand-built geometries against the force laws
// written out by hand: Babic et al. (1990) eqs 4-7 and A22 for the linear
// spring-dashpot with the Cundall-Strack spring-slider; seed 000's factor
// f(delta/d) multiplying every force of the contact for Hertz (f =
// sqrt(delta/d)) and the power law (f = (delta/d)^(n-1), Campbell 2002 eq
// 6.3), with d the harmonic contact diameter. Also the i <-> j
// antisymmetry, the Measure = true/false equality, both friction limits,
// the incremental normal spring, tensile_normal_force = false, the
// tangential dashpot and the torque-arm shift the kernel applies.
#include "partflow/contact/contact_law.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "partflow/contact/contact_coefficients.hpp"

namespace partflow {
namespace {

/// Coefficients of a test law in the user's terms.
struct LawSpec {
  double k = 1e4;                   // normal stiffness k (K_n)
  double tangential_ratio = 0.8;    // K_s / k
  double restitution = 0.7;         // sets zeta_n (Babic eq 7)
  double tangential_damping = 0.0;  // zeta_s
  double friction = 0.5;
  FrictionLimit limit = FrictionLimit::elastic;
  NormalSpring form = NormalSpring::overlap;
  bool tensile = true;
};

/// The one place the tests build a ContactLaw (so that a change in how laws
/// are assembled from their coefficients is a one-place fix here).
template <class Normal>
ContactLaw<Normal> make_law(const Normal& normal, const LawSpec& s) {
  return ContactLaw<Normal>{normal, ViscousDashpot{damping_ratio_from_restitution(s.restitution)},
                            SpringSlider{s.tangential_ratio * s.k, s.tangential_damping, s.friction, s.limit}, s.form,
                            s.tensile};
}

template <int Dim>
Vec<Dim> unit(Vec<Dim> v) {
  return (1.0 / norm(v)) * v;
}

/// A touching pair: normal n (from i to j), overlap, the relative velocity
/// of j's contact point, reduced mass, stiffness (for sqrt(m_eff k)) and
/// contact diameter.
template <int Dim>
ContactGeometry<Dim> geometry(const Vec<Dim>& n, double overlap, const Vec<Dim>& v, double m_eff, double k,
                              double diameter, double onset = 0.0) {
  ContactGeometry<Dim> g;
  g.normal = n;
  g.overlap = overlap;
  g.onset_overlap = onset;
  g.damping_scale = std::sqrt(m_eff * k);
  g.contact_diameter = diameter;
  g.relative_velocity = v;
  g.normal_velocity = dot(v, n);
  g.tangential_velocity = v - g.normal_velocity * n;
  return g;
}

/// The same contact seen from the other particle: normal and relative
/// velocity reversed.
template <int Dim>
ContactGeometry<Dim> swapped(const ContactGeometry<Dim>& g) {
  ContactGeometry<Dim> s = g;
  s.normal = -1.0 * g.normal;
  s.relative_velocity = -1.0 * g.relative_velocity;
  s.tangential_velocity = -1.0 * g.tangential_velocity;
  return s;  // normal_velocity = (-v).(-n) is unchanged
}

template <int Dim>
Vec<Dim> direction_a() {
  if constexpr (Dim == 2)
    return unit<2>({{0.6, -0.8}});
  else
    return unit<3>({{0.3, -0.5, 0.81}});
}
/// A unit vector perpendicular to direction_a.
template <int Dim>
Vec<Dim> direction_t() {
  const Vec<Dim> n = direction_a<Dim>();
  Vec<Dim> t{};
  t[0] = 1.0;
  return unit<Dim>(t - dot(t, n) * n);
}

constexpr double m_eff = 0.3, dt = 1e-4;

template <int Dim>
void expect_vec_near(const Vec<Dim>& a, const Vec<Dim>& b, double tol) {
  for (int c = 0; c < Dim; ++c) EXPECT_NEAR(a[c], b[c], tol) << "component " << c;
}

// ---------------------------------------------------------------- normal force

/// F_n = f (k delta - C_n v_n), C_n = 2 zeta_n sqrt(m_eff k), the spring
/// part f k delta, the stored energy and the damping power, for a pair that
/// approaches with no tangential motion.
template <int Dim, class Normal>
void check_normal(const Normal& normal, double f, double energy, double diameter, double v_n) {
  const LawSpec spec;
  const auto law = make_law(normal, spec);
  const Vec<Dim> n = direction_a<Dim>();
  const double delta = 0.012;
  const auto g = geometry<Dim>(n, delta, v_n * n, m_eff, spec.k, diameter);
  Vec<Dim> spring{};
  const auto out = law.template evaluate<true>(g, dt, spring);
  const double zeta = damping_ratio_from_restitution(spec.restitution);
  const double cn = 2.0 * zeta * std::sqrt(m_eff * spec.k);
  const double fn = f * (spec.k * delta - cn * v_n);
  EXPECT_NEAR(out.normal_spring_force, f * spec.k * delta, 1e-12 * spec.k * delta);
  EXPECT_NEAR(out.normal_force, fn, 1e-12 * std::abs(fn));
  expect_vec_near(out.force, fn * n, 1e-12 * std::abs(fn));
  EXPECT_NEAR(out.normal_potential_energy, energy, 1e-12 * energy);
  EXPECT_NEAR(out.normal_damping_power, f * cn * v_n * v_n, 1e-12 * f * cn * v_n * v_n);
  EXPECT_NEAR(out.tangential_force, 0.0, 1e-15);
  EXPECT_FALSE(out.sliding);
}

template <int Dim>
void normal_laws() {
  const double k = 1e4, delta = 0.012;
  const double d = 4.0 * 0.5 * 0.8 / (0.5 + 0.8);  // harmonic contact diameter of d = 1 and 1.6
  for (double v_n : {-0.7, 0.4}) {
    SCOPED_TRACE(::testing::Message() << Dim << "D, v_n = " << v_n);
    check_normal<Dim>(LinearSpring{k}, 1.0, 0.5 * k * delta * delta, d, v_n);
    const double fh = std::sqrt(delta / d);
    // Hertz: V = int_0^delta k sqrt(x/d) x dx = (2/5) k sqrt(delta/d) delta^2.
    check_normal<Dim>(HertzSpring{k}, fh, 0.4 * k * fh * delta * delta, d, v_n);
    for (double e : {1.3, 2.0}) {
      const double fp = std::pow(delta / d, e - 1.0);
      check_normal<Dim>(PowerSpring{k, e}, fp, k * fp * delta * delta / (e + 1.0), d, v_n);
    }
  }
}
TEST(ContactLaw, NormalForceOfEachLaw2D) { normal_laws<2>(); }
TEST(ContactLaw, NormalForceOfEachLaw3D) { normal_laws<3>(); }

TEST(ContactLaw, ElasticEnergyIsThePotentialOfTheSpringForce) {
  // dV/ddelta = f k delta for each law (central difference).
  const double k = 1e4, d = 1.3, h = 1e-7;
  auto check = [&](const auto& law) {
    for (double delta : {1e-4, 0.01, 0.05}) {
      const double dv = (law.elastic_energy(delta + h, d) - law.elastic_energy(delta - h, d)) / (2.0 * h);
      EXPECT_NEAR(dv, law.factor(delta, d) * k * delta, 1e-6 * k * delta) << "delta = " << delta;
    }
  };
  check(LinearSpring{k});
  check(HertzSpring{k});
  check(PowerSpring{k, 1.3});
  check(PowerSpring{k, 2.5});
}

/// The power law with n = 1 is the linear law and with n = 1.5 the Hertz
/// law: every output of evaluate agrees, sliding or not.
template <int Dim>
void power_law_special_cases() {
  LawSpec spec;
  spec.tangential_damping = 0.3;
  const Vec<Dim> n = direction_a<Dim>(), t = direction_t<Dim>();
  for (double vt : {0.05, 50.0}) {  // sticking, sliding
    const auto g = geometry<Dim>(n, 0.02, -0.5 * n + vt * t, m_eff, spec.k, 1.2);
    auto compare = [&](const auto& reference, const auto& power) {
      Vec<Dim> s1 = 1e-4 * t, s2 = 1e-4 * t;
      const auto a = reference.template evaluate<true>(g, dt, s1);
      const auto b = power.template evaluate<true>(g, dt, s2);
      expect_vec_near(a.force, b.force, 1e-12 * norm(a.force));
      expect_vec_near(s1, s2, 1e-12 * norm(s1));
      EXPECT_EQ(a.sliding, b.sliding);
      EXPECT_NEAR(a.normal_potential_energy, b.normal_potential_energy, 1e-12 * a.normal_potential_energy);
      EXPECT_NEAR(a.tangential_potential_energy, b.tangential_potential_energy,
                  1e-12 * a.tangential_potential_energy + 1e-300);
      EXPECT_NEAR(a.normal_damping_power, b.normal_damping_power, 1e-12 * a.normal_damping_power);
      EXPECT_NEAR(a.friction_power, b.friction_power, 1e-12 * std::abs(a.friction_power));
    };
    SCOPED_TRACE(::testing::Message() << Dim << "D, v_t = " << vt);
    compare(make_law(LinearSpring{spec.k}, spec), make_law(PowerSpring{spec.k, 1.0}, spec));
    compare(make_law(HertzSpring{spec.k}, spec), make_law(PowerSpring{spec.k, 1.5}, spec));
  }
}
TEST(ContactLaw, PowerLawReducesToLinearAndHertz2D) { power_law_special_cases<2>(); }
TEST(ContactLaw, PowerLawReducesToLinearAndHertz3D) { power_law_special_cases<3>(); }

TEST(ContactLaw, IncrementalSpringStartsFromTheOnsetOverlap) {
  // Babic eq 4 integrated from the first step of contact: F_s = f k (delta - delta_0).
  LawSpec spec;
  spec.form = NormalSpring::incremental;
  const Vec<3> n = direction_a<3>();
  const double delta = 0.02, onset = 0.006, d = 1.0;
  const auto g = geometry<3>(n, delta, -0.3 * n, m_eff, spec.k, d, onset);
  const double cn = 2.0 * damping_ratio_from_restitution(spec.restitution) * std::sqrt(m_eff * spec.k);
  {
    Vec<3> spring{};
    const auto out = make_law(LinearSpring{spec.k}, spec).evaluate<true>(g, dt, spring);
    EXPECT_NEAR(out.normal_spring_force, spec.k * (delta - onset), 1e-12 * spec.k);
    EXPECT_NEAR(out.normal_force, spec.k * (delta - onset) + cn * 0.3, 1e-12 * spec.k);
    // The stored energy is that of the spring that acts, 1/2 k (delta - delta_0)^2,
    // not 1/2 k delta^2 (which would break the energy balance of this variant).
    EXPECT_NEAR(out.normal_potential_energy, 0.5 * spec.k * (delta - onset) * (delta - onset), 1e-15 * spec.k);
  }
  {
    Vec<3> spring{};
    const double f = std::sqrt(delta / d);  // the factor still follows the whole overlap
    const auto out = make_law(HertzSpring{spec.k}, spec).evaluate<true>(g, dt, spring);
    EXPECT_NEAR(out.normal_spring_force, f * spec.k * (delta - onset), 1e-12 * spec.k);
    EXPECT_NEAR(out.normal_force, f * (spec.k * (delta - onset) + cn * 0.3), 1e-12 * spec.k);
  }
  // The overlap form ignores the onset.
  spec.form = NormalSpring::overlap;
  Vec<3> spring{};
  EXPECT_NEAR(make_law(LinearSpring{spec.k}, spec).evaluate<true>(g, dt, spring).normal_spring_force, spec.k * delta,
              1e-12 * spec.k);
}

TEST(ContactLaw, NonTensileNormalForceIsClampedAtZero) {
  // A fast-separating pair: k delta - C_n v_n < 0. With tensile_normal_force
  // the dashpot pulls; without, F_n = 0, and the total-force friction limit
  // is zero (a sliding contact carries no tangential force) while the
  // elastic limit mu f k delta is not.
  const Vec<2> n = direction_a<2>(), t = direction_t<2>();
  const double delta = 0.001, v_n = 5.0;
  LawSpec spec;
  const auto g = geometry<2>(n, delta, v_n * n + 0.2 * t, m_eff, spec.k, 1.0);
  const double cn = 2.0 * damping_ratio_from_restitution(spec.restitution) * std::sqrt(m_eff * spec.k);
  ASSERT_LT(spec.k * delta - cn * v_n, 0.0);
  {
    // Tensile: the dashpot pulls, and the total-force limit mu max(F_n, 0)
    // is zero (not mu |F_n|), so the contact slides carrying no tangential force.
    spec.limit = FrictionLimit::total;
    Vec<2> spring = 1e-3 * t;
    const auto out = make_law(LinearSpring{spec.k}, spec).evaluate<true>(g, dt, spring);
    EXPECT_NEAR(out.normal_force, spec.k * delta - cn * v_n, 1e-12 * spec.k);
    EXPECT_TRUE(out.sliding);
    expect_vec_near(out.force, out.normal_force * n, 1e-12 * spec.k);
  }
  {
    // The same contact under LAMMPS' cap mu |F_n|: it keeps a tangential
    // force mu |k delta - C_n v_n| (= 26) along the trial direction -t (the
    // spring 1e-2 t alone would carry 80).
    spec.limit = FrictionLimit::total_absolute;
    Vec<2> spring = 1e-2 * t;
    const double cap = spec.friction * std::abs(spec.k * delta - cn * v_n);
    ASSERT_LT(cap, spec.tangential_ratio * spec.k * norm(spring));
    const auto out = make_law(LinearSpring{spec.k}, spec).evaluate<true>(g, dt, spring);
    EXPECT_TRUE(out.sliding);
    expect_vec_near(out.force - out.normal_force * n, -cap * t, 1e-12 * spec.k);
    EXPECT_NEAR(out.tangential_force, cap, 1e-12 * spec.k);
    expect_vec_near(spring, (cap / (spec.tangential_ratio * spec.k)) * t, 1e-15);
  }
  spec.tensile = false;
  for (FrictionLimit limit : {FrictionLimit::elastic, FrictionLimit::total, FrictionLimit::total_absolute}) {
    spec.limit = limit;
    Vec<2> spring = 1e-3 * t;
    const auto out = make_law(LinearSpring{spec.k}, spec).evaluate<true>(g, dt, spring);
    EXPECT_EQ(out.normal_force, 0.0);
    EXPECT_NEAR(dot(out.force, n), 0.0, 1e-12);
    const double cap = limit == FrictionLimit::elastic ? spec.friction * spec.k * delta : 0.0;
    EXPECT_TRUE(out.sliding);
    EXPECT_NEAR(norm(out.force), cap, 1e-12 * spec.k * delta);
  }
}

// ------------------------------------------------------------ tangential force

/// Sticking: F_t = -f K_s s - f C_s v_t with s = s_old + v_t dt (Babic eq 5)
/// and C_s = 2 zeta_s sqrt(m_eff k) (Babic eq 6 with the reduced mass).
template <int Dim, class Normal>
void check_sticking(const Normal& normal, double f, double diameter) {
  LawSpec spec;
  spec.tangential_damping = 0.4;
  spec.friction = 10.0;  // far from the limit
  const auto law = make_law(normal, spec);
  const Vec<Dim> n = direction_a<Dim>(), t = direction_t<Dim>();
  const double delta = 0.01, vt = 0.3;
  const auto g = geometry<Dim>(n, delta, -0.2 * n + vt * t, m_eff, spec.k, diameter);
  const Vec<Dim> s0 = 2e-4 * t;
  Vec<Dim> spring = s0;
  const auto out = law.template evaluate<true>(g, dt, spring);
  const Vec<Dim> s1 = s0 + (dt * vt) * t;
  const double ks = f * spec.tangential_ratio * spec.k;
  const double cs = f * 2.0 * spec.tangential_damping * std::sqrt(m_eff * spec.k);
  const Vec<Dim> ft = -(ks * s1) - (cs * vt) * t;
  EXPECT_FALSE(out.sliding);
  expect_vec_near(spring, s1, 1e-15);
  expect_vec_near(out.force - out.normal_force * n, ft, 1e-12 * norm(ft));
  EXPECT_NEAR(out.tangential_force, norm(ft), 1e-12 * norm(ft));
  EXPECT_NEAR(out.tangential_potential_energy, 0.5 * ks * dot(s1, s1), 1e-12 * ks * dot(s1, s1));
  EXPECT_NEAR(out.tangential_damping_power, cs * vt * vt, 1e-12 * cs * vt * vt);
  EXPECT_EQ(out.friction_power, 0.0);
}

template <int Dim>
void sticking_laws() {
  const double d = 4.0 * 0.5 * 0.35 / 0.85;  // harmonic contact diameter of d = 1 and 0.7
  check_sticking<Dim>(LinearSpring{1e4}, 1.0, d);
  check_sticking<Dim>(HertzSpring{1e4}, std::sqrt(0.01 / d), d);
  check_sticking<Dim>(PowerSpring{1e4, 1.3}, std::pow(0.01 / d, 0.3), d);
}
TEST(ContactLaw, StickingSpringAndTangentialDashpot2D) { sticking_laws<2>(); }
TEST(ContactLaw, StickingSpringAndTangentialDashpot3D) { sticking_laws<3>(); }

TEST(ContactLaw, StoredSpringIsRotatedIntoTheTangentPlaneKeepingItsLength) {
  LawSpec spec;
  spec.friction = 10.0;
  const Vec<3> n = direction_a<3>(), t = direction_t<3>();
  Vec<3> spring = 3e-4 * t + 1e-4 * n;  // the contact rolled: part of it now lies along n
  const double length = norm(spring);
  const auto g = geometry<3>(n, 0.01, -0.1 * n, m_eff, spec.k, 1.0);  // no tangential motion
  const auto out = make_law(LinearSpring{spec.k}, spec).evaluate<true>(g, dt, spring);
  EXPECT_NEAR(dot(spring, n), 0.0, 1e-18);
  EXPECT_NEAR(norm(spring), length, 1e-15);
  expect_vec_near(out.force - out.normal_force * n, -(spec.tangential_ratio * spec.k) * spring, 1e-12);
}

/// The Coulomb limit |F_t| <= mu F_lim with F_lim the spring part f k delta
/// (elastic, Babic eq A22), max(F_n, 0) with the dashpot (total) or |F_n|
/// (total_absolute, the same as total here since F_n > 0). With
/// e < 1 and the pair approaching, F_n > f k delta: a trial force between
/// the two caps slides under the elastic limit and sticks under the total
/// one; receding, the reverse. Sliding puts the force at the cap along the
/// trial direction and resets the spring to carry it.
template <int Dim, class Normal>
void friction_limits(const Normal& normal, double f) {
  const Vec<Dim> n = direction_a<Dim>(), t = direction_t<Dim>();
  const double delta = 0.01, k = 1e4, d = 1.0;
  for (double v_n : {-3.0, 3.0}) {
    SCOPED_TRACE(::testing::Message() << Dim << "D, v_n = " << v_n);
    LawSpec spec;
    const double cn = 2.0 * damping_ratio_from_restitution(spec.restitution) * std::sqrt(m_eff * k);
    const double elastic = f * k * delta, total = f * (k * delta - cn * v_n);
    ASSERT_GT(std::abs(total - elastic), 0.2 * elastic);  // the limits differ
    const double ks = f * spec.tangential_ratio * k;
    const double trial = spec.friction * 0.5 * (elastic + total);  // between the two caps
    const Vec<Dim> s0 = (-trial / ks) * t;                         // spring that alone carries the trial force along +t
    const auto g = geometry<Dim>(n, delta, v_n * n, m_eff, k, d);
    ASSERT_GT(total, 0.0);
    for (FrictionLimit limit : {FrictionLimit::elastic, FrictionLimit::total, FrictionLimit::total_absolute}) {
      spec.limit = limit;
      Vec<Dim> spring = s0;
      const auto out = make_law(normal, spec).template evaluate<true>(g, dt, spring);
      const double cap = spec.friction * (limit == FrictionLimit::elastic ? elastic : total);
      const Vec<Dim> ft = out.force - out.normal_force * n;
      SCOPED_TRACE(::testing::Message() << "limit " << static_cast<int>(limit));
      EXPECT_EQ(out.sliding, trial > cap);
      const double expected = std::min(trial, cap);
      expect_vec_near(ft, expected * t, 1e-12 * trial);
      expect_vec_near(spring, (-expected / ks) * t, 1e-12 * norm(s0));
      if (out.sliding) {
        // The slider dissipates cap x slip; here the slip is (trial - cap)/ks in one step.
        EXPECT_NEAR(out.friction_power, cap * (trial - cap) / ks / dt, 1e-9 * cap * trial / ks / dt);
      }
    }
  }
}
TEST(ContactLaw, BothFrictionLimits2D) {
  friction_limits<2>(LinearSpring{1e4}, 1.0);
  friction_limits<2>(HertzSpring{1e4}, std::sqrt(0.01));
}
TEST(ContactLaw, BothFrictionLimits3D) {
  friction_limits<3>(LinearSpring{1e4}, 1.0);
  friction_limits<3>(PowerSpring{1e4, 1.3}, std::pow(0.01, 0.3));
}

TEST(ContactLaw, SlidingForceIsAtTheCapAlongTheTrialDirection) {
  // Spring zero, a fast tangential velocity: the trial force -K_s v_t dt - C_s v_t
  // exceeds mu f k delta; the force is the cap along -v_t, with no damping power.
  LawSpec spec;
  spec.tangential_damping = 0.5;
  const Vec<3> n = direction_a<3>(), t = direction_t<3>();
  const double delta = 0.01, d = 1.3, f = std::sqrt(delta / d);
  const auto g = geometry<3>(n, delta, -0.1 * n + 40.0 * t, m_eff, spec.k, d);
  Vec<3> spring{};
  const auto out = make_law(HertzSpring{spec.k}, spec).evaluate<true>(g, dt, spring);
  const double cap = spec.friction * f * spec.k * delta;
  EXPECT_TRUE(out.sliding);
  expect_vec_near(out.force - out.normal_force * n, -cap * t, 1e-12 * cap);
  EXPECT_NEAR(out.tangential_force, cap, 1e-12 * cap);
  EXPECT_EQ(out.tangential_damping_power, 0.0);
  EXPECT_NEAR(out.friction_power_sliding_velocity, cap * 40.0, 1e-9 * cap * 40.0);
  expect_vec_near(spring, (cap / (f * spec.tangential_ratio * spec.k)) * t, 1e-15);
}

TEST(ContactLaw, TorqueArmShiftFromTheCoefficients) {
  // contact.torque_arm reaches the law through make_contact_law: the arms
  // are R - shift with shift = delta/2 at the contact point (LAMMPS pair
  // granular) and exactly 0 for the radius arm, every law. The kernel's use
  // of it is tested in oblique_collision_test.cpp and sim/thread_split_test.cpp.
  for (NormalModel model : {NormalModel::linear, NormalModel::hertz, NormalModel::power}) {
    ContactCoefficients c;
    c.model = model;
    c.stiffness = 1e4;
    c.exponent = 1.3;
    for (TorqueArm arm : {TorqueArm::radius, TorqueArm::contact_point}) {
      c.torque_arm = arm;
      const double expected = arm == TorqueArm::contact_point ? 0.5 * 0.037 : 0.0;
      std::visit([&](const auto& law) { EXPECT_EQ(law.torque_arm_shift(0.037), expected) << to_string(model); },
                 make_contact_law(c));
    }
  }
}

// ------------------------------------------------------------------ symmetries

/// Seen from j, the same contact gives the opposite force on the partner
/// (Newton's third law), the opposite spring and the same scalars; and the
/// force with Measure = false equals the measured one bit for bit.
template <int Dim, class Normal>
void symmetries(const Normal& normal) {
  LawSpec spec;
  spec.tangential_damping = 0.2;
  const Vec<Dim> n = direction_a<Dim>(), t = direction_t<Dim>();
  for (double vt : {0.2, 30.0}) {
    for (FrictionLimit limit : {FrictionLimit::elastic, FrictionLimit::total, FrictionLimit::total_absolute}) {
      spec.limit = limit;
      const auto law = make_law(normal, spec);
      SCOPED_TRACE(::testing::Message() << Dim << "D, v_t = " << vt << ", limit " << static_cast<int>(limit));
      Vec<Dim> other{};
      if constexpr (Dim == 3) other = unit<3>(cross(n, t));
      const auto g = geometry<Dim>(n, 0.015, -0.4 * n + vt * t + 0.1 * vt * other, m_eff, spec.k, 0.9);
      const Vec<Dim> s0 = 3e-4 * t - 1e-4 * other;
      Vec<Dim> s_ij = s0, s_ji = -1.0 * s0, s_fast = s0;
      const auto a = law.template evaluate<true>(g, dt, s_ij);
      const auto b = law.template evaluate<true>(swapped(g), dt, s_ji);
      const auto c = law.template evaluate<false>(g, dt, s_fast);
      expect_vec_near(b.force, -1.0 * a.force, 1e-12 * norm(a.force));
      expect_vec_near(s_ji, -1.0 * s_ij, 1e-15);
      EXPECT_EQ(a.sliding, b.sliding);
      EXPECT_NEAR(a.normal_force, b.normal_force, 1e-12 * std::abs(a.normal_force));
      EXPECT_NEAR(a.friction_power, b.friction_power, 1e-9 * std::abs(a.friction_power));
      EXPECT_NEAR(a.tangential_damping_power, b.tangential_damping_power, 1e-12 * a.tangential_damping_power);
      for (int d = 0; d < Dim; ++d) {
        EXPECT_EQ(c.force[d], a.force[d]);
        EXPECT_EQ(s_fast[d], s_ij[d]);
      }
      EXPECT_EQ(c.sliding, a.sliding);
      EXPECT_EQ(c.normal_force, a.normal_force);
    }
  }
}
TEST(ContactLaw, AntisymmetricAndMeasureIndependent2D) {
  symmetries<2>(LinearSpring{1e4});
  symmetries<2>(HertzSpring{1e4});
  symmetries<2>(PowerSpring{1e4, 1.3});
}
TEST(ContactLaw, AntisymmetricAndMeasureIndependent3D) {
  symmetries<3>(LinearSpring{1e4});
  symmetries<3>(HertzSpring{1e4});
  symmetries<3>(PowerSpring{1e4, 2.0});
}

}  // namespace
}  // namespace partflow
