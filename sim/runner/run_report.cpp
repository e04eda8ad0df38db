#include "sim/runner/run_report.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "planning/behaviours/behaviour_table.hpp"

namespace traverse::runner {
namespace {

template <class... Args>
std::string format(const char* f, Args... args) {
  char line[512];
  std::snprintf(line, sizeof line, f, args...);
  return line;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\')
      out += '\\';
    if (static_cast<unsigned char>(c) < 0x20)
      continue;
    out += c;
  }
  return out + "\"";
}

std::string run_json(const RunResult& r) {
  std::string out = format(
      "{\"run\": %d, \"success\": %s, \"end\": %s, \"time_s\": %.2f, \"distance_m\": %.2f, "
      "\"mean_speed_mps\": %.3f, \"final_distance_to_goal_m\": %.2f, \"bumper_hits\": %u, "
      "\"stuck_events\": %u, \"behaviours\": {",
      r.run, r.success ? "true" : "false", json_string(r.end_reason).c_str(), r.time_s,
      r.distance_m, r.mean_speed_mps, r.final_distance_to_goal_m, r.bumper_hits, r.stuck_events);
  for (std::size_t b = 0; b < r.behaviour_cycles.size(); ++b)
    out += format("%s\"%s\": %u", b == 0 ? "" : ", ",
                  planning::behaviours::to_string(static_cast<planning::behaviours::Behaviour>(b)),
                  r.behaviour_cycles[b]);
  out += format(
      "}, \"deadline_misses\": %u, \"allocations_after_start\": %llu, "
      "\"helper_allocations_after_start\": %llu, "
      "\"controller_memory_bytes\": %llu, \"sim_hash\": \"%016llx\", \"warnings\": [",
      r.deadline_misses, static_cast<unsigned long long>(r.allocations_after_start),
      static_cast<unsigned long long>(r.helper_allocations_after_start),
      static_cast<unsigned long long>(r.controller_memory_bytes),
      static_cast<unsigned long long>(r.sim_hash));
  for (std::size_t i = 0; i < r.warnings.size(); ++i)
    out += (i == 0 ? "" : ", ") + json_string(r.warnings[i]);
  return out + "]}";
}

// Every run's warnings, each with its run: "run 2: FILE: reason".
std::vector<std::string> all_warnings(const CourseReport& report) {
  std::vector<std::string> out;
  for (const auto* runs : {&report.runs, &report.baseline_runs})
    for (const RunResult& r : *runs)
      for (const std::string& w : r.warnings)
        out.push_back((runs == &report.runs ? "run " : "baseline run ") + std::to_string(r.run) +
                      ": " + w);
  return out;
}

std::string runs_json(const std::vector<RunResult>& runs) {
  std::string out = "[";
  for (std::size_t i = 0; i < runs.size(); ++i)
    out += (i == 0 ? "\n    " : ",\n    ") + run_json(runs[i]);
  return out + "\n  ]";
}

std::string runs_table(const std::vector<RunResult>& runs) {
  std::string out =
      "| run | result | time (s) | distance (m) | mean speed (m/s) | bumps | stuck | deadline "
      "misses | allocations | controller memory (MiB) | wall (s) |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const RunResult& r : runs)
    out += format("| %d | %s (%s) | %.1f | %.1f | %.2f | %u | %u | %u | %llu | %s | %.0f |\n",
                  r.run, r.success ? "success" : "FAILED", r.end_reason.c_str(), r.time_s,
                  r.distance_m, r.mean_speed_mps, r.bumper_hits, r.stuck_events, r.deadline_misses,
                  static_cast<unsigned long long>(r.allocations_after_start),
                  mebibytes(r.controller_memory_bytes).c_str(), r.wall_s);
  return out;
}

// Every run of a course has the same floor; the first run's serves the course.
double floor_time_s(const CourseReport& report) {
  return report.runs.empty() ? 0.0 : report.runs.front().floor_time_s;
}

}  // namespace

std::string mebibytes(std::uint64_t bytes) {
  return format("%.1f", static_cast<double>(bytes) / (1024.0 * 1024.0));
}

double scored_time_s(const RunResult& r) {
  return r.success ? r.time_s : std::max(r.time_s, r.time_limit_s);
}

double mean_time_s(const std::vector<RunResult>& runs) {
  if (runs.empty())
    return 0.0;
  double total = 0.0;
  for (const RunResult& r : runs)
    total += scored_time_s(r);
  return total / static_cast<double>(runs.size());
}

