// A Google Benchmark reporter that keeps the fastest repetition of each benchmark by name, so that
// a benchmark program can print side-by-side ratios against a peer measured in the same run
// (DESIGN.md section 10: the build machines are shared and noisy, so only ratios are reported).
#pragma once

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <map>
#include <string>
#include <vector>

namespace traverse::bench {

class BestTimeReporter : public benchmark::ConsoleReporter {
 public:
  // Which time to keep: wall time, or the thread's CPU time (steadier when the machine is loaded
  // by other jobs, for single-threaded work).
  enum class Measure { kRealTime, kCpuTime };

  // Colour only on a terminal, so logs stay plain text.
  explicit BestTimeReporter(Measure measure = Measure::kRealTime)
      : ConsoleReporter(isatty(STDOUT_FILENO) ? OO_Defaults : OO_Tabular), measure_(measure) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred || run.run_type != Run::RT_Iteration)
        continue;
      const std::string name = run.benchmark_name();
      // In the benchmark's time unit (ns by default).
      const double t =
          measure_ == Measure::kCpuTime ? run.GetAdjustedCPUTime() : run.GetAdjustedRealTime();
      auto it = best_.find(name);
      if (it == best_.end() || t < it->second)
        best_[name] = t;
    }
    ConsoleReporter::ReportRuns(runs);
  }

  // Fastest time by benchmark name ("name/arg" for benchmarks with arguments).
  const std::map<std::string, double>& best() const { return best_; }

 private:
  Measure measure_;
  std::map<std::string, double> best_;
};

}  // namespace traverse::bench
