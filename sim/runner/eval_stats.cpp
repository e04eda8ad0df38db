#include "sim/runner/eval_stats.hpp"

#include <cmath>

namespace traverse::runner {

double student_t_975(std::size_t df) {
  // t(0.975, df) for df = 1..30 (any statistics table).
  static constexpr double kTable[30] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                        2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                        2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                        2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (df == 0)
    return 0.0;
  if (df <= 30)
    return kTable[df - 1];
  // The Cornish-Fisher expansion of t around the normal quantile z (Abramowitz and Stegun 26.7.5).
  const double z = 1.959963985;
  const double n = static_cast<double>(df);
  const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
  return z + (z3 + z) / (4.0 * n) + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * n * n) +
         (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * n * n * n);
}

MeanInterval mean_interval(const std::vector<double>& values) {
  MeanInterval m;
  m.n = values.size();
  if (m.n == 0)
    return m;
  double sum = 0.0;
  for (const double v : values)
    sum += v;
  m.mean = sum / static_cast<double>(m.n);
  m.low = m.high = m.mean;
  if (m.n < 2)
    return m;
  double squares = 0.0;
  for (const double v : values)
    squares += (v - m.mean) * (v - m.mean);
  const double sd = std::sqrt(squares / static_cast<double>(m.n - 1));
  const double half = student_t_975(m.n - 1) * sd / std::sqrt(static_cast<double>(m.n));
  m.low = m.mean - half;
  m.high = m.mean + half;
  return m;
}

}  // namespace traverse::runner