std::string report_json(const CourseReport& report) {
  std::string out =
      "{\"course\": " + json_string(report.course) +
      format(
          ", \"seed\": %u, \"baseline\": %s, \"floor_path_m\": %.2f, "
          "\"floor_time_s\": %.2f,\n  \"runs\": ",
          report.seed, report.baseline ? "true" : "false",
          report.runs.empty() ? 0.0 : report.runs.front().floor_path_m, floor_time_s(report)) +
      runs_json(report.runs);
  if (!report.baseline_runs.empty())
    out += ",\n  \"baseline_runs\": " + runs_json(report.baseline_runs);
  out += ",\n  \"warnings\": [";
  const std::vector<std::string> warnings = all_warnings(report);
  for (std::size_t i = 0; i < warnings.size(); ++i)
    out += (i == 0 ? "\n    " : ",\n    ") + json_string(warnings[i]);
  return out + (warnings.empty() ? "]}\n" : "\n  ]}\n");
}

std::string report_markdown(const CourseReport& report) {
  std::string out =
      "# Course `" + report.course + "`" + (report.baseline ? " (baseline)" : "") + "\n\n" +
      report.description + "\n\n" +
      format("Seed %u. Times are mission times on the simulated clock.\n\n", report.seed) +
      runs_table(report.runs);
  if (const std::vector<std::string> warnings = all_warnings(report); !warnings.empty()) {
    out += "\n## Warnings (learning refused or not saved)\n\n";
    for (const std::string& w : warnings)
      out += "- " + w + "\n";
  }
  if (floor_time_s(report) > 0.0)
    out += format(
        "\nThe floor: the shortest path from the start to the goal circle that keeps the body "
        "clear "
        "of the true world's obstacles is %.1f m, %.1f s at top speed (magenta in the truth "
        "pictures); no run is faster but by the GPS error the goal is judged with. Run 1 took "
        "%.2fx "
        "that.\n",
        report.runs.front().floor_path_m, floor_time_s(report),
        report.runs.front().time_s / floor_time_s(report));
  if (report.runs.size() >= 3 && report.runs[0].time_s > 0.0)
    out += format("\nRun 3 took %.0f%% of run 1's time.\n",
                  100.0 * report.runs[2].time_s / report.runs[0].time_s);
  if (!report.baseline_runs.empty()) {
    out += "\n## Baseline (learning off: stereo only, no colour models, no memory)\n\n" +
           runs_table(report.baseline_runs);
    const double ours = mean_time_s(report.runs), base = mean_time_s(report.baseline_runs);
    if (base > 0.0)
      out += format("\nMean time: %.1f s against the baseline's %.1f s: %.2fx (goal 0.5x).\n", ours,
                    base, ours / base);
  }
  out += "\n## Behaviours (10 Hz cycles in each while the mission ran)\n\n| run |";
  for (std::size_t b = 0; b < 6; ++b)
    out += std::string(" ") +
           planning::behaviours::to_string(static_cast<planning::behaviours::Behaviour>(b)) + " |";
  out += "\n|---|---|---|---|---|---|---|\n";
  for (const RunResult& r : report.runs) {
    out += format("| %d |", r.run);
    for (std::uint32_t n : r.behaviour_cycles)
      out += format(" %u |", n);
    out += "\n";
  }
  for (const RunResult& r : report.runs) {
    out += format(
        "\n## Run %d\n\nWM1 (local frame) and WM2 (global frame) at the end of the run, "
        "with the driven path (blue) and the last plan (magenta); the course's true "
        "traversability with the driven path and the floor's path (magenta).\n\n",
        r.run);
    out += format("![WM1](run%d_wm1.png) ![WM2](run%d_wm2.png)\n\n![truth](run%d_truth.png)\n",
                  r.run, r.run, r.run);
    out += "\n```\n" + r.timing + "```\n";
  }
  return out;
}

namespace {

// The suite's totals: the course means (ours and the baseline's) summed over the courses the
// baseline ran.
struct SuiteTotals {
  double ours = 0.0;
  double base = 0.0;
  double floor = 0.0;       // every run at the course's floor, over the courses that have one
  double floor_base = 0.0;  // the baseline's over the same courses
  int courses = 0;
  double ratio() const { return base > 0.0 ? ours / base : 0.0; }
  double floor_ratio() const { return floor_base > 0.0 ? floor / floor_base : 0.0; }
};

SuiteTotals suite_totals(const std::vector<CourseReport>& reports) {
  SuiteTotals t;
  for (const CourseReport& c : reports) {
    const double base = mean_time_s(c.baseline_runs);
    if (base <= 0.0)
      continue;
    t.ours += mean_time_s(c.runs);
    t.base += base;
    if (floor_time_s(c) > 0.0) {
      t.floor += floor_time_s(c);
      t.floor_base += base;
    }
    ++t.courses;
  }
  return t;
}

}  // namespace

