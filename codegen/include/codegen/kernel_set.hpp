// The straight-line kernels of a robot, each defined once over a generic scalar: recorded
// with Sym it becomes generated code, evaluated with double it is the reference.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "codegen/emitter.hpp"
#include "codegen/robot_model.hpp"

namespace codegen {

struct KernelDef : KernelSignature {
  std::function<void(const std::vector<const sym::Sym*>&, const std::vector<sym::Sym*>&)> record;
  std::function<void(const std::vector<const double*>&, const std::vector<double*>&)> evaluate;
};

// Every straight-line kernel for `model` (which must outlive the result).
std::vector<KernelDef> straight_line_kernels(const RobotModel& model);

}  // namespace codegen
