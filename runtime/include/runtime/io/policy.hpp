// The policy the receding-horizon controller hands to the 1 kHz loop.
//
// Knots k = 0 .. n_knots-1 at times t[k] (s, the clock of MeasuredState::t, increasing), each
// with a nominal state x*_k = (q*_k, v*_k), nominal joint torques u*_k and the Riccati gain K_k
// (nu x 2 nv) acting on the tangent-space deviation dx = [q (-) q*; v - v*] (the DDP's convention
// du = K dx, see docs/runtime.md). On [t_k, t_k+1) the loop applies
//     x*(t) = x*_k interpolated towards x*_k+1 (on the manifold),  u = u*_k + K_k (x (-) x*(t)),
// i.e. torques and gains held, the nominal state interpolated; past the last knot the last knot
// is held (the plan-age watchdog decides when that is no longer acceptable).
//
// Storage is sized once for max_knots; a controller fills a Policy in place each replan and
// never resizes it. PolicyBox hands the newest policy over without locks or allocation.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "firmware_bridge/triple_buffer.hpp"

namespace runtime::io {

struct Policy {
  Policy() = default;
  Policy(int nq, int nv, int nu, int max_knots)
      : t(Eigen::VectorXd::Zero(max_knots)),
        q(Eigen::MatrixXd::Zero(nq, max_knots)),
        v(Eigen::MatrixXd::Zero(nv, max_knots)),
        u(Eigen::MatrixXd::Zero(nu, max_knots)),
        K(max_knots, Eigen::MatrixXd::Zero(nu, 2 * nv)) {}

  int max_knots() const { return int(t.size()); }

  double state_stamp = 0.0;   // s, time of the measured state the plan started from
  double published_at = 0.0;  // s, when the plan became available to the loop
  uint64_t frame_id = 0;      // camera frame the plan used
  int n_knots = 0;            // knots in use, <= max_knots()
  Eigen::VectorXd t;          // (max_knots) knot times
  Eigen::MatrixXd q;          // (nq x max_knots) nominal configurations
  Eigen::MatrixXd v;          // (nv x max_knots) nominal velocities
  Eigen::MatrixXd u;          // (nu x max_knots) nominal joint torques
  std::vector<Eigen::MatrixXd> K;  // max_knots x (nu x 2 nv) feedback gains
};

// The lock-free latest-value hand-off (writer() and publish() on one side, update() and read() on
// the other), with its three slots copies of a sized prototype: allocated once, up front.
template <class T>
using LatestBox = fb::TripleBuffer<T>;

using PolicyBox = LatestBox<Policy>;

}  // namespace runtime::io
