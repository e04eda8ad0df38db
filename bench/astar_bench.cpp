// GridAStar against the obvious peer, Boost Graph Library's astar_search, on 201x201 grids (the
// planner's size, DESIGN.md sections 7 and 10): open ground, random obstacles with random
// multipliers, and a maze. Both search the same graph (8-connected, no corner cutting, a step
// costs its length times the entered cell's multiplier) with the same octile heuristic. Before
// timing, every problem is solved by both and the costs must agree. Then 1000 plans each give
// p50/p99 and expansions per second, and Google Benchmark gives the ratio.
#include <benchmark/benchmark.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/astar_search.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench/best_time_reporter.hpp"
#include "planning/astar/grid_astar.hpp"

namespace traverse::planning::astar {
namespace {

constexpr int kSide = 201;
constexpr int kProblems = 64;
constexpr int kTimedPlans = 1000;
using Planner = GridAStar<kSide, kSide>;

struct Grid {
  std::string name;
  std::vector<float> factors = std::vector<float>(kSide * kSide, 1.0f);
  std::vector<std::pair<GridCell, GridCell>> problems;
  float min_factor = 1.0f;
  bool passable(int x, int y) const {
    return x >= 0 && y >= 0 && x < kSide && y < kSide && is_passable(factors[y * kSide + x]);
  }
  StepCosts costs() const { return {factors.data(), kSide, kSide, min_factor}; }
};

Grid open_grid() {
  Grid g;
  g.name = "open";
  return g;
}

Grid random_grid(std::mt19937& rng) {
  Grid g;
  g.name = "random";
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_real_distribution<float> m(1.0f, 3.0f);
  for (float& f : g.factors)
    f = u(rng) < 0.25 ? kBlocked : m(rng);
  g.min_factor = min_passable_factor(g.factors.data(), g.factors.size());
  return g;
}

// Depth-first maze on the odd cells: one-cell corridors, one route between any two cells.
Grid maze_grid(std::mt19937& rng) {
  Grid g;
  g.name = "maze";
  std::fill(g.factors.begin(), g.factors.end(), kBlocked);
  std::vector<GridCell> stack = {{1, 1}};
  g.factors[1 * kSide + 1] = 1.0f;
  while (!stack.empty()) {
    const GridCell c = stack.back();
    GridCell next[4];
    int n = 0;
    for (const GridCell d : {GridCell{2, 0}, GridCell{-2, 0}, GridCell{0, 2}, GridCell{0, -2}}) {
      const GridCell t{c.x + d.x, c.y + d.y};
      if (t.x > 0 && t.y > 0 && t.x < kSide - 1 && t.y < kSide - 1 &&
          !is_passable(g.factors[t.y * kSide + t.x])) {
        next[n++] = t;
      }
    }
    if (n == 0) {
      stack.pop_back();
      continue;
    }
    const GridCell t = next[std::uniform_int_distribution<int>(0, n - 1)(rng)];
    g.factors[((c.y + t.y) / 2) * kSide + (c.x + t.x) / 2] = 1.0f;
    g.factors[t.y * kSide + t.x] = 1.0f;
    stack.push_back(t);
  }
  return g;
}

// Problems whose goal is reachable, far enough apart to make the search work.
void pick_problems(Grid& g, std::mt19937& rng, Planner& planner) {
  std::uniform_int_distribution<int> u(0, kSide - 1);
  while (static_cast<int>(g.problems.size()) < kProblems) {
    const GridCell s{u(rng), u(rng)};
    const GridCell t{u(rng), u(rng)};
    if (!g.passable(s.x, s.y) || !g.passable(t.x, t.y) ||
        std::abs(s.x - t.x) + std::abs(s.y - t.y) < 100)
      continue;
    if (planner.search(g.costs(), s, t, {}).found())
      g.problems.push_back({s, t});
  }
}

// ---- the peer: BGL on an explicit adjacency list of the same graph ----

using BglGraph =
    boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS, boost::no_property,
                          boost::property<boost::edge_weight_t, double>>;
using Vertex = boost::graph_traits<BglGraph>::vertex_descriptor;

BglGraph to_bgl(const Grid& g) {
  BglGraph graph(kSide * kSide);
  for (int y = 0; y < kSide; ++y) {
    for (int x = 0; x < kSide; ++x) {
      if (!g.passable(x, y))
        continue;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx == 0 && dy == 0) || !g.passable(x + dx, y + dy))
            continue;
          if (dx != 0 && dy != 0 && (!g.passable(x + dx, y) || !g.passable(x, y + dy)))
            continue;
          const double len = (dx != 0 && dy != 0) ? kSqrt2 : 1.0;
          boost::add_edge(static_cast<Vertex>(y * kSide + x),
                          static_cast<Vertex>((y + dy) * kSide + x + dx),
                          len * static_cast<double>(g.factors[(y + dy) * kSide + x + dx]), graph);
        }
      }
    }
  }
  return graph;
}

