// particles/ owns per-particle state in structure-of-arrays form: kinematics,
// accumulated forces and torques, sizes and inertias. It must not know about
// the box, contacts or how forces are computed.
#pragma once

#include <cstddef>
#include <vector>

#include "partflow/core/vec.hpp"

namespace partflow {

template <int Dim>
struct ParticleData {
  std::vector<Vec<Dim>> position;
  std::vector<Vec<Dim>> velocity;  // lab frame
  std::vector<Spin<Dim>> angular_velocity;
  std::vector<Vec<Dim>> force;
  std::vector<Spin<Dim>> torque;
  std::vector<double> radius;        // current radius (grows during random-grow)
  std::vector<double> final_radius;  // target radius of random-grow; = radius otherwise
  std::vector<double> mass;
  std::vector<double> inertia;  // I = 1/2 m R^2 (disk) or 2/5 m R^2 (sphere), of the final radius
  /// Displacement relative to the imposed shear flow since the last neighbor
  /// build: continuous across the Lees-Edwards boundary, so it measures how
  /// far a particle moved relative to its neighbours.
  std::vector<Vec<Dim>> nonaffine_displacement;

  std::size_t size() const { return position.size(); }

  void resize(std::size_t n) {
    position.resize(n);
    velocity.resize(n);
    angular_velocity.resize(n);
    force.resize(n);
    torque.resize(n);
    radius.resize(n);
    final_radius.resize(n);
    mass.resize(n);
    inertia.resize(n);
    nonaffine_displacement.resize(n);
  }

  /// Set sizes and derive mass and moment of inertia from the solid density
  /// (areal density in 2D).
  void set_particle(std::size_t p, double diameter, double density) {
    radius[p] = final_radius[p] = 0.5 * diameter;
    mass[p] = density * particle_volume<Dim>(diameter);
    inertia[p] = inertia_factor<Dim> * mass[p] * radius[p] * radius[p];
  }
};

}  // namespace partflow
