#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ftsim/base/errors.h"
#include "ftsim/campaign/stats.h"

namespace ftsim::campaign {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(Stats, NormalCriticalMatchesTables) {
  // Φ⁻¹(0.975), Φ⁻¹(0.995), Φ⁻¹(0.95) to 16 digits (Python statistics.NormalDist).
  EXPECT_NEAR(normalCritical(0.95), 1.9599639845400536, 1e-13);
  EXPECT_NEAR(normalCritical(0.99), 2.5758293035489, 1e-13);
  EXPECT_NEAR(normalCritical(0.90), 1.6448536269514715, 1e-13);
}

TEST(Stats, NormalCriticalInvertsErfAcrossTheRange) {
  // P(|Z| <= t) = erf(t/√2); compare the tails through erfc so that
  // confidences near 1 (the approximation's outer branch) are tested in
  // relative terms.
  for (double c : {1e-6, 0.01, 0.3, 0.5, 0.8, 0.95, 0.97, 0.999, 1 - 1e-6, 1 - 1e-12}) {
    const double t = normalCritical(c);
    EXPECT_NEAR(std::erfc(t / std::sqrt(2.0)) / (1 - c), 1.0, 1e-10) << "confidence " << c;
  }
}

TEST(Stats, SampleSizeLeveugle) {
  // Infinite population, 95 %, p = 0.5: t² p(1-p) / e² = 0.960365 / e²
  // = 384.15, 1067.07, 9603.65.
  EXPECT_EQ(sampleSize(0.05), 384u);
  EXPECT_EQ(sampleSize(0.03), 1067u);
  EXPECT_EQ(sampleSize(0.01), 9604u);
  // N = 1000: 1000 · 0.960365 / (0.0025 · 999 + 0.960365) = 277.73 (Leveugle's table: 278).
  EXPECT_EQ(sampleSize(0.05, 0.95, 0.5, 1000), 278u);
  // 99 %: 2.5758² · 0.25 / 0.05² = 663.49.
  EXPECT_EQ(sampleSize(0.05, 0.99), 663u);
  // p = 0.1: 3.841459 · 0.09 / 0.0025 = 138.29.
  EXPECT_EQ(sampleSize(0.05, 0.95, 0.1), 138u);
  EXPECT_EQ(sampleSize(0.05, 0.95, 0.0), 0u);
  // A population of one needs its one member; a small one never more than itself.
  EXPECT_EQ(sampleSize(0.05, 0.95, 0.5, 1), 1u);
  EXPECT_LE(sampleSize(0.01, 0.95, 0.5, 50), 50u);
}

TEST(Stats, SampleSizeRejectsBadArguments) {
  for (double m : {0.0, 1.0, -0.1, kNaN}) EXPECT_THROW(sampleSize(m), InputError) << "margin " << m;
  for (double c : {0.0, 1.0, 95.0, kNaN})
    EXPECT_THROW(sampleSize(0.05, c), InputError) << "confidence " << c;
  for (double p : {-0.01, 1.01, kNaN})
    EXPECT_THROW(sampleSize(0.05, 0.95, p), InputError) << "p " << p;
  for (double n : {0.5, -1.0, kInf, kNaN})
    EXPECT_THROW(sampleSize(0.05, 0.95, 0.5, n), InputError) << "population " << n;
  try {
    sampleSize(1.5);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("margin 1.5"), std::string::npos) << e.what();
  }
}

TEST(Stats, WilsonKnownValues) {
  // z = 1.959964, z² = 3.841459.
  // (0, 10): centre = half = (z²/20) / (1 + z²/10) = 0.138766, so [0, z²/(10 + z²)] = [0,
  // 0.277533].
  Interval a = wilson(0, 10);
  EXPECT_EQ(a.estimate, 0.0);
  EXPECT_EQ(a.low, 0.0);
  EXPECT_NEAR(a.high, 0.27753279986288915, 1e-12);
  // (5, 10): centre 0.5; half = z √(0.025 + z²/400) / 1.384146 = 0.263407.
  Interval b = wilson(5, 10);
  EXPECT_EQ(b.estimate, 0.5);
  EXPECT_NEAR(b.low, 0.23659309051256405, 1e-12);
  EXPECT_NEAR(b.high, 0.763406909487436, 1e-12);
  // (1, 384): p̂ = 0.0026042, denom = 1.0100038, centre = (p̂ + z²/768) / denom
  // = 0.0075307, half = z √(p̂(1-p̂)/384 + z²/(4·384²)) / denom = 0.0070709.
  Interval c = wilson(1, 384);
  EXPECT_NEAR(c.estimate, 1.0 / 384, 1e-15);
  EXPECT_NEAR(c.low, 0.00045984736857537095, 1e-12);
  EXPECT_NEAR(c.high, 0.014601613153092921, 1e-12);
  // (10, 10) mirrors (0, 10).
  Interval d = wilson(10, 10);
  EXPECT_EQ(d.high, 1.0);
  EXPECT_NEAR(d.low, 1 - 0.27753279986288915, 1e-12);
  // 99 % is wider than 95 %.
  EXPECT_LT(wilson(5, 10, 0.99).low, b.low);
}