class Octile : public boost::astar_heuristic<BglGraph, double> {
 public:
  Octile(GridCell goal, double scale) : goal_(goal), scale_(scale) {}
  double operator()(Vertex v) const {
    const int dx = std::abs(static_cast<int>(v % kSide) - goal_.x);
    const int dy = std::abs(static_cast<int>(v / kSide) - goal_.y);
    const int lo = std::min(dx, dy);
    const int hi = std::max(dx, dy);
    return scale_ * (static_cast<double>(hi - lo) + kSqrt2 * static_cast<double>(lo));
  }

 private:
  GridCell goal_;
  double scale_;
};

struct FoundGoal {};

class GoalVisitor : public boost::default_astar_visitor {
 public:
  GoalVisitor(Vertex goal, std::uint32_t* expansions) : goal_(goal), expansions_(expansions) {}
  void examine_vertex(Vertex u, const BglGraph&) {
    ++*expansions_;
    if (u == goal_)
      throw FoundGoal{};  // BGL's documented way to stop at the goal
  }

 private:
  Vertex goal_;
  std::uint32_t* expansions_;
};

// Property maps allocated once, as a careful BGL user would.
struct BglPlanner {
  explicit BglPlanner(const Grid& g)
      : graph(to_bgl(g)),
        pred(kSide * kSide),
        dist(kSide * kSide),
        rank(kSide * kSide),
        color(kSide * kSide),
        scale(g.min_factor) {}

  double plan(GridCell s, GridCell t, std::uint32_t& expansions) {
    const Vertex start = static_cast<Vertex>(s.y * kSide + s.x);
    const Vertex goal = static_cast<Vertex>(t.y * kSide + t.x);
    expansions = 0;
    try {
      boost::astar_search(graph, start, Octile(t, scale),
                          boost::predecessor_map(pred.data())
                              .distance_map(dist.data())
                              .rank_map(rank.data())
                              .color_map(color.data())
                              .visitor(GoalVisitor(goal, &expansions)));
    } catch (const FoundGoal&) {
      return dist[goal];
    }
    return -1.0;
  }

  BglGraph graph;
  std::vector<Vertex> pred;
  std::vector<double> dist;
  std::vector<double> rank;
  std::vector<boost::default_color_type> color;
  double scale;
};

// ---- the runs ----

struct Case {
  Grid grid;
  std::unique_ptr<BglPlanner> bgl;
};
std::vector<Case>* g_cases = nullptr;
Planner* g_planner = nullptr;

void bm_ours(benchmark::State& state, const Case* c) {
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [s, t] = c->grid.problems[i++ % c->grid.problems.size()];
    benchmark::DoNotOptimize(g_planner->search(c->grid.costs(), s, t, {}));
  }
}

void bm_bgl(benchmark::State& state, const Case* c) {
  std::size_t i = 0;
  std::uint32_t expansions = 0;
  for (auto _ : state) {
    const auto& [s, t] = c->grid.problems[i++ % c->grid.problems.size()];
    benchmark::DoNotOptimize(c->bgl->plan(s, t, expansions));
  }
}

// Same check for both: all problems agree on the cost, or the comparison means nothing.
bool costs_agree(Case& c) {
  int equal = 0;
  for (const auto& [s, t] : c.grid.problems) {
    std::uint32_t expansions = 0;
    const PlanResult ours = g_planner->search(c.grid.costs(), s, t, {});
    const double peer = c.bgl->plan(s, t, expansions);
    if (ours.found() && std::abs(ours.cost - peer) <= 1e-9 * std::max(1.0, peer))
      ++equal;
    else
      std::printf("MISMATCH %s (%d,%d)->(%d,%d): ours %.9f, bgl %.9f\n", c.grid.name.c_str(), s.x,
                  s.y, t.x, t.y, ours.cost, peer);
  }
  std::printf("%s: path costs equal on %d/%zu problems\n", c.grid.name.c_str(), equal,
              c.grid.problems.size());
  return equal == static_cast<int>(c.grid.problems.size());
}

