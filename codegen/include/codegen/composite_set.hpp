// The composed kernels of a robot (built from straight-line leaves by codegen/support), with
// the generated C++ body of each. The reference evaluates the same compositions by name.
#pragma once

#include <string>
#include <vector>

#include "codegen/emitter.hpp"
#include "codegen/robot_model.hpp"

namespace codegen {

struct CompositeDef : KernelSignature {
  std::string body;  // generated C++ statements
};

std::vector<CompositeDef> composite_kernels(const RobotModel& model);

// Definitions the composite bodies rely on (adapters to the straight-line kernels).
std::string composite_preamble(const RobotModel& model);

}  // namespace codegen
