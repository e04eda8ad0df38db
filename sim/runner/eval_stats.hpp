// The statistics of `traverse eval` (issue 30 item 2; docs/learning-eval.md): means of per-course
// ratios with their 95% confidence intervals (Student's t, since an evaluation has tens of
// courses, not thousands), and failure rates. Plain functions on plain numbers, host code.
#pragma once

#include <cstddef>
#include <vector>

namespace traverse::runner {

struct MeanInterval {
  std::size_t n = 0;
  double mean = 0.0;
  double low = 0.0;  // the 95% interval of the mean; equal to the mean when n < 2
  double high = 0.0;
};

// The two-sided 95% quantile of Student's t with `df` degrees of freedom (t such that 2.5% lie
// above): exact table values for df 1..30, a series in 1/df beyond (within 0.001 of the table).
double student_t_975(std::size_t df);

// Mean and 95% interval of `values` (mean +- t * s / sqrt(n)).
MeanInterval mean_interval(const std::vector<double>& values);

}  // namespace traverse::runner
