#include "sim/runner/eval_command.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "sim/course/course_generator.hpp"
#include "sim/runner/course_generate.hpp"
#include "sim/runner/eval_stats.hpp"
#include "sim/runner/run_command.hpp"
#include "sim/runner/run_report.hpp"
#include "sim/vehicle/vehicle_params.hpp"

namespace traverse::runner {
namespace {

namespace fs = std::filesystem;

std::string format(const char* fmt, double a) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, fmt, a);
  return buffer;
}

// A run's time as a cell: "123.4", and " F" when it did not reach the goal.
std::string time_cell(const EvalRun& run) {
  return format("%.1f", run.time_s) + (run.success ? "" : " F");
}

EvalRun eval_run_of(const RunResult& r) {
  return EvalRun{scored_time_s(r), r.success, r.bumper_hits};
}

// The ratios a course gives; none when a run is missing (an interrupted course).
struct CourseRatios {
  bool complete = false;
  double run1_base = 0.0, run3_base = 0.0, run3_run1 = 0.0, run3_floor = 0.0;
};

CourseRatios ratios_of(const EvalCourse& c) {
  CourseRatios r;
  if (c.learning.size() < static_cast<std::size_t>(kEvalLearningRuns) || c.baseline.time_s <= 0.0 ||
      c.floor_time_s <= 0.0)
    return r;
  const double run1 = c.learning.front().time_s, run3 = c.learning.back().time_s;
  r.complete = true;
  r.run1_base = run1 / c.baseline.time_s;
  r.run3_base = run3 / c.baseline.time_s;
  r.run3_run1 = run3 / run1;
  r.run3_floor = run3 / c.floor_time_s;
  return r;
}

struct FamilyFigures {
  MeanInterval run1_base, run3_base, run3_run1, run3_floor;
  std::size_t courses = 0;
  std::size_t run1_failed = 0, run3_failed = 0, baseline_failed = 0;
};

FamilyFigures family_figures(const std::vector<EvalCourse>& courses) {
  std::vector<double> r1b, r3b, r31, r3f;
  FamilyFigures f;
  for (const EvalCourse& c : courses) {
    const CourseRatios r = ratios_of(c);
    if (!r.complete)
      continue;
    ++f.courses;
    r1b.push_back(r.run1_base);
    r3b.push_back(r.run3_base);
    r31.push_back(r.run3_run1);
    r3f.push_back(r.run3_floor);
    f.run1_failed += c.learning.front().success ? 0 : 1;
    f.run3_failed += c.learning.back().success ? 0 : 1;
    f.baseline_failed += c.baseline.success ? 0 : 1;
  }
  f.run1_base = mean_interval(r1b);
  f.run3_base = mean_interval(r3b);
  f.run3_run1 = mean_interval(r31);
  f.run3_floor = mean_interval(r3f);
  return f;
}

std::string percent(std::size_t part, std::size_t whole) {
  return whole == 0
             ? std::string("-")
             : format("%.1f %%", 100.0 * static_cast<double>(part) / static_cast<double>(whole));
}

std::string interval_json(const MeanInterval& m) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "{\"mean\": %.4f, \"low95\": %.4f, \"high95\": %.4f}",
                m.mean, m.low, m.high);
  return buffer;
}

std::string json_quoted(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    if (ch == '"' || ch == '\\')
      out += '\\';
    if (static_cast<unsigned char>(ch) >= 0x20)
      out += ch;
  }
  return out + "\"";
}

// Where a worker leaves what it found (`kind` "eval") or why it failed ("failed"), by family and
// seed, so the parent knows where to look: DIR/results/<family>-<seed>.<kind>.txt.
std::string result_path(const EvalCommandOptions& options, sim::CourseFamily family,
                        std::uint64_t seed, const char* kind) {
  return options.out + "/results/" + std::string(sim::course_family_name(family)) + "-" +
         std::to_string(seed) + "." + kind + ".txt";
}

