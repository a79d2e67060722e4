// Parameter-struct conventions shared by every module.
//
// Each module owns its parameter structs (`StereoParams`, `GestaltParams`, …).
// A struct
//   * gives every field a documented default and unit beside it;
//   * lists its fields once in `template <class V> void visit(V& v)`, calling
//     `v(key, field, unit, doc)` per field and `v.section(key, sub, doc)` for a
//     nested struct. The visitor is a template, so modules need no YAML or CLI
//     code: the config loader (rh_proc) and the help printer are visitors;
//   * checks all constraints once in `std::optional<ParamError> validate() const`
//     (in the manner of Ceres `Solver::Options::IsValid`), naming the key.
//
// Keys are kebab-case, as in the seed's Table 1 (`max-curvature`).
#pragma once

#include <algorithm>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace ftsim {

/// One violated constraint: `key` (relative to the struct that found it),
/// the offending value as text and what was expected instead.
struct ParamError {
  std::string key;
  std::string value;
  std::string expected;

  /// Returns the same error with `prefix.` put before the key, so that nested
  /// structs report full key paths (`stereo.window`).
  ParamError within(std::string_view prefix) const {
    return {std::string(prefix) + "." + key, value, expected};
  }
};

using ParamCheck = std::optional<ParamError>;

/// Formats a value for an error message.
template <class T>
std::string paramText(const T& v) {
  std::ostringstream s;
  s.precision(10);
  if constexpr (std::is_same_v<T, bool>) {
    s << (v ? "true" : "false");
  } else {
    s << v;
  }
  return s.str();
}

/// Returns an error unless lo <= v <= hi.
template <class T>
ParamCheck checkRange(std::string_view key, T v, T lo, T hi) {
  if (v >= lo && v <= hi) return std::nullopt;
  return ParamError{std::string(key), paramText(v),
                    "a value in [" + paramText(lo) + ", " + paramText(hi) + "]"};
}

/// Returns an error unless v > 0.
template <class T>
ParamCheck checkPositive(std::string_view key, T v) {
  if (v > T{0}) return std::nullopt;
  return ParamError{std::string(key), paramText(v), "a value > 0"};
}

/// Returns an error unless `cond`; `expected` says what should hold.
template <class T>
ParamCheck checkThat(bool cond, std::string_view key, const T& v, std::string_view expected) {
  if (cond) return std::nullopt;
  return ParamError{std::string(key), paramText(v), std::string(expected)};
}

/// The first error among several checks (evaluated in order), or none.
inline ParamCheck firstError(std::initializer_list<ParamCheck> checks) {
  for (const auto& c : checks)
    if (c) return c;
  return std::nullopt;
}

/// Levenshtein edit distance, for "did you mean" suggestions.
inline std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// The candidate closest to `word` by edit distance, or "" when none is
/// plausibly a misspelling (distance more than half the word's length).
inline std::string nearestSpelling(std::string_view word,
                                   const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    const std::size_t d = editDistance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  if (best_d == std::string::npos || best_d > std::max<std::size_t>(2, word.size() / 2)) return {};
  return best;
}

}  // namespace ftsim

namespace ftsim {

/// The spelling of one enumerator in config files. A module makes its enum
/// configurable by declaring, beside it, a function found by ADL:
///   std::span<const EnumName<Mode>> enumNames(Mode);
template <class E>
struct EnumName {
  E value;
  std::string_view name;
};

}  // namespace ftsim