double thread_cpu_micros() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

// Wall and thread CPU time per plan: on the shared machine the wall p99 mostly measures the
// time slices given to other users, the CPU p99 the search itself.
template <class Plan>
void time_plans(const char* who, const Case& c, Plan&& plan) {
  std::vector<double> wall(kTimedPlans);
  std::vector<double> cpu(kTimedPlans);
  std::uint64_t expansions = 0;
  double total_cpu = 0.0;
  for (int i = 0; i < kTimedPlans; ++i) {
    const auto& [s, t] = c.grid.problems[static_cast<std::size_t>(i) % c.grid.problems.size()];
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_micros();
    expansions += plan(s, t);
    const double c1 = thread_cpu_micros();
    const auto t1 = std::chrono::steady_clock::now();
    wall[static_cast<std::size_t>(i)] = std::chrono::duration<double, std::micro>(t1 - t0).count();
    cpu[static_cast<std::size_t>(i)] = c1 - c0;
    total_cpu += c1 - c0;
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  std::printf(
      "%s %-6s: %d plans, CPU p50 %.0f us p99 %.0f us, wall p50 %.0f us p99 %.0f us, "
      "%.2f M expansions/s (CPU), %.0f expansions/plan\n",
      who, c.grid.name.c_str(), kTimedPlans, cpu[kTimedPlans / 2], cpu[kTimedPlans * 99 / 100],
      wall[kTimedPlans / 2], wall[kTimedPlans * 99 / 100],
      static_cast<double>(expansions) / total_cpu, static_cast<double>(expansions) / kTimedPlans);
}

}  // namespace
}  // namespace traverse::planning::astar

int main(int argc, char** argv) {
  using namespace traverse::planning::astar;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;

  auto planner = std::make_unique<Planner>();
  g_planner = planner.get();
  std::mt19937 rng(201);
  std::vector<Case> cases;
  cases.push_back({open_grid(), nullptr});
  cases.push_back({random_grid(rng), nullptr});
  cases.push_back({maze_grid(rng), nullptr});
  g_cases = &cases;
  // Neither side's set-up is timed: BGL's adjacency list (which has passability, the corner rule
  // and the weights folded into its edges) is built here, while ours has none: each search reads
  // the multipliers as the vehicle gives them, a new grid every plan.
  std::printf(
      "timed: one search each; BGL's graph and property maps are built beforehand, ours "
      "needs no preparation\n");
  bool ok = true;
  for (Case& c : cases) {
    pick_problems(c.grid, rng, *planner);
    c.bgl = std::make_unique<BglPlanner>(c.grid);
    ok = costs_agree(c) && ok;
  }
  if (!ok) {
    std::printf("FAILED: the two planners disagree on path costs\n");
    return 1;
  }
  for (const Case& c : cases) {
    time_plans("ours", c, [&](GridCell s, GridCell t) {
      return planner->search(c.grid.costs(), s, t, {}).expansions;
    });
    time_plans("bgl ", c, [&](GridCell s, GridCell t) {
      std::uint32_t e = 0;
      c.bgl->plan(s, t, e);
      return e;
    });
  }

  for (const Case& c : cases) {
    benchmark::RegisterBenchmark(("astar_ours/" + c.grid.name).c_str(), bm_ours, &c);
    benchmark::RegisterBenchmark(("astar_bgl/" + c.grid.name).c_str(), bm_bgl, &c);
  }
  // CPU time: Boost's timings swung most with the load of other jobs on the shared machine.
  traverse::bench::BestTimeReporter reporter(traverse::bench::BestTimeReporter::Measure::kCpuTime);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  std::fflush(stdout);
  std::printf("\n");
  const auto& best = reporter.best();
  for (const Case& c : cases) {
    const auto ours = best.find("astar_ours/" + c.grid.name);
    const auto peer = best.find("astar_bgl/" + c.grid.name);
    if (ours == best.end() || peer == best.end() || peer->second <= 0)
      continue;
    std::printf("ratio astar_%s = %.2f (ours/peer, lower is better; target <= 0.33)\n",
                c.grid.name.c_str(), ours->second / peer->second);
  }
  return 0;
}