// One course in a worker process: generate, drive, write DIR/<name>/eval.txt. The exit status.
int eval_one_course(const EvalCommandOptions& options, sim::CourseFamily family, std::uint64_t seed,
                    int width, int height) {
  std::string error;
  sim::VehicleParams vehicle;
  rcs::ConfigError config_error;
  const std::string failed_file = result_path(options, family, seed, "failed");
  auto fail = [&](const std::string& why) {
    std::string ignored;
    write_text_file(failed_file, why + "\n", ignored);
    return 1;
  };
  if (!sim::load_vehicle_limits(options.config + "/comms.toml", vehicle, config_error))
    return fail(config_error.to_string());
  CheckedCourse checked;
  if (!generate_course_with_floor(family, seed, vehicle, checked, error))
    return fail(error);
  const sim::Course& course = checked.generated.course;
  const std::string course_dir = options.out + "/" + course.name;
  const std::string course_file = options.out + "/courses/" + course.name + ".toml";
  std::error_code ec;
  fs::create_directories(course_dir, ec);
  if (ec || !write_text_file(course_file, checked.generated.text, error))
    return fail(ec ? course_dir + ": " + ec.message() : error);
  std::ofstream log(course_dir + "/log.txt");
  RunCommandOptions run;
  run.runs = kEvalLearningRuns;
  run.fresh = true;
  run.config = options.config;
  run.size = options.size;
  run.quiet = true;
  run.stop = options.stop;
  CourseReport report;
  report.course = course.name;
  report.description = course.description;
  if (!run_course_report(run, course_file, course_dir, width, height, true, report, log, error))
    return fail(error);
  EvalCourse result;
  result.name = course.name;
  result.drawn = std::string(sim::course_family_name(checked.generated.drawn));
  result.seed = seed;
  result.floor_time_s = checked.floor.time_s;
  result.time_limit_s = course.time_limit_s;
  for (const RunResult& r : report.runs)
    result.learning.push_back(eval_run_of(r));
  if (!report.baseline_runs.empty())
    result.baseline = eval_run_of(report.baseline_runs.front());
  if (interrupted(report.runs) || interrupted(report.baseline_runs))
    return 130;
  if (!write_text_file(result_path(options, family, seed, "eval"), eval_course_text(result), error))
    return fail(error);
  return 0;
}

}  // namespace

std::string eval_course_text(const EvalCourse& c) {
  std::ostringstream s;
  s.precision(17);
  s << "course " << c.name << "\ndrawn " << c.drawn << "\nseed " << c.seed << "\nfloor_time_s "
    << c.floor_time_s << "\ntime_limit_s " << c.time_limit_s << "\n";
  for (const EvalRun& r : c.learning)
    s << "run " << r.time_s << " " << (r.success ? 1 : 0) << " " << r.bumps << "\n";
  s << "baseline " << c.baseline.time_s << " " << (c.baseline.success ? 1 : 0) << " "
    << c.baseline.bumps << "\n";
  return s.str();
}

bool parse_eval_course(const std::string& text, const std::string& source, EvalCourse& out,
                       std::string& error) {
  EvalCourse c;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool have_baseline = false;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream fields(line);
    std::string key;
    fields >> key;
    bool ok = true;
    if (key == "course")
      ok = static_cast<bool>(fields >> c.name);
    else if (key == "drawn")
      ok = static_cast<bool>(fields >> c.drawn);
    else if (key == "seed")
      ok = static_cast<bool>(fields >> c.seed);
    else if (key == "floor_time_s")
      ok = static_cast<bool>(fields >> c.floor_time_s);
    else if (key == "time_limit_s")
      ok = static_cast<bool>(fields >> c.time_limit_s);
    else if (key == "run" || key == "baseline") {
      EvalRun r;
      int success = 0;
      ok = static_cast<bool>(fields >> r.time_s >> success >> r.bumps) && std::isfinite(r.time_s);
      r.success = success != 0;
      if (key == "run")
        c.learning.push_back(r);
      else {
        c.baseline = r;
        have_baseline = true;
      }
    } else if (!key.empty()) {
      ok = false;
    }
    if (!ok) {
      error = source + ":" + std::to_string(line_no) + ": cannot read \"" + line + "\"";
      return false;
    }
  }
  if (c.name.empty() || !have_baseline || c.learning.empty()) {
    error = source + ": incomplete (course, runs and baseline are required)";
    return false;
  }
  out = std::move(c);
  return true;
}

