#include "tools/plan_command.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>
#include <vector>

#include "planning/astar/grid_astar.hpp"
#include "planning/astar/movingai.hpp"
#include "planning/cost_table/cost_table.hpp"
#include "planning/cost_table/planner_config.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include "tools/image_file.hpp"

namespace traverse::tools {

namespace {

namespace astar = planning::astar;
namespace cost_table = planning::cost_table;

// One planner for every map the tool accepts (den312d, arena and anything up to 1024 square);
// about 50 MB, so on the heap.
using ToolPlanner = astar::GridAStar<astar::kMaxMovingAiSide, astar::kMaxMovingAiSide>;

bool parse_cell(const std::string& text, const char* what, astar::GridCell& out,
                std::ostream& err) {
  const std::size_t comma = text.find(',');
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (comma != std::string::npos) {
    const auto x = std::from_chars(begin, begin + comma, out.x);
    const auto y = std::from_chars(begin + comma + 1, end, out.y);
    if (x.ec == std::errc() && x.ptr == begin + comma && y.ec == std::errc() && y.ptr == end &&
        comma > 0 && comma + 1 < text.size()) {
      return true;
    }
  }
  err << "error: " << what << " '" << text << "': expected X,Y (two integers)\n";
  return false;
}

struct Problem {
  astar::GridCell start;
  astar::GridCell goal;
};

void print_row(std::ostream& out, std::size_t index, const Problem& p, const astar::PlanResult& r,
               long long micros) {
  char length[32];
  if (r.found())
    std::snprintf(length, sizeof(length), "%.6g", r.cost);
  else
    std::snprintf(length, sizeof(length), "-1");
  out << index << ',' << p.start.x << ',' << p.start.y << ',' << p.goal.x << ',' << p.goal.y << ','
      << length << ',' << r.expansions << ',' << micros << '\n';
}

// Plans every problem on one grid and prints a row each; the path goes to `path` (last problem).
void plan_all(ToolPlanner& planner, const astar::StepCosts& costs,
              const std::vector<Problem>& problems, std::vector<astar::GridCell>& path,
              astar::PlanResult& last, std::ostream& out) {
  out << kPlanCsvHeader << '\n';
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    last = planner.search(costs, problems[i].start, problems[i].goal, path);
    const auto t1 = std::chrono::steady_clock::now();
    print_row(out, i, problems[i], last,
              std::chrono::duration_cast<std::chrono::microseconds>(t1 - t0).count());
  }
}

bool start_and_goal(const PlanCommandOptions& o, std::vector<Problem>& problems,
                    std::ostream& err) {
  if (o.start.empty() || o.goal.empty()) {
    err << "error: --start X,Y and --goal X,Y are needed"
        << (o.map.empty() ? "" : " without --scen") << "\n";
    return false;
  }
  Problem p;
  if (!parse_cell(o.start, "--start", p.start, err) || !parse_cell(o.goal, "--goal", p.goal, err))
    return false;
  problems.push_back(p);
  return true;
}

// --start and --goal must name cells of the map: A* would otherwise report "no path" (length -1)
// and the command exit 0 for a request that could never be met.
bool inside_map(const PlanCommandOptions& o, const Problem& p, int width, int height,
                std::ostream& err) {
  auto check = [&](const astar::GridCell& c, const char* what, const std::string& text) {
    if (c.x >= 0 && c.y >= 0 && c.x < width && c.y < height)
      return true;
    err << "error: " << what << ' ' << text << " is outside the map (" << width << 'x' << height
        << ": x 0.." << width - 1 << ", y 0.." << height - 1 << ")\n";
    return false;
  };
  return check(p.start, "--start", o.start) && check(p.goal, "--goal", o.goal);
}

int run_movingai(const PlanCommandOptions& o, std::ostream& out, std::ostream& err) {
  astar::MovingAiMap map;
  astar::LoadError error;
  if (!astar::load_movingai_map(o.map, map, error)) {
    err << "error: " << error.to_string() << "\n";
    return 1;
  }
  std::vector<Problem> problems;
  if (!o.scen.empty()) {
    std::vector<astar::MovingAiProblem> scen;
    if (!astar::load_movingai_scen(o.scen, map, scen, error)) {
      err << "error: " << error.to_string() << "\n";
      return 1;
    }
    for (const auto& p : scen)
      problems.push_back({{p.start_x, p.start_y}, {p.goal_x, p.goal_y}});
  } else if (!start_and_goal(o, problems, err) ||
             !inside_map(o, problems[0], map.width, map.height, err)) {
    return 1;
  }
  auto planner = std::make_unique<ToolPlanner>();
  std::vector<astar::GridCell> path(static_cast<std::size_t>(map.width * map.height));
  astar::PlanResult last;
  plan_all(*planner, {map.factors.data(), map.width, map.height, 1.0f}, problems, path, last, out);
  return 0;
}

int run_grid(const PlanCommandOptions& o, std::ostream& out, std::ostream& err) {
  cost_table::CostTableConfig config;
  if (!o.config.empty()) {
    rcs::ConfigError error;
    if (!cost_table::load_planner_config(o.config, config, error)) {
      err << "error: " << error.to_string() << "\n";
      return 1;
    }
  }
  std::vector<Problem> problems;
  if (!start_and_goal(o, problems, err))
    return 1;
  cv::Mat image;
  std::string image_error;
  if (!tools::load_image(o.grid, cv::IMREAD_GRAYSCALE, astar::kMaxMovingAiSide, image,
                         image_error)) {
    err << "error: " << image_error << "\n";
    return 1;
  }
  if (image.cols > astar::kMaxMovingAiSide || image.rows > astar::kMaxMovingAiSide) {
    err << "error: " << o.grid << ": " << image.cols << "x" << image.rows
        << " is larger than the planner's " << astar::kMaxMovingAiSide << " square\n";
    return 1;
  }
  if (!inside_map(o, problems[0], image.cols, image.rows, err))
    return 1;
  // Pixel (x, y) is cell (x, y): the image is planned as drawn, row 0 at the top.
  const cv::Mat grey = image.isContinuous() ? image : image.clone();
  const mapping::CostGridView view{grey.ptr<mapping::Cost>(0), grey.cols, grey.rows};
  const cost_table::CostTable table(config);
  std::vector<float> factors(static_cast<std::size_t>(grey.cols * grey.rows));
  if (o.heading_set) {
    const double heading = o.heading_deg * 3.14159265358979323846 / 180.0;
    (void)table.build(view, {problems[0].start.x, problems[0].start.y, heading}, factors);
  } else {
    (void)table.build(view, factors);
  }
  auto planner = std::make_unique<ToolPlanner>();
  std::vector<astar::GridCell> path(factors.size());
  astar::PlanResult r;
  plan_all(*planner, {factors.data(), grey.cols, grey.rows, table.min_factor()}, problems, path, r,
           out);
  if (!r.found())
    err << "no path: " << astar::to_string(r.status) << "\n";
  if (!o.out.empty()) {
    cv::Mat drawn;
    cv::cvtColor(grey, drawn, cv::COLOR_GRAY2BGR);
    for (std::size_t i = 0; r.status == astar::PlanStatus::kFound && i < r.path_cells; ++i)
      drawn.at<cv::Vec3b>(path[i].y, path[i].x) = cv::Vec3b(0, 0, 255);
    if (!cv::imwrite(o.out, drawn)) {
      err << "error: " << o.out << ": cannot write the image\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace

int run_plan_command(const PlanCommandOptions& options, std::ostream& out, std::ostream& err) {
  if (options.map.empty() == options.grid.empty()) {
    err << "error: give either --map (with --scen, or --start and --goal) or --grid\n";
    return 1;
  }
  if (!options.map.empty())
    return run_movingai(options, out, err);
  return run_grid(options, out, err);
}

}  // namespace traverse::tools
