#include "sim/runner/run_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/course/course.hpp"
#include "sim/course/course_generator.hpp"
#include "sim/rig/sim_rig.hpp"
#include "sim/runner/closed_loop.hpp"
#include "sim/runner/run_report.hpp"

namespace traverse::runner {
namespace {

namespace fs = std::filesystem;

// The LAGR-like suite (docs/courses.md); `smoke` is the short CI course, not part of it.
constexpr const char* kSuite[] = {"open_field", "trap",  "lime_path", "tall_grass",
                                  "fence_gap",  "ditch", "no_stereo"};

// The report folder is named by the course's `name` key: a file given by path must not write
// outside OUT (`..`, an absolute path) or into a folder named like the path.
bool valid_folder_name(const std::string& name) {
  if (name.empty() || name == "-")
    return false;
  for (const char ch : name)
    if (!((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_' || ch == '-'))
      return false;
  return true;
}

bool wipe(const std::string& dir, std::string& error) {
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (!ec)
    fs::create_directories(dir, ec);
  if (ec) {
    error = dir + ": " + ec.message();
    return false;
  }
  return true;
}

// `runs` runs of one controller (learning or baseline) on one course.
// `course` names the course in the output; `course_file` is what the rig loads.
bool run_series(const RunCommandOptions& options, const std::string& course,
                const std::string& course_file, bool baseline, int runs,
                const std::string& course_dir, int width, int height,
                std::vector<RunResult>& results, std::ostream& out, std::string& error) {
  const std::string state_dir = course_dir + (baseline ? "/baseline_state" : "/state");
  if ((options.fresh || baseline) && !wipe(state_dir, error))
    return false;
  for (int run = 1; run <= runs; ++run) {
    // The baseline remembers nothing between runs.
    if (baseline && run > 1 && !wipe(state_dir, error))
      return false;
    ClosedLoopOptions loop;
    loop.config_dir = options.config;
    loop.course = course_file;
    loop.picture_dir = course_dir;
    if (baseline) {
      loop.picture_dir = course_dir + "/baseline";
      std::error_code ec;
      fs::create_directories(loop.picture_dir, ec);
    }
    loop.run_number = run;
    loop.image_width = width;
    loop.image_height = height;
    loop.seed = options.seed;
    loop.learning.stereo = !options.no_stereo;
    loop.learning.colour = !baseline;
    loop.learning.terrain = !baseline;
    loop.learning.state_dir = state_dir;
    if (!options.record.empty()) {
      const std::string& path = options.record;
      const bool mcap = path.size() > 5 && path.compare(path.size() - 5, 5, ".mcap") == 0;
      const std::string stem = mcap ? path.substr(0, path.size() - 5) : path;
      loop.record.path =
          runs == 1 && !baseline && !options.suite
              ? path
              : stem + (baseline ? "_baseline" : "") + "_run" + std::to_string(run) + ".mcap";
      const std::string& c = options.record_compression;
      loop.record.compression = c == "lz4"    ? record::Compression::kLz4
                                : c == "none" ? record::Compression::kNone
                                              : record::Compression::kZstd;
      loop.record.pair_period_s = options.record_pair_period_s;
    }
    loop.progress = options.quiet ? nullptr : stdout;
    loop.stop = options.stop;
    RunResult result;
    if (!run_closed_loop(loop, result, error))
      return false;
    out << course << (baseline ? " baseline" : "") << " run " << run << ": "
        << (result.success ? "reached the goal" : "did NOT reach the goal") << " ("
        << result.end_reason << ") in " << result.time_s << " s (the course's floor "
        << std::round(result.floor_time_s * 10.0) / 10.0 << " s), " << result.distance_m << " m, "
        << result.bumper_hits << " bumps, " << result.deadline_misses << " deadline misses, "
        << result.allocations_after_start << " allocations after start, controller start-up "
        << "memory " << mebibytes(result.controller_memory_bytes) << " MiB; wall "
        << static_cast<int>(result.wall_s) << " s";
    if (!result.warnings.empty())
      out << "; " << result.warnings.size()
          << " warning(s): learning refused or not saved (above, and in report.json)";
    out << "\n";
    for (const std::string& file : result.record_files)
      out << "  recorded " << file << " (counts: " << result.record_counts_file << ")\n";
    out.flush();
    result.trace.clear();
    result.trace.shrink_to_fit();
    results.push_back(std::move(result));
    if (results.back().interrupted)
      break;
  }
  return true;
}

}  // namespace

bool interrupted(const std::vector<RunResult>& runs) {
  return !runs.empty() && runs.back().interrupted;
}

bool parse_image_size(const std::string& text, int& width, int& height) {
  return std::sscanf(text.c_str(), "%dx%d", &width, &height) == 2 && width >= 64 && height >= 48 &&
         width <= 2048 && height <= 2048;
}

bool run_course_report(const RunCommandOptions& options, const std::string& course_file,
                       const std::string& course_dir, int width, int height, bool with_baseline,
                       CourseReport& report, std::ostream& out, std::string& error) {
  report.seed = options.seed;
  report.baseline = options.baseline && !with_baseline;
  // Beside the learning runs the baseline runs once: it remembers nothing and the seed is fixed,
  // so its runs repeat exactly (same time, same track) and more would only cost time.
  if (!run_series(options, report.course, course_file, report.baseline, options.runs, course_dir,
                  width, height, report.runs, out, error) ||
      (with_baseline && !interrupted(report.runs) &&
       !run_series(options, report.course, course_file, true, 1, course_dir, width, height,
                   report.baseline_runs, out, error)))
    return false;
  if (!write_text_file(course_dir + "/report.json", report_json(report), error) ||
      !write_text_file(course_dir + "/report.md", report_markdown(report), error))
    return false;
  out << "report: " << course_dir << "/report.md (and report.json, run pictures)\n";
  return true;
}

namespace {

bool all_succeeded(const std::vector<RunResult>& runs) {
  for (const RunResult& r : runs)
    if (!r.success)
      return false;
  return true;
}

// Every course for one seed (options.seed) into options.out: the command's exit status.
int run_courses(const RunCommandOptions& options, const std::vector<std::string>& courses,
                int width, int height, std::vector<CourseReport>& reports, std::ostream& out,
                std::ostream& err) {
  bool ok = true;
  bool stopped = false;  // Ctrl-C: the last run was cut short
  std::string error;
  for (const std::string& course : courses) {
    sim::Course description;
    rcs::ConfigError config_error;
    const std::string course_path = sim::resolve_course_path(options.config, course);
    if (!sim::load_course(course_path, description, config_error)) {
      err << "error: " << config_error.to_string() << "\n";
      return 1;
    }
    if (!valid_folder_name(description.name)) {
      err << "error: " << course_path << ": course name '" << description.name
          << "' cannot name its report folder: use lower-case letters, digits, '_' and '-'\n";
      return 1;
    }
    const std::string course_dir = options.out + "/" + description.name;
    std::error_code ec;
    fs::create_directories(course_dir, ec);
    if (ec) {
      err << "error: " << course_dir << ": " << ec.message() << "\n";
      return 1;
    }
    std::string course_file = course;
    if (options.world_seed_set) {
      // The course as run, with the other world: the rig reads it like any course file.
      description.world.seed = options.world_seed;
      course_file = course_dir + "/course.toml";
      if (!write_text_file(course_file, sim::course_toml(description), error)) {
        err << "error: " << error << "\n";
        return 1;
      }
      out << description.name << ": world seed " << options.world_seed << ", the course as run in "
          << course_file << "\n";
    }
    CourseReport report;
    report.course = description.name;
    report.description = description.description;
    if (!run_course_report(options, course_file, course_dir, width, height, options.suite, report,
                           out, error)) {
      err << "error: " << error << "\n";
      return 1;
    }
    ok = ok && all_succeeded(report.runs);
    stopped = interrupted(report.runs) || interrupted(report.baseline_runs);
    reports.push_back(std::move(report));
    if (stopped) {
      out << "interrupted: the last run was cut short and saved nothing; the runs before it are "
             "reported\n";
      break;
    }
  }
  if (options.suite) {
    if (!write_text_file(options.out + "/summary.md", summary_markdown(reports), error) ||
        !write_text_file(options.out + "/summary.json", summary_json(reports), error)) {
      err << "error: " << error << "\n";
      return 1;
    }
    out << summary_markdown(reports) << "summary: " << options.out << "/summary.md\n";
  }
  if (stopped)
    return 130;
  return ok ? 0 : 3;
}

}  // namespace

int run_run_command(const RunCommandOptions& options, std::ostream& out, std::ostream& err) {
  int width = 0, height = 0;
  if (!parse_image_size(options.size, width, height)) {
    err << "error: --size " << options.size << ": expected WxH, 64x48 to 2048x2048\n";
    return 1;
  }
  if (options.runs < 1 || options.runs > 20) {
    err << "error: --runs " << options.runs << ": 1 to 20\n";
    return 1;
  }
  if (options.seeds < 1 || options.seeds > 20) {
    err << "error: --seeds " << options.seeds << ": 1 to 20\n";
    return 1;
  }
  std::vector<std::string> courses;
  if (options.suite)
    courses.assign(std::begin(kSuite), std::end(kSuite));
  else
    courses.push_back(options.course);
  std::vector<CourseReport> reports;
  if (options.seeds == 1)
    return run_courses(options, courses, width, height, reports, out, err);

  // One folder a seed, then what they say together.
  std::vector<SeedReports> seeds;
  int status = 0;
  for (int s = 0; s < options.seeds; ++s) {
    RunCommandOptions one = options;
    one.seed = options.seed + static_cast<std::uint32_t>(s);
    one.out = options.out + "/seed-" + std::to_string(one.seed);
    SeedReports seed;
    seed.seed = one.seed;
    const int result = run_courses(one, courses, width, height, seed.courses, out, err);
    if (result == 1 || result == 130)
      return result;  // an error, or stopped: the seed's own reports are written
    status = std::max(status, result);
    seeds.push_back(std::move(seed));
  }
  std::string error;
  if (!write_text_file(options.out + "/seeds.md", seeds_markdown(seeds), error) ||
      !write_text_file(options.out + "/seeds.json", seeds_json(seeds), error)) {
    err << "error: " << error << "\n";
    return 1;
  }
  out << seeds_markdown(seeds) << "seeds: " << options.out << "/seeds.md\n";
  return status;
}

}  // namespace traverse::runner
