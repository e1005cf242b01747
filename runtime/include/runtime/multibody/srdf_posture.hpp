#pragma once
// Named postures from an SRDF (<group_state name=...><joint name=... value=.../></group_state>).
#include <string>
#include <vector>

#include "runtime/types.hpp"

namespace runtime {

/// Joint positions of group_state `group_state` in the order of `joint_names` (one value per
/// name). Every name must appear in the group state; extra SRDF joints are ignored.
/// Throws std::runtime_error naming the file and the missing element or joint, or the bad value.
VectorXd loadSrdfPosture(const std::string& srdf_path, const std::string& group_state,
                         const std::vector<std::string>& joint_names);

}  // namespace runtime
