#pragma once
// The first piece of the stance planner: the hand's table point chosen among candidates by the
// cost of the whole plan each one gives, for targets known before the plan (e.g. measured in a
// first look). The plans are solved on the task's nodes alone (solveOffline): that ranks the
// points as their image errors do, where coarse-first solves end in different minima (with the
// x + 10 cm targets, coarse-first cost the better point 565 against the task's 462, solved on
// the task's nodes 386). Allocates; a whole plan per candidate (seconds each).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mpc/offline_plan.hpp"
#include "mpc/task.hpp"

namespace mpc {

/// task with its hand contact point moved by offset (m, world xy); throws std::invalid_argument
/// naming the point if it leaves the table top.
Task withHandPointMoved(const Task& task, const Eigen::Vector2d& offset);

struct HandPointCandidate {
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // m, from the task's point
  double cost = 0;
  bool converged = false;
  double visual_error_px = 0;  // the plan's final image error, max over the points
};

struct HandPointChoice {
  std::vector<HandPointCandidate> candidates;  // in the order given
  int best = -1;  // the converged candidate of least cost, or the least cost if none converged
  Task task;      // the best candidate's (the task with its hand point moved)
  Plan plan;      // the best candidate's
};

/// Solves task's whole plan with its hand point moved by each offset and keeps the best.
/// Throws std::invalid_argument on no offsets or an offset off the table (before any solve).
HandPointChoice chooseHandPoint(const Task& task, const std::vector<Eigen::Vector2d>& offsets,
                                const PlanOptions& options);

/// A command line's DX DY DX DY ... as offsets; throws std::invalid_argument naming option on an
/// odd count.
std::vector<Eigen::Vector2d> handOffsetsFromPairs(const std::vector<double>& values, const std::string& option);

/// One line per candidate (offset, cost, convergence, image error), the best one marked.
std::string describeHandPointChoice(const HandPointChoice& choice);

}  // namespace mpc
