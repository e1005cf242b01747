// Every generated kernel agrees with the reference implementation on random valid states.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "robot_fixture.hpp"

namespace {

using test::MatrixXd;
using test::VectorXd;

// Inputs for a kernel by parameter name: configurations are valid, factor inputs are real
// factors, everything else random.
VectorXd input_for(const std::string& name, int size, test::States& states) {
  if (name == "q" || name == "q0" || name == "q1") return states.q();
  if (name == "H") {
    VectorXd H(size);
    const VectorXd q = states.q();
    test::call("mass_factor", {q.data()}, {H.data()});
    return H;
  }
  if (name == "restitution") return VectorXd::Constant(1, states.uniform(0, 1));
  if (name == "gains") return (VectorXd(2) << states.uniform(0, 100), states.uniform(0, 20)).finished();
  return states.vector(size, name == "tau" ? 20.0 : 1.0);
}

TEST(GeneratedVsReference, EveryKernelOn200RandomStates) {
  const codegen::Reference& ref = test::reference();
  for (const auto& k : robot::kernel_table) {
    SCOPED_TRACE(k.name);
    // Each kernel's own states: a kernel added to the table does not change the others'.
    test::States states(static_cast<unsigned>(std::hash<std::string>{}(k.name)));
    ASSERT_TRUE(ref.has(k.name)) << "the reference has no kernel " << k.name;
    double worst = 0;
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<VectorXd> in, gen, want;
      for (int i = 0; i < k.n_inputs; ++i) in.push_back(input_for(k.input_names[i], k.input_sizes[i], states));
      for (int o = 0; o < k.n_outputs; ++o) {
        gen.push_back(VectorXd::Constant(k.output_sizes[o], std::nan("")));
        want.push_back(VectorXd::Constant(k.output_sizes[o], std::nan("")));
      }
      std::vector<const double*> ip;
      std::vector<double*> gp, wp;
      for (auto& x : in) ip.push_back(x.data());
      for (auto& x : gen) gp.push_back(x.data());
      for (auto& x : want) wp.push_back(x.data());
      k.call(ip.data(), gp.data());
      ref.evaluate(k.name, ip, wp);
      for (int o = 0; o < k.n_outputs; ++o) {
        ASSERT_TRUE(gen[o].allFinite()) << k.output_names[o] << " not fully written or not finite";
        ASSERT_TRUE(want[o].allFinite()) << k.output_names[o] << " (reference) not finite";
        worst = std::max(worst, test::relative_error(gen[o], want[o], 1.0));
      }
    }
    EXPECT_LE(worst, 1e-10) << "worst relative error over 200 states";
  }
}

}  // namespace
