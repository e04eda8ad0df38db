#include "planning/mission/goal_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace traverse::planning::supervisor {

namespace {

constexpr std::string_view kTopKeys[] = {"goal"};
constexpr std::string_view kGoalKeys[] = {"utm_zone", "hemisphere",  "easting",
                                          "northing", "tolerance_m", "time_limit_s"};
constexpr std::string_view kHemispheres[] = {"north", "south"};

bool read_goal(const rcs::ConfigTable& root, MissionGoal& out, rcs::ConfigError& error) {
  MissionGoal g = out;
  rcs::ConfigTable t;
  std::size_t hemisphere = 0;
  // Eastings of a UTM zone stay within about 160..840 km; northings within 0..10000 km.
  if (!root.check_keys(kTopKeys, error) || !root.required_table("goal", t, error) ||
      !t.check_keys(kGoalKeys, error) ||
      !t.required_integer<int>("utm_zone", 1, 60, g.utm_zone, error) ||
      !t.required_choice("hemisphere", kHemispheres, hemisphere, error) ||
      !t.required_number("easting", 100'000.0, 900'000.0, g.easting_m, error) ||
      !t.required_number("northing", 0.0, 10'000'000.0, g.northing_m, error) ||
      !t.optional_number("tolerance_m", 0.1, 50.0, g.tolerance_m, error) ||
      !t.optional_number("time_limit_s", 1.0, 86'400.0, g.time_limit_s, error)) {
    return false;
  }
  g.north = hemisphere == 0;
  out = g;
  return true;
}

}  // namespace

bool load_goal_file(const std::string& path, MissionGoal& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_goal(document.root(), out, error);
}

bool parse_goal_file(std::string_view text, const std::string& source_name, MissionGoal& out,
                     rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_goal(document.root(), out, error);
}

bool save_goal_file(const MissionGoal& goal, const std::string& comment, const std::string& path,
                    std::string& error) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    error = path + ": cannot write the goal file: " + std::strerror(errno);
    return false;
  }
  // %.17g: 17 significant digits always read back as the same double.
  std::fprintf(f,
               "# %s\n[goal]\nutm_zone = %d\nhemisphere = \"%s\"\neasting = %.17g\n"
               "northing = %.17g\ntolerance_m = %.17g\ntime_limit_s = %.17g\n",
               comment.c_str(), goal.utm_zone, goal.north ? "north" : "south", goal.easting_m,
               goal.northing_m, goal.tolerance_m, goal.time_limit_s);
  const bool written = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !written) {
    error = path + ": cannot write the goal file: " + std::strerror(errno);
    return false;
  }
  return true;
}

}  // namespace traverse::planning::supervisor
