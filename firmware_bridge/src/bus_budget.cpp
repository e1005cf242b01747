#include "firmware_bridge/bus_budget.hpp"

#include <algorithm>

namespace fb {

int classic_frame_bits(int n) { return 47 + 8 * n + (34 + 8 * n - 1) / 4; }

double frame_time_s(BusMode mode, int n, double nominal_bitrate, double data_bitrate) {
  if (mode == BusMode::kClassic) return classic_frame_bits(n) / nominal_bitrate;
  const int nominal_bits = 17 + 4 + 13;
  const int crc = n <= 16 ? 17 : 21;
  const int fixed_stuff = n <= 16 ? 5 : 6;
  const int data_bits = 5 + 8 * n + (5 + 8 * n) / 4 + 4 + crc + fixed_stuff;
  return nominal_bits / nominal_bitrate + data_bits / data_bitrate;
}

std::vector<int> setpoint_frame_lengths(const BridgeConfig& cfg, int bus) {
  const BusConfig& b = cfg.buses[size_t(bus)];
  std::vector<int> lens;
  if (b.mode == BusMode::kClassic) {
    lens.assign(b.joints.size(), kSlotLen);
    return lens;
  }
  int highest_slot[kMaxGroups];
  std::fill(std::begin(highest_slot), std::end(highest_slot), -1);
  for (int j : b.joints) {
    const int node = cfg.joints[size_t(j)].node_id;
    highest_slot[group_of(node)] = std::max(highest_slot[group_of(node)], slot_of(node));
  }
  for (int g = 0; g < kMaxGroups; ++g)
    if (highest_slot[g] >= 0) lens.push_back(fd_round_len(kGroupHeaderLen + kSlotLen * (highest_slot[g] + 1)));
  return lens;
}

std::vector<BusBudget> compute_budget(const BridgeConfig& cfg) {
  std::vector<BusBudget> out;
  for (size_t b = 0; b < cfg.buses.size(); ++b) {
    const BusConfig& bus = cfg.buses[b];
    auto t = [&](int n) { return frame_time_s(bus.mode, n, bus.nominal_bitrate, bus.data_bitrate); };
    BusBudget bb;
    bb.interface = bus.interface;
    const std::vector<int> sp = setpoint_frame_lengths(cfg, int(b));
    // Setpoints, grouped by payload length.
    std::vector<int> lens = sp;
    std::sort(lens.begin(), lens.end());
    for (size_t i = 0; i < lens.size();) {
      size_t k = i;
      while (k < lens.size() && lens[k] == lens[i]) ++k;
      TrafficLine l{"setpoint", int(k - i), lens[i], double(k - i) * cfg.rate_hz, t(lens[i]) * 1e6, 0};
      l.load = l.frames_per_s * l.frame_us * 1e-6;
      bb.lines.push_back(l);
      i = k;
    }
    TrafficLine fbl{"feedback", int(bus.joints.size()), 8, double(bus.joints.size()) * cfg.rate_hz, t(8) * 1e6, 0};
    fbl.load = fbl.frames_per_s * fbl.frame_us * 1e-6;
    bb.lines.push_back(fbl);
    TrafficLine hb{"heartbeat", 0, 2, cfg.heartbeat_hz, t(2) * 1e6, 0};
    hb.load = hb.frames_per_s * hb.frame_us * 1e-6;
    bb.lines.push_back(hb);
    for (const TrafficLine& l : bb.lines) bb.load += l.load;
    bb.setpoint_frames_per_cycle = int(sp.size());
    bb.feedback_frames_per_cycle = int(bus.joints.size());
    out.push_back(bb);
  }
  return out;
}

}  // namespace fb