std::string summary_markdown(const std::vector<CourseReport>& reports) {
  std::string out =
      "# Course suite\n\n| course | run 1 | run 2 | run 3 | all reached the goal | run 3 / run 1 | "
      "baseline mean (s) | ours mean (s) | ours / baseline | floor (s) "
      "|\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const CourseReport& c : reports) {
    std::string row = "| " + c.course + " |";
    bool all = !c.runs.empty();
    for (std::size_t i = 0; i < 3; ++i)
      row += i < c.runs.size()
                 ? format(" %.1f%s |", c.runs[i].time_s, c.runs[i].success ? "" : " (failed)")
                 : std::string(" - |");
    for (const RunResult& r : c.runs)
      all = all && r.success;
    row += all ? " yes |" : " NO |";
    row += c.runs.size() >= 3 && c.runs[0].time_s > 0.0
               ? format(" %.2f |", c.runs[2].time_s / c.runs[0].time_s)
               : std::string(" - |");
    const double ours = mean_time_s(c.runs), base = mean_time_s(c.baseline_runs);
    row += base > 0.0 ? format(" %.1f | %.1f | %.2fx |", base, ours, ours / base)
                      : " - | " + format("%.1f", ours) + " | - |";
    row += floor_time_s(c) > 0.0 ? format(" %.1f |", floor_time_s(c)) : std::string(" - |");
    out += row + "\n";
  }
  const SuiteTotals totals = suite_totals(reports);
  if (totals.courses > 0 && totals.base > 0.0)
    out += format(
        "\nOver the suite the learning controller's mean time is %.2fx the baseline's "
        "(%d courses; LAGR's goal 0.5x, ours at most 0.7x). The baseline ran once per course: "
        "it remembers nothing and the seed is fixed, so its runs repeat exactly.\n",
        totals.ratio(), totals.courses);
  if (totals.courses > 0 && totals.floor_ratio() > 0.0)
    out += format(
        "\nThe floor (each course's shortest clear path at top speed, GPS error aside the fastest "
        "a "
        "run can be) is "
        "%.2fx the baseline's mean: had every run of ours been at the floor, that would be the "
        "speed-up.\n",
        totals.floor_ratio());
  return out;
}

std::string summary_json(const std::vector<CourseReport>& reports) {
  std::string out = "{\"courses\": [";
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const CourseReport& c = reports[i];
    const double ours = mean_time_s(c.runs), base = mean_time_s(c.baseline_runs);
    out += format(
        "%s\n  {\"course\": %s, \"mean_time_s\": %.2f, \"baseline_mean_time_s\": %.2f, "
        "\"floor_time_s\": %.2f}",
        i == 0 ? "" : ",", json_string(c.course).c_str(), ours, base, floor_time_s(c));
  }
  const SuiteTotals totals = suite_totals(reports);
  out += format("\n], \"ratio_to_baseline\": %.3f, \"floor_ratio_to_baseline\": %.3f}\n",
                totals.ratio(), totals.floor_ratio());
  return out;
}

namespace {

// One course over every seed: mean times per seed, and how often run 1 reached the goal.
struct CourseOverSeeds {
  double ours_sum = 0.0, ours_min = 0.0, ours_max = 0.0;
  int seeds = 0;
  double base_sum = 0.0;
  int base_seeds = 0;  // seeds in which the baseline ran
  int first_run_reached = 0;
  double ours_mean() const { return seeds > 0 ? ours_sum / seeds : 0.0; }
  double base_mean() const { return base_seeds > 0 ? base_sum / base_seeds : 0.0; }
};

CourseOverSeeds course_over_seeds(const std::vector<SeedReports>& seeds, std::size_t course) {
  CourseOverSeeds o;
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    const CourseReport& c = seeds[s].courses[course];
    const double ours = mean_time_s(c.runs), base = mean_time_s(c.baseline_runs);
    o.ours_sum += ours;
    o.ours_min = s == 0 ? ours : std::min(o.ours_min, ours);
    o.ours_max = s == 0 ? ours : std::max(o.ours_max, ours);
    ++o.seeds;
    if (base > 0.0) {
      o.base_sum += base;
      ++o.base_seeds;
    }
    o.first_run_reached += !c.runs.empty() && c.runs[0].success ? 1 : 0;
  }
  return o;
}

// Over every seed and course the baseline ran: the sum of ours over the sum of the baseline's.
SuiteTotals totals_over_seeds(const std::vector<SeedReports>& seeds) {
  SuiteTotals all;
  for (const SeedReports& s : seeds) {
    const SuiteTotals t = suite_totals(s.courses);
    all.ours += t.ours;
    all.base += t.base;
    all.floor += t.floor;
    all.floor_base += t.floor_base;
    all.courses += t.courses;
  }
  return all;
}

