// Statistics for fault campaigns: how many trials a campaign needs for a
// margin of error, and the confidence interval to report for k events in n
// trials (SDC, DUE, lost cycles, …), including the zero-event case that
// rare-event campaigns mostly see.
//
// Pure functions of their arguments; thread-safe. Bad arguments (a margin or
// confidence outside (0,1), p outside [0,1], k > n, …) throw ftsim::InputError
// naming the argument and the range expected, because they come from campaign
// configs and CLI values.
#pragma once

#include <cstdint>

namespace ftsim::campaign {

/// Two-sided standard-normal quantile for a confidence level: the t with
/// P(|Z| <= t) = confidence (0.95 -> 1.959964). confidence in (0,1).
double normalCritical(double confidence);

/// Trials needed to estimate a proportion within ±margin at `confidence`
/// (Leveugle et al., "Statistical fault injection: quantified error and
/// confidence", DATE 2009):
///   n = N t² p(1-p) / (e² (N-1) + t² p(1-p)),  rounded to the nearest integer;
/// population 0 means infinite: n = t² p(1-p) / e². p = 0.5 is the worst case.
/// e = 0.05 -> 384, 0.03 -> 1067, 0.01 -> 9604 (95 %, infinite population).
/// margin, confidence in (0,1); p in [0,1]; population 0 or >= 1.
std::uint64_t sampleSize(double margin, double confidence = 0.95, double p = 0.5,
                         double population = 0);

/// A proportion and its confidence interval, all in [0,1].
struct Interval {
  double estimate = 0;  ///< k / n
  double low = 0;
  double high = 0;
  bool operator==(const Interval&) const = default;
};

/// Wilson score interval for k events in n trials (n > 0, k <= n), two-sided
/// at `confidence`. Unlike the normal ("Wald") interval it stays inside [0,1]
/// and does not collapse to zero width at k = 0.
Interval wilson(std::uint64_t k, std::uint64_t n, double confidence = 0.95);

/// Exact (Clopper-Pearson) one-sided upper bound for zero events in n trials:
/// 1 - (1-confidence)^(1/n), about 3/n at 95 % ("rule of three"). n > 0.
double zeroEventUpper(std::uint64_t n, double confidence = 0.95);

/// The rate to report for k events in n trials.
struct Rate {
  std::uint64_t k = 0;
  std::uint64_t n = 0;
  Interval ci;
  /// True when ci.high is the exact zero-event bound rather than Wilson's.
  bool exact_zero = false;
  bool operator==(const Rate&) const = default;
};

/// The Wilson interval; when k == 0 its high end is raised to the exact
/// zero-event bound when that is larger (small n: Wilson's upper end
/// z²/(n+z²) is below 1-(1-c)^(1/n) for n <= 6 at 95 %), so the reported
/// bound is never less conservative than either; exact_zero says which won.
Rate rateOf(std::uint64_t k, std::uint64_t n, double confidence = 0.95);

/// Poisson: P(N >= 2) for mean lambda >= 0 (finite): 1 - e^-λ (1 + λ),
/// computed by its series for small λ so that tiny rates keep their
/// precision (probAtLeastTwo(1e-9) ≈ 5e-19, where the closed form gives 0).
double probAtLeastTwo(double lambda);

}  // namespace ftsim::campaign
