#include "runtime/multibody/weight_schedule.hpp"

#include <stdexcept>

namespace runtime {

WeightSchedule::WeightSchedule(std::vector<std::pair<double, double>> knots) : knots_(std::move(knots)) {
  for (std::size_t i = 1; i < knots_.size(); ++i)
    if (knots_[i].first < knots_[i - 1].first)
      throw std::invalid_argument("WeightSchedule: knot " + std::to_string(i) + " is earlier than the previous one");
}

WeightSchedule WeightSchedule::window(double t_on, double t_off) {
  if (t_off < t_on) throw std::invalid_argument("WeightSchedule::window: t_off < t_on");
  return WeightSchedule({{t_on, 0.0}, {t_on, 1.0}, {t_off, 1.0}, {t_off, 0.0}});
}

double WeightSchedule::at(double t) const {
  if (knots_.empty()) return 1.0;
  if (t < knots_.front().first) return knots_.front().second;
  // last knot with time <= t (a step is two knots at one time: the later one wins)
  std::size_t i = 0;
  while (i + 1 < knots_.size() && knots_[i + 1].first <= t) ++i;
  if (i + 1 == knots_.size()) return knots_.back().second;
  const auto& [t0, s0] = knots_[i];
  const auto& [t1, s1] = knots_[i + 1];
  return s0 + (s1 - s0) * (t - t0) / (t1 - t0);
}

}  // namespace runtime
