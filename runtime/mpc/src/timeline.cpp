#include "mpc/timeline.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mpc {

double smoothStep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

namespace {

Eigen::Vector3d comGoal(const ComGoal& g, const Eigen::Vector3d& com0, const Placement& lf, const Placement& rf) {
  Eigen::Vector3d xy;
  if (g.over == "left_foot") xy = lf.p;
  else if (g.over == "right_foot") xy = rf.p;
  else xy = 0.5 * (lf.p + rf.p);
  return Eigen::Vector3d(xy.x(), xy.y(), com0.z()) + g.offset;
}

}  // namespace

Eigen::Vector3d reachReference(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double over_z, double s) {
  // Up to over_z above the start, across at that height, down onto the point: the hand clears the
  // table's edge, and it lands vertically and at rest (each leg starts and ends at rest).
  constexpr double kLiftEnd = 0.25, kAcrossEnd = 0.6;
  const Eigen::Vector3d lifted(from.x(), from.y(), std::max(over_z, from.z()));
  const Eigen::Vector3d above(to.x(), to.y(), std::max(over_z, to.z()));
  if (s < kLiftEnd) return from + smoothStep(s / kLiftEnd) * (lifted - from);
  if (s < kAcrossEnd) return lifted + smoothStep((s - kLiftEnd) / (kAcrossEnd - kLiftEnd)) * (above - lifted);
  // The descent slows down as (1 - s)^2 near the table (smootherstep): a late touch-down is soft.
  const double d = std::clamp((s - kAcrossEnd) / (1.0 - kAcrossEnd), 0.0, 1.0);
  return above + d * d * d * (d * (6.0 * d - 15.0) + 10.0) * (to - above);
}

Timeline::Timeline(const Task& task, const StartKinematics& start) : dt_(task.dt) {
  Placement lf = start.left_foot, rf = start.right_foot;  // current contact references
  Eigen::Vector3d com_from = start.com, com_to = start.com;
  double t = 0;
  for (int ip = 0; ip < static_cast<int>(task.phases.size()); ++ip) {
    const PhaseSpec& ph = task.phases[ip];
    phase_starts_.push_back(t);
    const int n = static_cast<int>(std::lround(ph.duration / task.dt));
    com_from = com_to;
    if (ph.com.set) com_to = comGoal(ph.com, start.com, lf, rf);
    Placement swing_from;
    if (ph.swing.set) swing_from = ph.swing.contact == "left_foot" ? lf : rf;
    // The hand tracks (reach) or holds its start position until the phase after its reach.
    bool reached = false;
    for (int j = 0; j < ip; ++j) reached = reached || task.phases[j].hand_reach;
    for (int k = 0; k < n; ++k) {
      NodeRef r;
      r.t = t + k * task.dt;
      r.phase = ip;
      r.contacts = ph.contacts;
      // The node's reference is the one at the end of its interval.
      const double s = static_cast<double>(k + 1) / n;
      r.com = com_from + smoothStep(s) * (com_to - com_from);
      if (ph.swing.set) {
        r.swing = true;
        r.swing_contact = ph.swing.contact;
        r.swing_ref.R = swing_from.R;
        r.swing_ref.p = swing_from.p + smoothStep(s) * ph.swing.step;
        r.swing_ref.p.z() += ph.swing.apex * std::sin(std::numbers::pi * s);
      }
      if (ph.hand_reach) {
        r.hand_track = true;
        r.hand_progress = s;
        r.hand_ref = reachReference(start.hand, task.hand_contact_W, task.hand_contact_W.z() + task.hand_clearance, s);
      } else if (!reached) {
        r.hand_hold = true;
        r.hand_ref = start.hand;
      }
      r.hand_upright = ph.hand_reach || reached;
      r.hand_on_table = reached;
      r.visual = ph.visual;
      r.left_foot = lf;
      r.right_foot = rf;
      r.hand_contact = task.hand_contact_W;
      if (k == n - 1 && ph.impact_at_end) {
        r.pre_impact = true;
        r.pre_impact_contact = ph.swing.set ? ph.swing.contact : task.hand_contact_name;
      }
      nodes_.push_back(r);
    }
    t += n * task.dt;
    // The swing foot lands where its reference ended: the next phases' contact reference.
    if (ph.swing.set) {
      Placement& landed = ph.swing.contact == "left_foot" ? lf : rf;
      landed.p = swing_from.p + ph.swing.step;
    }
    if (ph.impact_at_end) {
      NodeRef imp = nodes_.back();
      imp.t = t;
      imp.phase = ip + 1;
      imp.contacts = task.phases[ip + 1].contacts;
      imp.impulse = true;
      imp.impact_contact = nodes_.back().pre_impact_contact;
      imp.pre_impact = false;
      imp.swing = false;
      imp.hand_track = false;
      imp.left_foot = lf;
      imp.right_foot = rf;
      nodes_.push_back(imp);
    }
  }
  duration_ = t;
  terminal_ = nodes_.back();
  terminal_.t = t;
  terminal_.impulse = false;
  terminal_.pre_impact = false;
}

int Timeline::indexAt(double t) const {
  const auto it = std::lower_bound(nodes_.begin(), nodes_.end(), t - 1e-9,
                                   [](const NodeRef& n, double x) { return n.t < x; });
  return static_cast<int>(it - nodes_.begin());
}

int Timeline::impactOf(const std::string& contact) const {
  for (int i = size() - 1; i >= 0; --i)
    if (nodes_[i].impulse && nodes_[i].impact_contact == contact) return i;
  return -1;
}

}  // namespace mpc
