#include "ftsim/voter/vote.h"

#include <xxhash.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace ftsim::voter {

std::string Digest::hex() const {
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(high),
                static_cast<unsigned long long>(low));
  return buf;
}

std::string digestHex(std::string_view text) {
  return digest(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()),
                                              text.size()))
      .hex();
}

Digest digest(std::span<const std::uint8_t> bytes) {
  const XXH128_hash_t h = XXH3_128bits(bytes.data(), bytes.size());
  return {h.low64, h.high64};
}

namespace {

bool sameSpecial(float a, float b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return false;
}

}  // namespace

Difference compare(const ResultView& a, const ResultView& b) {
  if (a.exact.size() != b.exact.size() || a.approx.size() != b.approx.size())
    return {"(layout)", "results have different fields"};
  for (std::size_t i = 0; i < a.exact.size(); ++i) {
    const auto& x = a.exact[i];
    const auto& y = b.exact[i];
    if (x.bytes.size() != y.bytes.size() ||
        !std::equal(x.bytes.begin(), x.bytes.end(), y.bytes.begin()))
      return {std::string(x.name), "exact field differs"};
  }
  for (std::size_t i = 0; i < a.approx.size(); ++i) {
    const auto& x = a.approx[i];
    const auto& y = b.approx[i];
    if (x.values.size() != y.values.size())
      return {std::string(x.name), "arrays have different lengths"};
    std::size_t bad = 0;
    double worst = 0;
    for (std::size_t k = 0; k < x.values.size(); ++k) {
      const float u = x.values[k], v = y.values[k];
      if (!std::isfinite(u) || !std::isfinite(v)) {
        if (!sameSpecial(u, v)) ++bad;
        continue;
      }
      const double d = std::abs(double(u) - double(v));
      worst = std::max(worst, d);
      if (d > x.abs_eps + x.rel_eps * std::abs(double(v))) ++bad;
    }
    if (bad > x.max_bad_fraction * static_cast<double>(x.values.size())) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%zu of %zu elements beyond eps (max |diff| %.6g)", bad,
                    x.values.size(), worst);
      return {std::string(x.name), buf};
    }
  }
  return {};
}

std::string_view toString(VoteOutcome o) {
  switch (o) {
    case VoteOutcome::kUnanimous:
      return "unanimous";
    case VoteOutcome::kMajority:
      return "majority";
    case VoteOutcome::kNoMajority:
      return "no-majority";
  }
  return "?";
}

std::size_t majorityQuorum(std::size_t n) { return n <= 1 ? 1 : n / 2 + 1; }

VoteResult vote(std::size_t n, std::size_t quorum,
                const std::function<bool(std::size_t, std::size_t)>& agree) {
  VoteResult r;
  r.classes.assign(n, 0);
  std::vector<std::size_t> representative;  // first member of each class
  std::vector<std::size_t> size;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t c = 0;
    while (c < representative.size() && !agree(representative[c], i)) ++c;
    if (c == representative.size()) {
      representative.push_back(i);
      size.push_back(0);
    }
    r.classes[i] = c;
    ++size[c];
  }
  if (n == 0) return r;
  const auto best =
      static_cast<std::size_t>(std::max_element(size.begin(), size.end()) - size.begin());
  r.winning_size = size[best];
  if (size[best] < quorum) {
    r.outcome = VoteOutcome::kNoMajority;
    return r;
  }
  r.winner = representative[best];
  r.outcome = size[best] == n ? VoteOutcome::kUnanimous : VoteOutcome::kMajority;
  for (std::size_t i = 0; i < n; ++i)
    if (r.classes[i] != best) r.dissenters.push_back(i);
  return r;
}

VoteResult voteDigests(std::span<const Digest> digests, std::size_t quorum) {
  return vote(digests.size(), quorum,
              [&](std::size_t i, std::size_t j) { return digests[i] == digests[j]; });
}

}  // namespace ftsim::voter
