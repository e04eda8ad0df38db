// `traverse eval` (issue 30 item 2; docs/learning-eval.md): the evaluation that is hard to tune
// to. For each seed of a range it generates a course of one family (`traverse course generate`),
// drives it with the learning controller (3 runs from nothing) and the baseline (1 run), and
// writes DIR/summary.md and summary.json: per course the runs against the floor and the
// baseline, and for the family the means with 95% intervals of run1/baseline, run3/baseline,
// run3/run1 and run3/floor and the failure rates (a failed run counts at the time limit).
// Courses run in parallel worker processes (--jobs), each a fork of this one: the lockstep runs
// count allocations per process, so two in one process would count each other's. Host code.
#pragma once

#include <atomic>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace traverse::runner {

struct EvalCommandOptions {
  std::string family;
  std::uint64_t from = 0;
  int count = 1;
  int jobs = 2;
  std::string out = "eval";
  std::string config = "config";
  std::string size = "256x192";
  bool quiet = false;  // no line per finished course
  const std::atomic<bool>* stop = nullptr;
};

// Learning runs per course, as the paper's tests ran a course three times.
inline constexpr int kEvalLearningRuns = 3;

// What one course gave: times as scored (a failed run at the course's time limit).
struct EvalRun {
  double time_s = 0.0;
  bool success = false;
  std::uint32_t bumps = 0;
};

struct EvalCourse {
  std::string name;   // the generated course's name, also its folder under DIR
  std::string drawn;  // the family whose features it has (mixed: the one drawn)
  std::uint64_t seed = 0;
  double floor_time_s = 0.0;
  double time_limit_s = 0.0;
  std::vector<EvalRun> learning;  // runs 1..3
  EvalRun baseline;
};

// DIR/results/<family>-<seed>.eval.txt, one "key value" line each, so the parent reads what a
// worker found.
std::string eval_course_text(const EvalCourse& course);
bool parse_eval_course(const std::string& text, const std::string& source, EvalCourse& out,
                       std::string& error);

std::string eval_summary_markdown(const EvalCommandOptions& options,
                                  const std::vector<EvalCourse>& courses);
std::string eval_summary_json(const EvalCommandOptions& options,
                              const std::vector<EvalCourse>& courses);

// 0 when every course ran (whatever the runs did), 1 on a start-up error or a worker that
// failed, 130 when stopped (the courses finished so far are summarised).
int run_eval_command(const EvalCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace traverse::runner
