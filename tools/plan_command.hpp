// `traverse plan`: the BG2 A* planner (paper section 5; DESIGN.md section 7) as a tool. Runs a
// Moving AI benchmark (.map + .scen, one CSV row per problem) or plans on a cost image (grey level
// = terrain cost, through the cost table) and draws the path on a copy. See docs/planner.md.
#pragma once

#include <iosfwd>
#include <string>

namespace traverse::tools {

struct PlanCommandOptions {
  std::string map;     // Moving AI .map
  std::string scen;    // Moving AI .map.scen; without it, --start and --goal give one problem
  std::string grid;    // cost image, 8-bit grey
  std::string start;   // "X,Y"
  std::string goal;    // "X,Y"
  std::string out;     // with --grid: where to write the image with the path drawn on it
  std::string config;  // planner.toml for the cost table (defaults when empty)
  double heading_deg = 0.0;
  bool heading_set = false;  // apply the heading bias around the start
};

// The CSV header, first line of every successful run.
inline constexpr const char* kPlanCsvHeader =
    "problem,start_x,start_y,goal_x,goal_y,length,expansions,micros";

// Exit codes: 0 ok (unreachable problems are rows with length -1), 1 bad input (message on err
// naming the file and line).
int run_plan_command(const PlanCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace traverse::tools
