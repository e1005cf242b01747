// The reference implementation: the same kernels as a generated library (same names, array
// layouts and conventions), evaluated by walking the RobotModel at run time. It is the
// oracle for generated code on any URDF.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "codegen/kernel_set.hpp"
#include "codegen/robot_model.hpp"

namespace codegen {

class Reference {
 public:
  explicit Reference(RobotModel model);
  Reference(const Reference&) = delete;
  Reference& operator=(const Reference&) = delete;

  const RobotModel& model() const { return model_; }
  bool has(const std::string& kernel) const;
  // Throws std::invalid_argument for an unknown kernel name.
  void evaluate(const std::string& kernel, const std::vector<const double*>& in, const std::vector<double*>& out) const;

 private:
  void evaluate_composite(const std::string& kernel, const std::vector<const double*>& in,
                          const std::vector<double*>& out) const;

  RobotModel model_;
  std::vector<KernelDef> kernels_;
  std::map<std::string, std::size_t> index_;
  std::set<std::string> composites_;
};

}  // namespace codegen