std::string eval_summary_markdown(const EvalCommandOptions& options,
                                  const std::vector<EvalCourse>& courses) {
  std::ostringstream s;
  const std::uint64_t last = options.from + static_cast<std::uint64_t>(options.count) - 1;
  s << "# traverse eval: family " << options.family << ", seeds " << options.from << ".." << last
    << ", " << options.size << "\n\n"
    << "Learning: " << kEvalLearningRuns
    << " runs from nothing, each from what the run before saved; baseline: one run, no learning. "
       "Times in seconds as scored: a run that did not reach the goal (F) counts at the course's "
       "time limit. docs/learning-eval.md says how to read this.\n\n";
  const FamilyFigures f = family_figures(courses);
  auto row = [&](const char* name, const MeanInterval& m) {
    char buffer[200];
    std::snprintf(buffer, sizeof buffer, "| %s | %.3f | %.3f .. %.3f |\n", name, m.mean, m.low,
                  m.high);
    s << buffer;
  };
  s << "## The family (" << f.courses
    << " courses)\n\n| ratio | mean | 95% interval |\n|---|---|---|\n";
  row("run 1 / baseline", f.run1_base);
  row("run 3 / baseline", f.run3_base);
  row("run 3 / run 1", f.run3_run1);
  row("run 3 / floor", f.run3_floor);
  s << "\nFailure rate: run 1 " << percent(f.run1_failed, f.courses) << ", run 3 "
    << percent(f.run3_failed, f.courses) << ", baseline " << percent(f.baseline_failed, f.courses)
    << ".\n\n## The courses\n\n"
    << "| course | drawn | floor | run 1 | run 2 | run 3 | baseline | run1/base | run3/base | "
       "run3/run1 | run3/floor |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const EvalCourse& c : courses) {
    const CourseRatios r = ratios_of(c);
    s << "| " << c.name << " | " << c.drawn << " | " << format("%.1f", c.floor_time_s) << " |";
    for (int i = 0; i < kEvalLearningRuns; ++i)
      s << " "
        << (static_cast<std::size_t>(i) < c.learning.size() ? time_cell(c.learning[i])
                                                            : std::string("-"))
        << " |";
    s << " " << time_cell(c.baseline) << " |";
    if (r.complete)
      s << format(" %.2f |", r.run1_base) << format(" %.2f |", r.run3_base)
        << format(" %.2f |", r.run3_run1) << format(" %.2f |", r.run3_floor) << "\n";
    else
      s << " - | - | - | - |\n";
  }
  return s.str();
}

std::string eval_summary_json(const EvalCommandOptions& options,
                              const std::vector<EvalCourse>& courses) {
  const FamilyFigures f = family_figures(courses);
  std::ostringstream s;
  s << "{\"family\": " << json_quoted(options.family) << ", \"from\": " << options.from
    << ", \"count\": " << options.count << ", \"size\": " << json_quoted(options.size)
    << ", \"courses_complete\": " << f.courses
    << ",\n \"run1_over_baseline\": " << interval_json(f.run1_base)
    << ",\n \"run3_over_baseline\": " << interval_json(f.run3_base)
    << ",\n \"run3_over_run1\": " << interval_json(f.run3_run1)
    << ",\n \"run3_over_floor\": " << interval_json(f.run3_floor)
    << ",\n \"failed\": {\"run1\": " << f.run1_failed << ", \"run3\": " << f.run3_failed
    << ", \"baseline\": " << f.baseline_failed << "},\n \"courses\": [";
  for (std::size_t i = 0; i < courses.size(); ++i) {
    const EvalCourse& c = courses[i];
    s << (i == 0 ? "\n  " : ",\n  ") << "{\"course\": " << json_quoted(c.name)
      << ", \"drawn\": " << json_quoted(c.drawn) << ", \"seed\": " << c.seed
      << ", \"floor_time_s\": " << format("%.2f", c.floor_time_s)
      << ", \"time_limit_s\": " << format("%.1f", c.time_limit_s) << ", \"runs\": [";
    for (std::size_t k = 0; k < c.learning.size(); ++k)
      s << (k == 0 ? "" : ", ") << "{\"time_s\": " << format("%.2f", c.learning[k].time_s)
        << ", \"success\": " << (c.learning[k].success ? "true" : "false")
        << ", \"bumps\": " << c.learning[k].bumps << "}";
    s << "], \"baseline\": {\"time_s\": " << format("%.2f", c.baseline.time_s)
      << ", \"success\": " << (c.baseline.success ? "true" : "false")
      << ", \"bumps\": " << c.baseline.bumps << "}}";
  }
  s << "\n]}\n";
  return s.str();
}

