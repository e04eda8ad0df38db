#include "perception/contact/contact_detector.hpp"

#include <algorithm>
#include <cmath>

#include "perception/obstacles/vehicle_frame.hpp"

namespace traverse::perception {

namespace {

// How many cells of about `cell` cover `length`: at least one.
int cells_across(double length, double cell) {
  return std::max(1, static_cast<int>(std::lround(length / cell)));
}

void push_cell(msg::CostCellBatch& out, const PlanarPoint& at, std::uint8_t cost) {
  if (out.count >= msg::kCostCellBatchCapacity) {
    ++out.dropped;
    return;
  }
  msg::CostCell& cell = out.cells[out.count++];
  cell = msg::CostCell{};
  cell.x_m = static_cast<float>(at.x_m);
  cell.y_m = static_cast<float>(at.y_m);
  cell.cost = cost;
  cell.evidence = 1;
}

// Cells evenly across [x0, x1] x [-width/2, width/2] in the vehicle frame, about `cell` apart.
void push_block(msg::CostCellBatch& out, const VehicleToLocal& to_local, double x0, double x1,
                double width, double cell, std::uint8_t cost) {
  const int nx = cells_across(x1 - x0, cell);
  const int ny = cells_across(width, cell);
  for (int i = 0; i < nx; ++i) {
    const double x = x0 + (i + 0.5) * (x1 - x0) / nx;
    for (int j = 0; j < ny; ++j)
      push_cell(out, to_local(x, -width / 2.0 + (j + 0.5) * width / ny), cost);
  }
}

bool infrared_hit(const InfraredMount& m, double range) {
  return std::isfinite(range) && range >= m.min_range_m && range < m.max_range_m;
}

const char* check_mount(const InfraredMount& m) {
  if (!(m.min_range_m >= 0.0 && m.max_range_m > m.min_range_m))
    return "infrared ranges must satisfy 0 <= min_range_m < max_range_m";
  return nullptr;
}

}  // namespace

const char* check_contact_params(const ContactParams& p) {
  if (!(p.front_x_m > p.rear_x_m))
    return "front_x_m must be ahead of rear_x_m";
  if (!(p.width_m > 0.0) || !(p.bumper_width_m > 0.0))
    return "width_m and bumper_width_m must be positive";
  if (!(p.cell_size_m >= 0.05 && p.cell_size_m <= 1.0))
    return "cell_size_m must be in 0.05..1";
  if (!(p.bumper_depth_m > 0.0))
    return "bumper_depth_m must be positive";
  if (const char* why = check_mount(p.infrared_left); why != nullptr)
    return why;
  if (const char* why = check_mount(p.infrared_right); why != nullptr)
    return why;
  if (!(p.slip_off_ratio < p.slip_on_ratio))
    return "slip_off_ratio must be below slip_on_ratio";
  if (!(p.slip_min_wheel_speed_mps > 0.0))
    return "slip_min_wheel_speed_mps must be positive";
  if (!(p.current_off_a < p.current_on_a))
    return "current_off_a must be below current_on_a";
  if (!(p.resist_on_speed_mps < p.resist_off_speed_mps))
    return "resist_on_speed_mps must be below resist_off_speed_mps";
  return nullptr;
}

ContactDetector::ContactDetector(const ContactParams& params)
    : params_(params), batch_(std::make_unique<msg::CostCellBatch>()) {
  batch_->source = msg::CostSource::kContact;
  batch_->frame = msg::MapFrame::kLocal;
}

ContactEvents ContactDetector::update(const msg::VehicleStatus& status,
                                      const msg::LocalPose& pose) {
  ContactEvents events;
  msg::CostCellBatch& out = *batch_;
  out.stamp_ns = status.stamp_ns;
  out.sequence = sequence_++;
  out.source = msg::CostSource::kContact;
  out.frame = msg::MapFrame::kLocal;
  out.count = 0;
  out.dropped = 0;
  const VehicleToLocal to_local(pose);
  const ContactParams& p = params_;

  // Bumper: lethal cells just ahead of the pressed part of the bumper, every cycle it is pressed.
  events.bumper_bits = static_cast<std::uint8_t>(
      status.bumper_bits & (msg::kBumperLeft | msg::kBumperRight | msg::kBumperFront));
  events.bumper_hit = (events.bumper_bits & ~last_bumper_bits_) != 0;
  last_bumper_bits_ = events.bumper_bits;
  if (events.bumper_bits != 0) {
    const bool all = (events.bumper_bits & msg::kBumperFront) != 0;
    const bool left = all || (events.bumper_bits & msg::kBumperLeft) != 0;
    const bool right = all || (events.bumper_bits & msg::kBumperRight) != 0;
    const int rows = cells_across(p.bumper_depth_m, p.cell_size_m);
    const int across = cells_across(p.bumper_width_m, p.cell_size_m);
    for (int i = 0; i < rows; ++i) {
      const double x = p.front_x_m + (i + 0.5) * p.bumper_depth_m / rows;
      for (int j = 0; j < across; ++j) {
        const double y = -p.bumper_width_m / 2.0 + (j + 0.5) * p.bumper_width_m / across;
        // The centre cell, when there is one, belongs to both halves.
        if ((y >= -1e-9 && left) || (y <= 1e-9 && right))
          push_cell(out, to_local(x, y), kContactLethalCost);
      }
    }
  }

  // Infrared: one obstacle cell at the measured range along each sensor's axis.
  const InfraredMount* mounts[2] = {&p.infrared_left, &p.infrared_right};
  const double ranges[2] = {status.range_left_m, status.range_right_m};
  bool* seen[2] = {&events.infrared_left, &events.infrared_right};
  for (int s = 0; s < 2; ++s) {
    const InfraredMount& m = *mounts[s];
    if (!infrared_hit(m, ranges[s]))
      continue;
    *seen[s] = true;
    push_cell(
        out,
        to_local(m.x_m + ranges[s] * std::cos(m.yaw_rad), m.y_m + ranges[s] * std::sin(m.yaw_rad)),
        p.infrared_cost);
  }

  // Slip: wheels turning faster than the vehicle moves over the ground.
  const double wheel =
      std::fabs(0.5 * (status.wheel_speed_left_mps + status.wheel_speed_right_mps));
  const double ground = std::fabs(pose.speed_mps);
  const bool measurable = wheel >= p.slip_min_wheel_speed_mps;
  events.slip_ratio = measurable ? (wheel - ground) / wheel : 0.0;
  const bool was_slipping = slipping_;
  if (!measurable)
    slipping_ = false;
  else if (!slipping_ && events.slip_ratio >= p.slip_on_ratio)
    slipping_ = true;
  else if (slipping_ && events.slip_ratio <= p.slip_off_ratio)
    slipping_ = false;
  events.slipping = slipping_;
  events.slip_started = slipping_ && !was_slipping;
  events.slip_ended = !slipping_ && was_slipping;
  if (slipping_)
    push_block(out, to_local, p.rear_x_m, p.front_x_m, p.width_m, p.cell_size_m, p.slip_cost);

  // Resistance: the motors work hard while the vehicle barely moves.
  events.motor_current_a =
      std::max(std::fabs(status.motor_current_left_a), std::fabs(status.motor_current_right_a));
  if (!resisting_ && events.motor_current_a >= p.current_on_a && ground <= p.resist_on_speed_mps)
    resisting_ = true;
  else if (resisting_ &&
           (events.motor_current_a <= p.current_off_a || ground > p.resist_off_speed_mps))
    resisting_ = false;
  events.resisting = resisting_;
  events.hill = resisting_ && pose.pitch_rad >= p.hill_pitch_rad;
  events.pushing = resisting_ && !events.hill;
  if (events.hill)
    push_block(out, to_local, p.rear_x_m, p.front_x_m, p.width_m, p.cell_size_m, p.hill_cost);
  if (events.pushing) {
    push_block(out, to_local, p.front_x_m, p.front_x_m + p.cell_size_m, p.width_m, p.cell_size_m,
               p.push_cost);
  }
  return events;
}

}  // namespace traverse::perception
