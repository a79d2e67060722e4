#include "ftsim/campaign/stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "ftsim/base/errors.h"
#include "ftsim/base/random.h"

namespace ftsim::campaign {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Written as !(inside) so that NaN is rejected too.
void requireOpenUnit(const char* what, double v) {
  if (!(v > 0 && v < 1))
    throw InputError(std::string(what) + " " + num(v) + ": expected a value in (0, 1)");
}

void requireTrials(std::uint64_t k, std::uint64_t n) {
  if (n == 0) throw InputError("trials n = 0: expected at least one trial");
  if (k > n)
    throw InputError("events k = " + std::to_string(k) + " > trials n = " + std::to_string(n) +
                     ": expected k <= n");
}

}  // namespace

double normalCritical(double confidence) {
  requireOpenUnit("confidence", confidence);
  // From the tail mass (1-c)/2, exact for c near 1, not from 0.5 + c/2,
  // whose rounding would dominate the tail the quantile depends on there.
  return -inverseNormal((1 - confidence) / 2);
}

std::uint64_t sampleSize(double margin, double confidence, double p, double population) {
  requireOpenUnit("margin", margin);
  requireOpenUnit("confidence", confidence);
  if (!(p >= 0 && p <= 1)) throw InputError("p " + num(p) + ": expected a proportion in [0, 1]");
  if (!(population == 0 || (population >= 1 && std::isfinite(population))))
    throw InputError("population " + num(population) +
                     ": expected 0 (infinite) or a finite size >= 1");
  const double t = normalCritical(confidence);
  const double tpq = t * t * p * (1 - p);
  const double e2 = margin * margin;
  const double n = population == 0 ? tpq / e2 : population * tpq / (e2 * (population - 1) + tpq);
  return static_cast<std::uint64_t>(std::llround(n));
}

Interval wilson(std::uint64_t k, std::uint64_t n, double confidence) {
  requireTrials(k, n);
  const double z = normalCritical(confidence);
  const double nn = static_cast<double>(n);
  const double ph = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double denom = 1 + z2 / nn;
  const double centre = (ph + z2 / (2 * nn)) / denom;
  const double half = z * std::sqrt(ph * (1 - ph) / nn + z2 / (4 * nn * nn)) / denom;
  Interval out;
  out.estimate = ph;
  // The ends are exactly 0 and 1 at k = 0 and k = n; rounding must not move them.
  out.low = k == 0 ? 0.0 : std::max(0.0, centre - half);
  out.high = k == n ? 1.0 : std::min(1.0, centre + half);
  return out;
}

double zeroEventUpper(std::uint64_t n, double confidence) {
  requireOpenUnit("confidence", confidence);
  if (n == 0) throw InputError("trials n = 0: expected at least one trial");
  // 1 - (1-c)^(1/n) without cancellation when the bound is small (large n).
  return -std::expm1(std::log1p(-confidence) / static_cast<double>(n));
}

Rate rateOf(std::uint64_t k, std::uint64_t n, double confidence) {
  Rate r;
  r.k = k;
  r.n = n;
  r.ci = wilson(k, n, confidence);
  if (k == 0) {
    const double exact = zeroEventUpper(n, confidence);
    if (exact > r.ci.high) {
      r.ci.high = exact;
      r.exact_zero = true;
    }
  }
  return r;
}

double probAtLeastTwo(double lambda) {
  if (!(lambda >= 0 && std::isfinite(lambda)))
    throw InputError("Poisson mean " + num(lambda) + ": expected a finite value >= 0");
  if (lambda >= 1) return -std::expm1(-lambda) - lambda * std::exp(-lambda);
  // e^-λ Σ_{k>=2} λ^k / k!: every term positive, no cancellation; for λ < 1
  // the terms shrink at least k-fold each step, so 30 terms are ample.
  double term = lambda * lambda / 2;
  double sum = 0;
  for (int k = 2; k < 32 && term > sum * 1e-18; ++k) {
    sum += term;
    term *= lambda / (k + 1);
  }
  return std::exp(-lambda) * sum;
}

}  // namespace ftsim::campaign
