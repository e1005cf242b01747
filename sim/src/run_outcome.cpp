#include "run_outcome.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace sim::talos {

RunOutcome::RunOutcome(const World& w, const Scenario& sc)
    : sc_(sc),
      force_10ms_(size_t(std::max(1L, std::lround(0.01 / sc.world.dt))), Eigen::Vector3d::Zero()),
      hand_force_window_(size_t(std::max(1L, std::lround(0.05 / sc.world.dt))), 0.0) {
  n_bodies_ = w.robot().bodies.size();
  allowed_.assign(n_bodies_, 0);
  hand_.assign(n_bodies_, 0);
  for (int b : w.subtree_bodies(sc.hand_link)) allowed_[size_t(b)] = hand_[size_t(b)] = 1;
  pairs_.resize(n_bodies_ * n_bodies_);
  touched_.reserve(pairs_.size());
  for (const auto& f : sc.foot_links) {
    feet_.push_back({w.robot().link(f), w.body_of_link(f)});
    allowed_[size_t(feet_.back().body)] = 1;
  }
}

void RunOutcome::after_step(const World& w, Metrics& m) {
  hand_force_.setZero();
  for (auto& f : feet_) f.force.setZero(), f.touching = false;
  bool self = false;
  for (const ContactRecord& c : w.contacts()) {
    if (c.env == Env::kRobot) {
      self = true;
      tally_self_contact(c, w.time());
      continue;
    }
    if (!allowed_[size_t(c.body)] && !m.fell) {
      m.fell = true;
      m.fall_time = w.time();
      m.fall_reason = fmt::format("{} touched the {} at ({:.3f}, {:.3f}, {:.3f})", w.robot().bodies[size_t(c.body)].name,
                                  c.env == Env::kFloor ? "floor" : "table", c.position.x(), c.position.y(),
                                  c.position.z());
    }
    if (hand_[size_t(c.body)] && c.env == Env::kTable) hand_force_ += c.force_on_body;
    for (auto& f : feet_)
      if (f.body == c.body) f.touching = true, f.force += c.force_on_body;
  }
  m.self_contact_steps += self ? 1 : 0;
  for (size_t k : touched_) pairs_[k].peak_force = std::max(pairs_[k].peak_force, pairs_[k].step_force.norm());
  touched_.clear();
  ++step_;
  for (auto& f : feet_) {
    const Eigen::Vector2d xy = (w.body_pose(f.body) * f.placement.X_body_link).translation().head<2>();
    if (f.touching && !f.was_touching) f.anchor = xy;
    if (f.touching) m.foot_slip_m = std::max(m.foot_slip_m, (xy - f.anchor).norm());
    f.was_touching = f.touching;
  }
  const double fn = hand_force_.norm();
  if (fn > 0.0 && m.hand_touchdown_time < 0.0) m.hand_touchdown_time = w.time();
  if (fn > m.hand_force_peak_n) {
    m.hand_force_peak_n = fn;
    m.hand_force_peak_time = w.time();
  }
  // As a wrist force sensor sampling at 100 Hz would see it: the mean over the last 10 ms.
  Eigen::Vector3d& oldest = force_10ms_[force_i_++ % force_10ms_.size()];
  force_sum_ += hand_force_ - oldest;
  oldest = hand_force_;
  m.hand_force_peak_10ms_n = std::max(m.hand_force_peak_10ms_n, force_sum_.norm() / double(force_10ms_.size()));
  // Final force: mean over the last 50 ms of the run (contact forces chatter step to step).
  hand_force_window_[size_t(window_i_++ % hand_force_window_.size())] = fn;
  clearance_ = 0.0;
  if (!m.fell) {
    const TableClearance c = w.table_clearance(allowed_);
    clearance_ = c.distance;
    if (c.distance < m.table_clearance_min_m) {
      m.table_clearance_min_m = c.distance;
      clearance_body_ = c.body;  // named at the end: a string here would allocate in the loop
      m.table_clearance_time = w.time();
    }
  }
  const double base_z = w.body_pose(0).translation().z();
  m.base_height_min = std::min(m.base_height_min, base_z);
  if (base_z < sc_.fall_base_height && !m.fell) {
    m.fell = true;
    m.fall_time = w.time();
    m.fall_reason = fmt::format("base height {:.3f} m < {:.2f} m", base_z, sc_.fall_base_height);
  }
}

void RunOutcome::tally_self_contact(const ContactRecord& c, double t) {
  const int a = std::min(c.body, c.other_body), b = std::max(c.body, c.other_body);
  const size_t k = size_t(a) * n_bodies_ + size_t(b);
  PairTally& p = pairs_[k];
  if (p.last_step != step_) {
    p.last_step = step_;
    p.step_force.setZero();
    ++p.steps;
    if (p.first_time < 0.0) p.first_time = t;
    touched_.push_back(k);
  }
  p.step_force += c.body == a ? c.force_on_body : Eigen::Vector3d(-c.force_on_body);
}

void RunOutcome::measure_end(const World& w, Metrics& m) const {
  const size_t n = std::min(window_i_, hand_force_window_.size());
  double s = 0.0;
  for (size_t i = 0; i < n; ++i) s += hand_force_window_[i];
  m.hand_force_final_n = n ? s / double(n) : 0.0;
  if (clearance_body_ >= 0) m.table_clearance_body = w.robot().bodies[size_t(clearance_body_)].name;
  const auto& bodies = w.robot().bodies;
  m.self_contacts.clear();
  for (size_t k = 0; k < pairs_.size(); ++k)
    if (pairs_[k].steps > 0)
      m.self_contacts.push_back({bodies[k / n_bodies_].name, bodies[k % n_bodies_].name, pairs_[k].steps,
                                 pairs_[k].first_time, pairs_[k].peak_force});
  std::stable_sort(m.self_contacts.begin(), m.self_contacts.end(),
                   [](const Metrics::SelfContact& x, const Metrics::SelfContact& y) { return x.steps > y.steps; });
}

}  // namespace sim::talos
