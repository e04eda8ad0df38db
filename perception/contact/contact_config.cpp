#include "perception/contact/contact_config.hpp"

#include "perception/config_rows.hpp"

namespace traverse::perception {

namespace {

namespace rows = config_rows;

constexpr rcs::Param<InfraredMount> kMountParams[] = {
    rows::required<&InfraredMount::x_m>("x_m", "m", -5.0, 5.0, "the sensor's position..."),
    rows::required<&InfraredMount::y_m>("y_m", "m", -5.0, 5.0, "...in the vehicle frame"),
    rows::required<&InfraredMount::yaw_rad, rows::kRadPerDeg>(
        "yaw_deg", "deg", -180.0, 180.0, "counter-clockwise from straight ahead"),
    rcs::param<&InfraredMount::min_range_m>("min_range_m", "m", 0.0, 20.0, "shortest range"),
    rcs::param<&InfraredMount::max_range_m>("max_range_m", "m", 0.0, 20.0,
                                            "at or beyond: nothing seen"),
};

bool check_mount(const InfraredMount& m, const InfraredMount&, const rcs::ConfigTable& t,
                 rcs::ConfigError& error) {
  if (m.max_range_m <= m.min_range_m) {
    error = t.error_at("max_range_m", "must be above min_range_m");
    return false;
  }
  return true;
}

// [infrared.left] and [infrared.right] are read with the generic reader, as files of their own.
constexpr rcs::Section<InfraredMount> kMountSections[] = {
    rcs::section<InfraredMount, check_mount>("", kMountParams),
};

// Not a parameter row but a sub-table of them: the row [infrared] needs for the key, so that the
// table's allowed keys stay "cost", "left", "right". The docs show its value as an inline table
// and its range as the mount rows' ranges, both rendered from kMountParams.
template <auto Member>
bool read_mount(const rcs::Param<ContactParams>& p, const rcs::ConfigTable& t, ContactParams& c,
                rcs::ConfigError& error) {
  rcs::ConfigTable sub;
  if (!t.has(p.key))
    return true;
  return t.required_table(p.key, sub, error) &&
         rcs::read_params(sub, kMountSections, c.*Member, error);
}

template <auto Member>
std::string mount_value(const rcs::Param<ContactParams>&, const ContactParams& c) {
  std::string text = "{ ";
  for (const rcs::ParamDoc& d : rcs::describe_params(kMountSections, c.*Member))
    text += (text.size() > 2 ? ", " : "") + d.key + " = " + d.value;
  return text + " }";
}

std::string mount_range(const rcs::Param<ContactParams>&) {
  std::string text;
  for (const rcs::ParamDoc& d : rcs::describe_params(kMountSections, InfraredMount{}))
    text += (text.empty() ? "" : "; ") + d.key + " " + d.range;
  return text;
}

template <auto Member>
constexpr rcs::Param<ContactParams> mount(std::string_view key, std::string_view meaning) {
  rcs::Param<ContactParams> p{};
  p.key = key;
  p.meaning = meaning;
  p.read = &read_mount<Member>;
  p.value_text = &mount_value<Member>;
  p.range_text = &mount_range;
  return p;
}

constexpr rcs::Param<ContactParams> kFootprintParams[] = {
    rows::required<&ContactParams::front_x_m>("front_x_m", "m", -5.0, 5.0, "the bumper line"),
    rows::required<&ContactParams::rear_x_m>("rear_x_m", "m", -5.0, 5.0, "the rear edge"),
    rows::required<&ContactParams::width_m>("width_m", "m", 0.1, 5.0, "footprint width"),
    rcs::param<&ContactParams::cell_size_m>("cell_size_m", "m", 0.05, 1.0,
                                            "spacing of the cells written (WM1's cell size)"),
};

bool check_footprint(const ContactParams& p, const ContactParams&, const rcs::ConfigTable& t,
                     rcs::ConfigError& error) {
  if (p.front_x_m <= p.rear_x_m) {
    error = t.error_at("front_x_m", "must be ahead of rear_x_m");
    return false;
  }
  return true;
}

constexpr rcs::Param<ContactParams> kBumperParams[] = {
    rcs::param<&ContactParams::bumper_width_m>("width_m", "m", 0.05, 5.0,
                                               "centred on the front wheels"),
    rcs::param<&ContactParams::bumper_depth_m>("depth_m", "m", 0.05, 2.0,
                                               "lethal cells reach this far ahead of the bumper"),
};

constexpr rcs::Param<ContactParams> kInfraredParams[] = {
    rcs::param<&ContactParams::infrared_cost>("cost", "cost", 0, 250,
                                              "cost of the cell at a measured range"),
    mount<&ContactParams::infrared_left>("left", "the left sensor (VehicleStatus::range_left_m)"),
    mount<&ContactParams::infrared_right>("right", "the right sensor"),
};

constexpr rcs::Param<ContactParams> kSlipParams[] = {
    rcs::param<&ContactParams::slip_on_ratio>("on_ratio", "", 0.0, 1.0,
                                              "slip ratio slipping from here up"),
    rcs::param<&ContactParams::slip_off_ratio>("off_ratio", "", 0.0, 1.0,
                                               "no longer slipping from here down"),
    rcs::param<&ContactParams::slip_min_wheel_speed_mps>("min_wheel_speed_mps", "m/s", 0.01, 10.0,
                                                         "slower wheels: not slipping"),
    rcs::param<&ContactParams::slip_cost>("cost", "cost", 0, 250,
                                          "under the footprint while slipping"),
};

bool check_slip(const ContactParams& p, const ContactParams&, const rcs::ConfigTable& t,
                rcs::ConfigError& error) {
  if (p.slip_off_ratio >= p.slip_on_ratio) {
    error = t.error_at("off_ratio", "must be below on_ratio");
    return false;
  }
  return true;
}

constexpr rcs::Param<ContactParams> kResistanceParams[] = {
    rcs::param<&ContactParams::current_on_a>("current_on_a", "A", 0.0, 200.0,
                                             "larger motor current from which resistance starts"),
    rcs::param<&ContactParams::current_off_a>("current_off_a", "A", 0.0, 200.0,
                                              "and from which it ends"),
    rcs::param<&ContactParams::resist_on_speed_mps>("on_speed_mps", "m/s", 0.0, 10.0,
                                                    "resistance starts at or below this ground "
                                                    "speed"),
    rcs::param<&ContactParams::resist_off_speed_mps>("off_speed_mps", "m/s", 0.0, 10.0,
                                                     "and ends above this one"),
    rows::degrees<&ContactParams::hill_pitch_rad>("hill_pitch_deg", 0.0, 60.0,
                                                  "nose up at least this: a hill, else pushing"),
    rcs::param<&ContactParams::hill_cost>("hill_cost", "cost", 0, 250,
                                          "under the footprint on a hill"),
    rcs::param<&ContactParams::push_cost>("push_cost", "cost", 0, 250,
                                          "one row ahead of the bumper while pushing"),
};

bool check_resistance(const ContactParams& p, const ContactParams&, const rcs::ConfigTable& t,
                      rcs::ConfigError& error) {
  if (p.current_off_a >= p.current_on_a) {
    error = t.error_at("current_off_a", "must be below current_on_a");
    return false;
  }
  if (p.resist_on_speed_mps >= p.resist_off_speed_mps) {
    error = t.error_at("on_speed_mps", "must be below off_speed_mps");
    return false;
  }
  return true;
}

constexpr rcs::Section<ContactParams> kContactParams[] = {
    rcs::section<ContactParams, check_footprint>("footprint", kFootprintParams),
    rcs::section<ContactParams>("bumper", kBumperParams),
    rcs::section<ContactParams>("infrared", kInfraredParams),
    rcs::section<ContactParams, check_slip>("slip", kSlipParams),
    rcs::section<ContactParams, check_resistance>("resistance", kResistanceParams),
};

}  // namespace

std::span<const rcs::Section<ContactParams>> contact_params() {
  return kContactParams;
}

bool load_contact_config(const std::string& path, ContactParams& out, rcs::ConfigError& error) {
  return rcs::load_params(path, contact_params(), out, error);
}

bool parse_contact_config(std::string_view text, const std::string& source_name, ContactParams& out,
                          rcs::ConfigError& error) {
  return rcs::parse_params(text, source_name, contact_params(), out, error);
}

}  // namespace traverse::perception