// One of SuiteTotals' ratios seed by seed: "SEED: R.RRx" each for seeds.md, or a JSON list.
using SuiteRatio = double (SuiteTotals::*)() const;

std::string ratios_by_seed_markdown(const std::vector<SeedReports>& seeds, SuiteRatio ratio) {
  std::string out;
  for (const SeedReports& s : seeds)
    out += format(" %u: %.2fx", s.seed, (suite_totals(s.courses).*ratio)());
  return out;
}

std::string ratios_by_seed_json(const std::vector<SeedReports>& seeds, SuiteRatio ratio) {
  std::string out = "[";
  for (std::size_t s = 0; s < seeds.size(); ++s)
    out += format("%s%.3f", s == 0 ? "" : ", ", (suite_totals(seeds[s].courses).*ratio)());
  return out + "]";
}

}  // namespace

std::string seeds_markdown(const std::vector<SeedReports>& seeds) {
  if (seeds.empty())
    return "# Seeds\n\nNo seed ran.\n";
  std::string out = format(
      "# Over %zu seeds\n\nThe same runs with the sensors' noise seeded %u to %u. One different "
      "frame changes the whole track, so one seed's times say little about a change; compare "
      "these.\n\n| course | run 1 reached the goal | ours mean (s) | per seed (s) | "
      "baseline mean (s) | ours / baseline |\n|---|---|---|---|---|---|\n",
      seeds.size(), seeds.front().seed, seeds.back().seed);
  for (std::size_t c = 0; c < seeds.front().courses.size(); ++c) {
    const CourseOverSeeds o = course_over_seeds(seeds, c);
    std::string row =
        format("| %s | %d of %zu | %.1f | %.1f .. %.1f |", seeds.front().courses[c].course.c_str(),
               o.first_run_reached, seeds.size(), o.ours_mean(), o.ours_min, o.ours_max);
    row += o.base_seeds > 0
               ? format(" %.1f | %.2fx |", o.base_mean(), o.ours_mean() / o.base_mean())
               : std::string(" - | - |");
    out += row + "\n";
  }
  const SuiteTotals all = totals_over_seeds(seeds);
  if (all.base > 0.0) {
    out += format(
        "\nOver the suite and every seed the learning controller's mean time is %.2fx "
        "the baseline's; seed by seed:",
        all.ratio());
    out += ratios_by_seed_markdown(seeds, &SuiteTotals::ratio);
    out += format(
        ".\nThe floor (every run at its course's shortest clear path at top speed) would be "
        "%.2fx; seed by seed:",
        all.floor_ratio());
    out += ratios_by_seed_markdown(seeds, &SuiteTotals::floor_ratio) + ".\n";
  }
  return out;
}

std::string seeds_json(const std::vector<SeedReports>& seeds) {
  std::string out = "{\"seeds\": [";
  for (std::size_t s = 0; s < seeds.size(); ++s)
    out += format("%s%u", s == 0 ? "" : ", ", seeds[s].seed);
  out += "], \"courses\": [";
  const std::size_t courses = seeds.empty() ? 0 : seeds.front().courses.size();
  for (std::size_t c = 0; c < courses; ++c) {
    const CourseOverSeeds o = course_over_seeds(seeds, c);
    out += format(
        "%s\n  {\"course\": %s, \"mean_time_s\": %.2f, \"min_seed_mean_s\": %.2f, "
        "\"max_seed_mean_s\": %.2f, \"baseline_mean_time_s\": %.2f, \"run1_reached\": %d}",
        c == 0 ? "" : ",", json_string(seeds.front().courses[c].course).c_str(), o.ours_mean(),
        o.ours_min, o.ours_max, o.base_mean(), o.first_run_reached);
  }
  out += "\n], \"ratio_to_baseline\": " + ratios_by_seed_json(seeds, &SuiteTotals::ratio) +
         ", \"floor_ratio_to_baseline\": " + ratios_by_seed_json(seeds, &SuiteTotals::floor_ratio);
  const SuiteTotals all = totals_over_seeds(seeds);
  out += format(", \"ratio_over_seeds\": %.3f, \"floor_ratio_over_seeds\": %.3f}\n", all.ratio(),
                all.floor_ratio());
  return out;
}

bool write_text_file(const std::string& path, const std::string& text, std::string& error) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    error = path + ": cannot create (" + std::strerror(errno) + ")";
    return false;
  }
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace traverse::runner
