#pragma once
// A weight scale over time: piecewise-linear between knots (t_i, s_i), constant outside.
// The task builder sets each node's term weight to base_weight * schedule.at(t_node), e.g. a
// placement cost that ramps up towards the contact-creation time.
#include <utility>
#include <vector>

namespace runtime {

class WeightSchedule {
 public:
  WeightSchedule() = default;  // constant 1
  /// knots sorted by time (throws std::invalid_argument otherwise); empty: constant 1.
  explicit WeightSchedule(std::vector<std::pair<double, double>> knots);
  static WeightSchedule constant(double s) { return WeightSchedule({{0.0, s}}); }
  /// 0 before t_on, 1 from t_on to t_off, 0 after (a term active on a time window).
  static WeightSchedule window(double t_on, double t_off);
  double at(double t) const;

 private:
  std::vector<std::pair<double, double>> knots_;
};

}  // namespace runtime
