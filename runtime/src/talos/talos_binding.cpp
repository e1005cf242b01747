#include "runtime/talos/talos_binding.hpp"

#include <string>

#include "robots/talos/kernels.hpp"
#include "runtime/multibody/srdf_posture.hpp"

namespace runtime::talos {

namespace T = robots::talos;

namespace {

template <class Set>
ContactSetBinding contactSet(decltype(ContactSetBinding::dynamics) dyn,
                             decltype(ContactSetBinding::dynamics_derivatives) dyn_d,
                             decltype(ContactSetBinding::impulse) imp,
                             decltype(ContactSetBinding::impulse_derivatives) imp_d,
                             decltype(ContactSetBinding::jacobian) jac,
                             decltype(ContactSetBinding::velocity_derivatives) vel_d) {
  ContactSetBinding s;
  s.name = Set::name;
  s.nc = Set::nc;
  s.n_ref = Set::n_ref;
  for (const auto& c : Set::contacts) s.contacts.push_back({c.name, c.frame, c.dim});
  s.dynamics = dyn;
  s.dynamics_derivatives = dyn_d;
  s.impulse = imp;
  s.impulse_derivatives = imp_d;
  s.jacobian = jac;
  s.velocity_derivatives = vel_d;
  return s;
}

// The generated kernels of contact set S, by name.
#define TALOS_CONTACT_SET(S)                                                                            \
  contactSet<T::contact_set::S>(&T::contact_dynamics_##S, &T::contact_dynamics_derivatives_##S,       \
                                &T::impulse_dynamics_##S, &T::impulse_dynamics_derivatives_##S,       \
                                &T::contact_jacobian_##S, &T::contact_velocity_derivatives_##S)

// The generated kernels of operational frame F, by name.
#define TALOS_FRAME(F) FrameBinding{#F, &T::frame_jacobian_##F##_local, &T::frame_velocity_derivatives_##F}

template <std::size_t N>
VectorXd toVector(const std::array<double, N>& a) {
  return Eigen::Map<const VectorXd>(a.data(), static_cast<Eigen::Index>(N));
}

}  // namespace

std::shared_ptr<const RobotBinding> makeBinding() {
  auto b = std::make_shared<RobotBinding>();
  b->name = T::robot_name;
  b->free_flyer = T::free_flyer;
  b->nq = T::nq;
  b->nv = T::nv;
  b->nu = T::nj;
  b->total_mass = T::total_mass;
  b->joint_names.assign(T::joint_names.begin(), T::joint_names.end());
  b->joint_lower = toVector(T::joint_lower);
  b->joint_upper = toVector(T::joint_upper);
  b->velocity_limit = toVector(T::velocity_limit);
  b->effort_limit = toVector(T::effort_limit);
  b->configuration = {&T::integrate, &T::difference, &T::integrate_jacobians, &T::difference_jacobians};
  b->frames = {TALOS_FRAME(left_sole_link),           TALOS_FRAME(right_sole_link),
               TALOS_FRAME(wrist_left_ft_tool_link),  TALOS_FRAME(wrist_right_ft_tool_link),
               TALOS_FRAME(rgbd_rgb_optical_frame),   TALOS_FRAME(base_link),
               TALOS_FRAME(torso_2_link),             TALOS_FRAME(right_gripper_tip)};

  if (static_cast<int>(b->frames.size()) != T::n_frames)
    throw std::logic_error("talos binding: " + std::to_string(b->frames.size()) + " frames bound, the generated header has " +
                           std::to_string(T::n_frames));
  for (int f = 0; f < T::n_frames; ++f)
    if (b->frames[f].name != T::frame_names[f])
      throw std::logic_error("talos binding: frame order differs from the generated header at " + b->frames[f].name);
  b->frame_placements = &T::frame_placements;
  b->center_of_mass = &T::center_of_mass;
  b->forward_dynamics = &T::forward_dynamics;
  b->forward_dynamics_derivatives = &T::forward_dynamics_derivatives;
  b->contact_sets = {TALOS_CONTACT_SET(feet_2x6d), TALOS_CONTACT_SET(right_foot_6d), TALOS_CONTACT_SET(left_foot_6d),
                     TALOS_CONTACT_SET(feet_2x6d_right_hand_3d)};
  b->validate();
  return b;
}

std::shared_ptr<const StateMultibody> makeState() {
  return std::make_shared<StateMultibody>(T::nq, T::nv, ConfigurationKernels{&T::integrate, &T::difference,
                                                                             &T::integrate_jacobians,
                                                                             &T::difference_jacobians});
}

Eigen::VectorXd halfSitting(const std::string& srdf_path) {
  // talos.srdf's half_sitting does not list the two gripper joints: they stay at 0.
  std::vector<std::string> names;
  std::vector<int> index;
  for (int j = 0; j < T::nj; ++j) {
    const std::string n = T::joint_names[j];
    if (n.rfind("gripper_", 0) == 0) continue;
    names.push_back(n);
    index.push_back(j);
  }
  const VectorXd values = loadSrdfPosture(srdf_path, "half_sitting", names);
  VectorXd q = VectorXd::Zero(T::nq);
  q[6] = 1.0;  // identity quaternion (x, y, z, w)
  for (std::size_t k = 0; k < index.size(); ++k) q[7 + index[k]] = values[static_cast<Eigen::Index>(k)];
  double X[12 * T::n_frames];
  T::frame_placements(q.data(), X);
  q[2] = -0.5 * (X[12 * T::frame::left_sole_link + 2] + X[12 * T::frame::right_sole_link + 2]);
  return q;
}

}  // namespace runtime::talos
