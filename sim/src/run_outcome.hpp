// A closed-loop run's outcome, step by step: falls (the base too low, or a body other than the
// feet and the hand on the floor or table), the hand's force on the table, the feet's slip, the
// table clearance of the bodies that must not touch it and the self-contacts per body pair. No
// allocation per step.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "sim/closed_loop.hpp"
#include "sim/robot_description.hpp"
#include "sim/world.hpp"

namespace sim::talos {

class RunOutcome {
 public:
  RunOutcome(const World& w, const Scenario& sc);

  // Reads the world's contacts and pose after a step into m.
  void after_step(const World& w, Metrics& m);

  // hand_force_final_n (the mean |force| over the last 50 ms) and table_clearance_body.
  void measure_end(const World& w, Metrics& m) const;
  const Eigen::Vector3d& hand_force() const { return hand_force_; }  // the last step's, on the hand
  // The last step's net contact force on foot i (the scenario's foot_links), in the world frame.
  const Eigen::Vector3d& foot_force(int i) const { return feet_[size_t(i)].force; }
  double clearance() const { return clearance_; }                   // the last step's (0 after a fall)

 private:
  struct Foot {
    LinkPlacement placement;
    int body;
    Eigen::Vector2d anchor = Eigen::Vector2d::Zero();
    bool touching = false, was_touching = false;
    Eigen::Vector3d force = Eigen::Vector3d::Zero();
  };
  const Scenario& sc_;
  std::vector<char> allowed_, hand_;
  std::vector<Foot> feet_;
  Eigen::Vector3d hand_force_ = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> force_10ms_;  // the hand force's last 10 ms, a ring
  Eigen::Vector3d force_sum_ = Eigen::Vector3d::Zero();
  size_t force_i_ = 0;
  std::vector<double> hand_force_window_;  // the hand's normal force over the last 50 ms, a ring
  size_t window_i_ = 0;
  // Robot-robot contacts per body pair (a < b at a * n + b), preallocated: no allocation per step.
  struct PairTally {
    long steps = 0, last_step = -1;
    double first_time = -1.0, peak_force = 0.0;
    Eigen::Vector3d step_force = Eigen::Vector3d::Zero();  // on body a, summed over this step's points
  };
  void tally_self_contact(const ContactRecord& c, double t);
  size_t n_bodies_ = 0;
  std::vector<PairTally> pairs_;
  std::vector<size_t> touched_;  // pairs touched in this step (capacity: every pair)
  long step_ = 0;
  int clearance_body_ = -1;
  double clearance_ = 0.0;
};

}  // namespace sim::talos
