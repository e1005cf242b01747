#include "firmware_bridge/event_log.hpp"

namespace fb {

const char* state_name(BridgeState s) {
  switch (s) {
    case BridgeState::kDisabled: return "disabled";
    case BridgeState::kActive: return "active";
    case BridgeState::kSafe: return "safe";
    case BridgeState::kEStop: return "estop";
  }
  return "?";
}

const char* cause_name(uint32_t c) {
  switch (c) {
    case cause::kPlanStale: return "plan_stale";
    case cause::kNoPlan: return "no_plan";
    case cause::kFeedbackLost: return "feedback_lost";
    case cause::kBusOff: return "bus_off";
    case cause::kErrorPassive: return "error_passive";
    case cause::kEStopRequest: return "estop_request";
    case cause::kPolicyInvalid: return "policy_invalid";
    case cause::kTxError: return "tx_error";
    case cause::kDeviceFault: return "device_fault";
    case cause::kEnableRequest: return "enable_request";
    case cause::kDisableRequest: return "disable_request";
    case cause::kFeedbackResumed: return "feedback_resumed";
    case cause::kEnableRefused: return "enable_refused";
  }
  return "?";
}

}  // namespace fb
