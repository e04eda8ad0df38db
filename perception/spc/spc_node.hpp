// The SPc contact node at 20 Hz (paper section 3.1: bumper, infrared and terrain slipperiness
// detection; DESIGN.md section 1): reads VehicleStatus and LocalPose, runs ContactDetector, and
// publishes its contact CostCellBatch when it has cells, with an events summary in the module
// status. Everything is taken in the constructor; a cycle allocates nothing.
#pragma once

#include <cstdint>

#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/pose_messages.hpp"
#include "firmware_like/msg/vehicle_messages.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/node.hpp"
#include "perception/contact/contact_detector.hpp"

namespace traverse::perception {

struct SpcCounters {
  std::uint64_t cycles_run = 0;  // cycles with a new VehicleStatus and a pose
  std::uint32_t bumper_hits = 0;
  std::uint32_t infrared_cycles = 0;  // cycles with either infrared sensor seeing something
  std::uint32_t slip_starts = 0;
  std::uint32_t hill_cycles = 0;
  std::uint32_t push_cycles = 0;
  std::uint64_t batches = 0;
  std::uint64_t cells = 0;
  std::uint64_t dropped_cells = 0;
};

// Bits of the events byte in the module status.
enum SpcEventBits : std::uint8_t {
  kSpcBumperHit = 1u << 0,
  kSpcInfraredLeft = 1u << 1,
  kSpcInfraredRight = 1u << 2,
  kSpcSlipping = 1u << 3,
  kSpcResisting = 1u << 4,
  kSpcHill = 1u << 5,
  kSpcPushing = 1u << 6,
};

class SpcNode : public rcs::Node {
 public:
  // `params` must pass check_contact_params (ContactDetector's rule).
  explicit SpcNode(const ContactParams& params, const char* name = "spc")
      : Node(name), detector_(params) {}

  void bind(rcs::ChannelReader<msg::VehicleStatus> status, rcs::ChannelReader<msg::LocalPose> pose,
            rcs::ChannelWriter<msg::CostCellBatch> contact) {
    status_in_ = status;
    pose_in_ = pose;
    contact_out_ = contact;
  }

  const SpcCounters& counters() const { return counters_; }
  const ContactEvents& last_events() const { return events_; }
  const ContactDetector& detector() const { return detector_; }

 protected:
  void always(const rcs::CycleContext& context) override;
  rcs::NodeState execute(const rcs::CycleContext& context) override;
  void fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) override;

 private:
  ContactDetector detector_;
  rcs::ChannelReader<msg::VehicleStatus> status_in_;
  rcs::ChannelReader<msg::LocalPose> pose_in_;
  rcs::ChannelWriter<msg::CostCellBatch> contact_out_;
  msg::VehicleStatus status_;
  msg::LocalPose pose_;
  bool new_status_ = false;
  bool have_pose_ = false;
  ContactEvents events_;
  SpcCounters counters_;
};

}  // namespace traverse::perception
