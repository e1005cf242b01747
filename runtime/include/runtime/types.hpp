#pragma once
// Common aliases of the runtime core. Every vector and matrix argument is an Eigen::Ref so that
// callers can pass whole buffers, segments of preallocated storage or Maps over raw kernel
// arrays without a copy (a Ref to a contiguous expression never allocates).
#include <Eigen/Core>

namespace runtime {

using VectorXd = Eigen::VectorXd;
using MatrixXd = Eigen::MatrixXd;
using VecRef = Eigen::Ref<Eigen::VectorXd>;
using ConstVecRef = const Eigen::Ref<const Eigen::VectorXd>&;
using MatRef = Eigen::Ref<Eigen::MatrixXd>;
using ConstMatRef = const Eigen::Ref<const Eigen::MatrixXd>&;
using VecMap = Eigen::Map<Eigen::VectorXd>;
using ConstVecMap = Eigen::Map<const Eigen::VectorXd>;
using MatMap = Eigen::Map<Eigen::MatrixXd>;
using ConstMatMap = Eigen::Map<const Eigen::MatrixXd>;
using StridedMatMap = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
using ConstStridedMatMap = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

}  // namespace runtime