TEST(Stats, WilsonRejectsBadArguments) {
  EXPECT_THROW(wilson(0, 0), InputError);
  EXPECT_THROW(wilson(11, 10), InputError);
  EXPECT_THROW(wilson(1, 10, 1.0), InputError);
}

TEST(Stats, ZeroEventUpper) {
  // 1 - 0.05^(1/100) = 0.0295130; about the rule of three (3/n) for large n.
  EXPECT_NEAR(zeroEventUpper(100), 0.029513049607039925, 1e-14);
  EXPECT_NEAR(zeroEventUpper(1), 0.95, 1e-15);
  EXPECT_NEAR(zeroEventUpper(1000000) * 1000000, -std::log(0.05), 1e-5);
  // Its definition: P(0 events | rate u, n trials) = (1-u)^n = 1 - confidence.
  EXPECT_NEAR(std::pow(1 - zeroEventUpper(37, 0.9), 37), 0.1, 1e-12);
  EXPECT_THROW(zeroEventUpper(0), InputError);
  EXPECT_THROW(zeroEventUpper(10, 0.0), InputError);
}

TEST(Stats, RateTakesTheMoreConservativeUpperBoundAtZero) {
  // n = 100: Wilson's 0.036993 is above the exact 0.029513: Wilson stays.
  Rate a = rateOf(0, 100);
  EXPECT_FALSE(a.exact_zero);
  EXPECT_NEAR(a.ci.high, 0.03699349820698566, 1e-12);
  EXPECT_EQ(a.ci.low, 0.0);
  // n = 3: Wilson's 0.561497 is below the exact 1 - 0.05^(1/3) = 0.631597.
  Rate b = rateOf(0, 3);
  EXPECT_TRUE(b.exact_zero);
  EXPECT_NEAR(b.ci.high, 0.6315968501359612, 1e-12);
  // Events seen: plain Wilson.
  Rate c = rateOf(5, 10);
  EXPECT_FALSE(c.exact_zero);
  EXPECT_EQ(c.ci, wilson(5, 10));
  EXPECT_EQ(c.k, 5u);
  EXPECT_EQ(c.n, 10u);
  EXPECT_THROW(rateOf(0, 0), InputError);
}

TEST(Stats, ProbAtLeastTwoKeepsPrecisionForTinyRates) {
  // e^-λ λ²/2 (1 + λ/3 + …): 5e-19 at λ = 1e-9, where 1 - e^-λ(1+λ) is all rounding.
  EXPECT_NEAR(probAtLeastTwo(1e-9) / 5e-19, 1.0, 1e-8);
  EXPECT_NEAR(
      probAtLeastTwo(1e-4) / (std::exp(-1e-4) * 0.5e-8 * (1 + 1e-4 / 3 + 1e-8 / 12 + 1e-12 / 60)),
      1.0, 1e-14);
  EXPECT_EQ(probAtLeastTwo(0), 0.0);
  // Closed form where it has no cancellation: 1 - 1.5 e^-0.5, 1 - 3 e^-2.
  EXPECT_NEAR(probAtLeastTwo(0.5), 0.09020401043104986, 1e-15);
  EXPECT_NEAR(probAtLeastTwo(2), 0.5939941502901619, 1e-15);
  // Both branches agree where they meet.
  EXPECT_NEAR(probAtLeastTwo(std::nextafter(1.0, 0.0)), probAtLeastTwo(1.0), 1e-15);
  EXPECT_NEAR(probAtLeastTwo(50), 1.0, 1e-15);
  for (double l : {-1e-9, kNaN, kInf}) EXPECT_THROW(probAtLeastTwo(l), InputError) << l;
}

}  // namespace
}  // namespace ftsim::campaign
