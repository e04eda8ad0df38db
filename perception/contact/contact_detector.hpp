// SPc contact sensing at 20 Hz (paper section 3.1: "a bumper obstacle detection module, an
// infrared obstacle detection module ... and a terrain slipperiness detection module", section 3.2:
// "if the bumper on the vehicle is triggered, the cell that corresponds to the bumper location ...
// [is] given a decreased traversability weight", and "when the wheels on the vehicle slip or the
// motor has to work harder"; DESIGN.md section 1). From VehicleStatus and LocalPose: lethal cells
// at the bumper, obstacle cells at infrared ranges, and slip / hill / pushing events with raised
// cost cells, in the local frame. Sized at construction; update() allocates nothing, never throws.
#pragma once

#include <cstdint>
#include <memory>

#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/pose_messages.hpp"
#include "firmware_like/msg/vehicle_messages.hpp"

namespace traverse::perception {

// mapping::kCostLethal, repeated here because perception does not depend on mapping (DESIGN.md
// section 2); the value is part of the CostCell wire meaning.
constexpr std::uint8_t kContactLethalCost = 255;

// One infrared range sensor: where it sits and where it looks, in the vehicle frame.
struct InfraredMount {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;  // counter-clockwise from the vehicle's x axis
  double min_range_m = 0.05;
  double max_range_m = 1.5;  // at or beyond: nothing seen
};

struct ContactParams {
  // The footprint in the vehicle frame (x forward, y left): the bumper is its front edge.
  double front_x_m = 0.5;
  double rear_x_m = -0.5;
  double width_m = 0.7;
  double bumper_width_m = 0.6;
  double cell_size_m = 0.2;
  double bumper_depth_m = 0.2;  // lethal cells reach this far ahead of the bumper

  InfraredMount infrared_left{0.5, 0.2, 0.2618, 0.05, 1.5};  // VehicleStatus::range_left_m
  InfraredMount infrared_right{0.5, -0.2, -0.2618, 0.05, 1.5};
  std::uint8_t infrared_cost = 250;

  // Slip ratio (wheel speed - ground speed) / wheel speed, ground speed from LocalPose.
  double slip_on_ratio = 0.5;             // slipping from here up
  double slip_off_ratio = 0.3;            // no longer slipping from here down
  double slip_min_wheel_speed_mps = 0.2;  // below it the ratio means nothing: not slipping
  std::uint8_t slip_cost = 150;

  // Motor current against speed: high current at low ground speed is resistance, a hill when
  // the vehicle is pitched nose up, else pushing against something.
  double current_on_a = 8.0;          // the larger of the two motors' currents, from here up
  double current_off_a = 6.0;         // ends resistance from here down
  double resist_on_speed_mps = 0.1;   // at or below this ground speed resistance can start
  double resist_off_speed_mps = 0.3;  // above this it ends
  double hill_pitch_rad = 0.1745;     // 10 degrees
  std::uint8_t hill_cost = 100;       // under the vehicle
  std::uint8_t push_cost = 200;       // one row ahead of the bumper, across the footprint
};

// Null when the parameters are usable, else what is wrong.
const char* check_contact_params(const ContactParams& params);

struct ContactEvents {
  std::uint8_t bumper_bits = 0;  // msg::kBumper* bits pressed this cycle
  bool bumper_hit = false;       // a bit that was clear last cycle is pressed now
  bool infrared_left = false;    // a range inside [min, max)
  bool infrared_right = false;
  bool slipping = false;
  bool slip_started = false;
  bool slip_ended = false;
  bool resisting = false;
  bool hill = false;     // resisting, pitched up by at least hill_pitch_rad
  bool pushing = false;  // resisting, not on a hill
  double slip_ratio = 0.0;
  double motor_current_a = 0.0;  // the larger of the two
};

class ContactDetector {
 public:
  // `params` must pass check_contact_params.
  explicit ContactDetector(const ContactParams& params);

  // One 20 Hz cycle. Fills cells() (source kContact, frame kLocal, stamped with status.stamp_ns).
  // Allocation-free.
  ContactEvents update(const msg::VehicleStatus& status, const msg::LocalPose& pose);

  const msg::CostCellBatch& cells() const { return *batch_; }
  const ContactParams& params() const { return params_; }

 private:
  ContactParams params_;
  std::unique_ptr<msg::CostCellBatch> batch_;
  std::uint8_t last_bumper_bits_ = 0;
  bool slipping_ = false;
  bool resisting_ = false;
  std::uint64_t sequence_ = 0;
};

}  // namespace traverse::perception
