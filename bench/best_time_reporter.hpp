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
  // Colour only on a terminal, so logs stay plain text.
  BestTimeReporter() : ConsoleReporter(isatty(STDOUT_FILENO) ? OO_Defaults : OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred || run.run_type != Run::RT_Iteration)
        continue;
      const std::string name = run.benchmark_name();
      const double t = run.GetAdjustedRealTime();  // in the benchmark's time unit (ns by default)
      auto it = best_.find(name);
      if (it == best_.end() || t < it->second)
        best_[name] = t;
    }
    ConsoleReporter::ReportRuns(runs);
  }

  // Fastest time by benchmark name ("name/arg" for benchmarks with arguments).
  const std::map<std::string, double>& best() const { return best_; }

 private:
  std::map<std::string, double> best_;
};

}  // namespace traverse::bench
