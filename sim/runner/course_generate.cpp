#include "sim/runner/course_generate.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

#include "sim/runner/run_report.hpp"
#include "sim/world/world_builder.hpp"

namespace traverse::runner {

bool generate_course_with_floor(sim::CourseFamily family, std::uint64_t seed,
                                const sim::VehicleParams& vehicle, CheckedCourse& out,
                                std::string& error) {
  for (int attempt = 0; attempt < kGenerateAttempts; ++attempt) {
    CheckedCourse checked;
    if (!sim::generate_course(family, seed, attempt, checked.generated, error))
      return false;
    auto world = std::make_unique<sim::World>();
    sim::build_world(checked.generated.course.world, *world);
    checked.floor = course_floor(*world, checked.generated.course, vehicle.body_radius_m,
                                 vehicle.max_wheel_speed_mps);
    if (!checked.floor.found())
      continue;
    const double limit = std::max(
        kMinTimeLimit_s, 10.0 * std::ceil(kTimeLimitPerFloorTime * checked.floor.time_s / 10.0));
    sim::set_time_limit(checked.generated, limit);
    out = std::move(checked);
    return true;
  }
  error = "family " + std::string(sim::course_family_name(family)) + " seed " +
          std::to_string(seed) + ": no clear path from the start to the goal in " +
          std::to_string(kGenerateAttempts) + " draws";
  return false;
}

bool family_option(const std::string& name, sim::CourseFamily& family, std::ostream& err) {
  if (sim::course_family_of(name, family))
    return true;
  err << "error: --family " << name << ": unknown family (one of";
  for (std::string_view known : sim::course_family_names())
    err << " " << known;
  err << ")\n";
  return false;
}

int run_course_generate_command(const CourseGenerateOptions& options, std::ostream& out,
                                std::ostream& err) {
  sim::CourseFamily family{};
  if (!family_option(options.family, family, err))
    return 1;
  sim::VehicleParams vehicle;
  rcs::ConfigError config_error;
  if (!sim::load_vehicle_limits(options.config + "/comms.toml", vehicle, config_error)) {
    err << "error: " << config_error.to_string() << "\n";
    return 1;
  }
  CheckedCourse checked;
  std::string error;
  if (!generate_course_with_floor(family, options.seed, vehicle, checked, error) ||
      !write_text_file(options.out, checked.generated.text, error)) {
    err << "error: " << error << "\n";
    return 1;
  }
  const sim::GeneratedCourse& g = checked.generated;
  // The line: file, family (and what mixed drew), seed, goal, floor, time limit, redraws.
  const std::string drawn = family == sim::CourseFamily::kMixed
                                ? " as " + std::string(sim::course_family_name(g.drawn))
                                : std::string();
  char line[320];
  std::snprintf(line, sizeof(line),
                "%s: family %s%s seed %llu, goal %.1f m at bearing %.1f deg (counter-clockwise "
                "from east), floor %.1f m in %.1f s, time limit %.0f s",
                options.out.c_str(), options.family.c_str(), drawn.c_str(),
                static_cast<unsigned long long>(options.seed), g.goal_distance_m,
                g.goal_bearing_deg, checked.floor.path_m, checked.floor.time_s,
                g.course.time_limit_s);
  out << line;
  if (g.attempt > 0)
    out << " (draw " << g.attempt + 1 << ": the draws before had no floor)";
  out << "\n";
  return 0;
}

}  // namespace traverse::runner
