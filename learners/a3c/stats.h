#pragma once
// Small-sample statistics for the curriculum experiment: mean, standard deviation, Student-t
// confidence intervals and Welch's unequal-variance t-test.

#include <span>

#include "core/student_t.h"
#include "core/summary.h"

namespace shoal::a3c {

// The sample summary is core's (core/summary.h).
using shoal::summarize;
using shoal::Summary;

struct WelchResult {
  double t = 0, df = 0, p_two_sided = 1;
  double diff = 0, ci_low = 0, ci_high = 0;  // mean(a) - mean(b) and its 95% interval
};
// Welch's t-test of mean(a) == mean(b); each sample needs n >= 2.
WelchResult welch_t_test(std::span<const double> a, std::span<const double> b);

}  // namespace shoal::a3c
