#include "runtime/multibody/robot_binding.hpp"

#include <stdexcept>

namespace runtime {

int RobotBinding::frameIndex(const std::string& frame_name) const {
  for (int i = 0; i < nFrames(); ++i)
    if (frames[i].name == frame_name) return i;
  return -1;
}

int RobotBinding::jointIndex(const std::string& joint_name) const {
  for (int i = 0; i < static_cast<int>(joint_names.size()); ++i)
    if (joint_names[i] == joint_name) return i;
  return -1;
}

const ContactSetBinding* RobotBinding::contactSet(const std::string& set_name) const {
  for (const auto& s : contact_sets)
    if (s.name == set_name) return &s;
  return nullptr;
}

void RobotBinding::validate() const {
  auto fail = [this](const std::string& what) {
    throw std::invalid_argument("RobotBinding '" + name + "': " + what);
  };
  if (nq <= 0 || nv <= 0) fail("nq and nv must be positive");
  if (nu != nv - nb()) fail("nu must be nv - " + std::to_string(nb()));
  if (static_cast<int>(joint_names.size()) != nu) fail("joint_names has not nu entries");
  for (const VectorXd* v : {&joint_lower, &joint_upper, &velocity_limit, &effort_limit})
    if (v->size() != nu) fail("a joint limit vector has not nu entries");
  if (!configuration.integrate || !configuration.difference || !configuration.integrate_jacobians ||
      !configuration.difference_jacobians)
    fail("missing configuration kernel");
  if (!frame_placements) fail("missing frame_placements");
  if (!center_of_mass) fail("missing center_of_mass");
  if (!forward_dynamics || !forward_dynamics_derivatives) fail("missing forward dynamics kernel");
  if (nFrames() > 32) fail("more than 32 operational frames");
  for (const auto& f : frames)
    if (!f.jacobian_local) fail("frame '" + f.name + "': missing jacobian_local");
  for (const auto& s : contact_sets) {
    if (!s.dynamics || !s.dynamics_derivatives || !s.impulse || !s.impulse_derivatives || !s.jacobian ||
        !s.velocity_derivatives)
      fail("contact set '" + s.name + "': missing kernel");
    int rows = 0, refs = 0;
    for (const auto& c : s.contacts) {
      if (c.frame < 0 || c.frame >= nFrames()) fail("contact set '" + s.name + "': bad frame of " + c.name);
      if (c.dim != 6 && c.dim != 3) fail("contact set '" + s.name + "': dim of " + c.name + " is not 6 or 3");
      rows += c.dim;
      refs += c.dim == 6 ? 12 : 3;
    }
    if (rows != s.nc || refs != s.n_ref) fail("contact set '" + s.name + "': nc / n_ref do not match its contacts");
  }
}

}  // namespace runtime