int run_eval_command(const EvalCommandOptions& options, std::ostream& out, std::ostream& err) {
  sim::CourseFamily family{};
  if (!family_option(options.family, family, err))
    return 1;
  int width = 0, height = 0;
  if (!parse_image_size(options.size, width, height)) {
    err << "error: --size " << options.size << ": expected WxH, 64x48 to 2048x2048\n";
    return 1;
  }
  if (options.count < 1 || options.count > 1000) {
    err << "error: --count " << options.count << ": 1 to 1000\n";
    return 1;
  }
  if (options.jobs < 1 || options.jobs > 16) {
    err << "error: --jobs " << options.jobs << ": 1 to 16\n";
    return 1;
  }
  std::error_code ec;
  fs::create_directories(options.out + "/courses", ec);
  if (!ec)
    fs::create_directories(options.out + "/results", ec);
  if (ec) {
    err << "error: " << options.out << ": " << ec.message() << "\n";
    return 1;
  }
  out.flush();
  std::fflush(stdout);

  // Seeds to run, the workers running, and what came back.
  std::map<pid_t, std::uint64_t> running;
  std::vector<std::uint64_t> finished_seeds;
  std::uint64_t next = options.from;
  const std::uint64_t end = options.from + static_cast<std::uint64_t>(options.count);
  int status = 0;
  bool stopped = false;
  auto stop_requested = [&] { return options.stop != nullptr && options.stop->load(); };
  while (next < end || !running.empty()) {
    while (next < end && static_cast<int>(running.size()) < options.jobs && !stop_requested()) {
      const pid_t pid = ::fork();
      if (pid < 0) {
        err << "error: fork: " << std::strerror(errno) << "\n";
        status = 1;
        next = end;
        break;
      }
      if (pid == 0)
        ::_exit(eval_one_course(options, family, next, width, height));
      running[pid] = next++;
    }
    if (stop_requested())
      next = end;
    if (running.empty())
      break;
    int wstatus = 0;
    const pid_t done = ::waitpid(-1, &wstatus, 0);
    if (done < 0) {
      if (errno == EINTR)
        continue;
      break;
    }
    const auto it = running.find(done);
    if (it == running.end())
      continue;
    const std::uint64_t seed = it->second;
    running.erase(it);
    const int code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
    const std::string family_name(sim::course_family_name(family));
    if (code == 130) {
      stopped = true;
      continue;
    }
    if (code != 0) {
      std::string why;
      std::ifstream failed(result_path(options, family, seed, "failed"));
      std::getline(failed, why);
      err << "error: " << family_name << " seed " << seed << ": "
          << (why.empty() ? "the worker ended with status " + std::to_string(code) : why) << "\n";
      status = 1;
      continue;
    }
    finished_seeds.push_back(seed);
    if (!options.quiet)
      out << "eval: " << family_name << " seed " << seed << " done (" << finished_seeds.size()
          << " of " << options.count << ")\n"
          << std::flush;
  }
  if (stop_requested())
    stopped = true;

  // What every finished worker found, in seed order.
  std::sort(finished_seeds.begin(), finished_seeds.end());
  std::vector<EvalCourse> courses;
  for (const std::uint64_t seed : finished_seeds) {
    const std::string path = result_path(options, family, seed, "eval");
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    EvalCourse c;
    std::string error;
    if (!parse_eval_course(text.str(), path, c, error)) {
      err << "error: " << error << "\n";
      status = 1;
      continue;
    }
    courses.push_back(std::move(c));
  }
  std::string error;
  const std::string summary = eval_summary_markdown(options, courses);
  if (!write_text_file(options.out + "/summary.md", summary, error) ||
      !write_text_file(options.out + "/summary.json", eval_summary_json(options, courses), error)) {
    err << "error: " << error << "\n";
    return 1;
  }
  out << summary << "summary: " << options.out << "/summary.md\n";
  if (stopped)
    return 130;
  return status;
}

}  // namespace traverse::runner
