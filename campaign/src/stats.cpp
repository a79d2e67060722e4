#include "ftsim/campaign/stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "ftsim/base/errors.h"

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

double normalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Inverse standard-normal CDF: Acklam's rational approximation (relative
// error 1.15e-9), then one Halley step on erfc, which brings it to about
// machine precision — the sample sizes round a value near .5 only rarely,
// but the critical value is also printed and compared with tables.
double normalQuantile(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  double x;
  if (p < kLow) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - kLow) {
    const double q = p - 0.5;
    const double r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  const double e = normalCdf(x) - p;
  const double u = e * std::sqrt(2 * std::numbers::pi) * std::exp(x * x / 2);
  return x - u / (1 + x * u / 2);
}

}  // namespace

double normalCritical(double confidence) {
  requireOpenUnit("confidence", confidence);
  // From the tail mass (1-c)/2, exact for c near 1, not from 0.5 + c/2,
  // whose rounding would dominate the tail the quantile depends on there.
  return -normalQuantile((1 - confidence) / 2);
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
