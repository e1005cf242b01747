#pragma once
// The receding-horizon tests' shared set-up: the offline plans they track (the paper task's first
// three phases, and the whole task) and the camera's view of the targets.
#include <cmath>
#include <filesystem>

#include "mpc/offline_plan.hpp"
#include "mpc/plan_metrics.hpp"
#include "mpc/receding_horizon.hpp"
#include "mpc/task_models.hpp"

namespace rh_test {

struct Fixture {
  mpc::Task task;
  std::shared_ptr<const mpc::TaskModels> models;
  mpc::Plan plan;
};

inline const Fixture& firstPhases() {
  static const Fixture f = [] {
    Fixture f;
    f.task = mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml");
    f.task.phases.resize(3);  // up to the double support after the step: 3 s
    f.models = std::make_shared<const mpc::TaskModels>(mpc::buildTaskModels(f.task));
    mpc::PlanOptions po;
    po.max_iter = 100;
    f.plan = mpc::solveOffline(*f.models, po);
    return f;
  }();
  return f;
}

// The task's points as the camera sees them at configuration q, in a frame exposed at time stamp.
inline runtime::io::ImageFeatures featuresAt(const mpc::Task& task, const mpc::TaskModels& m, const Eigen::VectorXd& q,
                                      double stamp) {
  runtime::io::ImageFeatures f;
  f.stamp = stamp;
  const auto s = mpc::projectTargets(task, m, q);
  f.n_points = 4;
  for (int i = 0; i < 4; ++i) {
    f.points[i].u = s[i].x();
    f.points[i].v = s[i].y();
    f.points[i].seen = std::isfinite(s[i].x());
  }
  return f;
}

inline Eigen::Vector3d comOf(const mpc::TaskModels& m, const Eigen::VectorXd& x) {
  Eigen::Vector3d c;
  Eigen::MatrixXd J(3, m.robot->nv);
  m.robot->center_of_mass(x.data(), c.data(), J.data());
  return c;
}

// The offline plan of the whole paper task, shared by the tests that need it (about 30 s to solve).
inline const Fixture& wholeTask() {
  static const Fixture w = [] {
    Fixture w;
    w.task = mpc::loadTask(std::filesystem::path(MPC_TASKS_DIR) / "paper.yaml");
    w.models = std::make_shared<const mpc::TaskModels>(mpc::buildTaskModels(w.task));
    w.plan = mpc::solveCoarseToFine(w.task, *w.models, {}, 1);  // the direct solve, as the simulator's
    return w;
  }();
  return w;
}

}  // namespace rh_test
