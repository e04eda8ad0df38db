// The main job's reports (issue: closed loop): per course `report.json` (the figures a script
// compares) and `report.md` (the same for a reader, with the pictures of every run), and for a
// suite one `summary.md`/`summary.json` with the speed-up against the baseline, course by course.
// Start-up/shut-down code: allocates freely.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/runner/closed_loop.hpp"

namespace traverse::runner {

struct CourseReport {
  std::string course;
  std::string description;
  std::uint32_t seed = 0;
  bool baseline = false;
  std::vector<RunResult> runs;
  std::vector<RunResult> baseline_runs;  // with --suite or --compare: the baseline's runs
};

// report.json: {"course", "seed", "runs": [...]} as the issue gives it, plus "baseline_runs"
// when there are any. Deterministic: no wall-clock figures.
std::string report_json(const CourseReport& report);
std::string report_markdown(const CourseReport& report);
std::string summary_markdown(const std::vector<CourseReport>& reports);
std::string summary_json(const std::vector<CourseReport>& reports);

// One seed's reports; every seed has the same courses in the same order.
struct SeedReports {
  std::uint32_t seed = 0;
  std::vector<CourseReport> courses;
};

// seeds.md / seeds.json for `traverse run --seeds N`: per course the mean time over seeds (with
// the per-seed spread), how often run 1 reached the goal, the baseline's, and the suite ratio per
// seed and over all of them. The closed loop is chaotic (one different frame changes the whole
// track), so one seed's figures are no measure of a change; these are.
std::string seeds_markdown(const std::vector<SeedReports>& seeds);
std::string seeds_json(const std::vector<SeedReports>& seeds);

// A run's time as scored: a run that did not reach the goal counts as the course's time limit (or
// its time, if longer), so stopping early never looks fast.
double scored_time_s(const RunResult& run);
// Mean scored time.
double mean_time_s(const std::vector<RunResult>& runs);
// Bytes as mebibytes with one decimal, for the reports and the progress lines: "12.3".
std::string mebibytes(std::uint64_t bytes);

bool write_text_file(const std::string& path, const std::string& text, std::string& error);

}  // namespace traverse::runner
