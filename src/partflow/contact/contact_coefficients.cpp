#include "partflow/contact/contact_coefficients.hpp"

namespace partflow {

AnyContactLaw make_contact_law(const ContactCoefficients& c) {
  const ViscousDashpot dashpot{c.damping_ratio};
  const SpringSlider slider{c.tangential_stiffness, c.tangential_damping_ratio, c.friction, c.friction_limit};
  const double shift = arm_shift_per_overlap(c.torque_arm);
  switch (c.model) {
    case NormalModel::hertz:
      return ContactLaw<HertzSpring>{{c.stiffness}, dashpot, slider, c.spring_form, c.tensile_normal_force, shift};
    case NormalModel::power:
      return ContactLaw<PowerSpring>{{c.stiffness, c.exponent}, dashpot, slider, c.spring_form,
                                     c.tensile_normal_force,    shift};
    case NormalModel::linear:
      break;
  }
  return ContactLaw<LinearSpring>{{c.stiffness}, dashpot, slider, c.spring_form, c.tensile_normal_force, shift};
}

const char* to_string(NormalModel m) {
  switch (m) {
    case NormalModel::linear:
      return "linear";
    case NormalModel::hertz:
      return "hertz";
    case NormalModel::power:
      return "power";
  }
  return "?";
}

}  // namespace partflow
