// The main job's reports (issue: closed loop): per course `report.json` (the figures a script
// compares) and `report.md` (the same for a reader, with the pictures of every run), and for a
// suite one `summary.md`/`summary.json` with the speed-up against the baseline, course by course.
// Start-up/shut-down code: allocates freely.
#pragma once

#include <string>
#include <vector>

#include "firmware_like/boards/closed_loop.hpp"

namespace traverse::boards {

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

// Mean mission time; a run that failed counts as the course's time limit (or its time, if longer).
double mean_time_s(const std::vector<RunResult>& runs);

bool write_text_file(const std::string& path, const std::string& text, std::string& error);

}  // namespace traverse::boards
