// Comparing replica results and voting on them (pure; no I/O, no state).
//
// Two ways to decide that replicas agree:
//   * bit-exact: the XXH3-128 digests of their canonical encodings are equal
//     (same code on the same ISA must agree to the bit);
//   * tolerant, for heterogeneous co-processors: some fields must match
//     exactly (e.g. the chosen arc) while numeric arrays (maps, ranges) may
//     differ within an absolute or relative epsilon.
// `vote()` groups N replicas into classes of mutually agreeing results and
// reports whether a quorum exists. Thread-safe pure functions.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ftsim::voter {

/// A 128-bit digest (XXH3-128).
struct Digest {
  std::uint64_t low = 0, high = 0;
  bool operator==(const Digest&) const = default;
  /// 32 lowercase hex digits, high word first.
  std::string hex() const;
};

Digest digest(std::span<const std::uint8_t> bytes);
/// The digest of a text's bytes (configurations, record texts), as hex.
std::string digestHex(std::string_view text);

/// A field compared for exact equality.
struct ExactField {
  std::string_view name;
  std::span<const std::uint8_t> bytes;
};

/// A numeric array compared within tolerance: |a − b| ≤ abs_eps + rel_eps·|b|
/// element by element, at most `max_bad_fraction` of elements outside it; two
/// NaNs (or two infinities of one sign) are equal.
struct ApproxField {
  std::string_view name;
  std::span<const float> values;
  double abs_eps = 0;
  double rel_eps = 0;
  double max_bad_fraction = 0;
};

/// What the tolerant comparison looks at in one replica's result.
struct ResultView {
  std::vector<ExactField> exact;
  std::vector<ApproxField> approx;
};

/// Why two results differ (empty when they agree).
struct Difference {
  std::string field;   ///< first differing field
  std::string detail;  ///< e.g. "12 of 40000 elements beyond eps (max |diff| 0.31)"
  explicit operator bool() const { return !field.empty(); }
};

/// Tolerant comparison of two results with the same fields. The tolerances
/// are taken from `a`.
Difference compare(const ResultView& a, const ResultView& b);

enum class VoteOutcome : std::uint8_t {
  kUnanimous,   ///< every replica in one class
  kMajority,    ///< a class of at least `quorum`, but dissenters exist
  kNoMajority,  ///< no class reaches the quorum (a mismatch)
};

std::string_view toString(VoteOutcome o);

struct VoteResult {
  VoteOutcome outcome = VoteOutcome::kNoMajority;
  std::optional<std::size_t> winner;    ///< index of a replica in the winning class
  std::vector<std::size_t> classes;     ///< class id per replica (0 = class of replica 0)
  std::vector<std::size_t> dissenters;  ///< replicas outside the winning class
  std::size_t winning_size = 0;
};

/// Votes over N replicas. `agree(i, j)` says whether replicas i and j agree.
/// Replicas are put in the class of the first earlier replica they agree
/// with. The winner is the largest class (ties: the one holding the lowest
/// index) if it has at least `quorum` members.
VoteResult vote(std::size_t n, std::size_t quorum,
                const std::function<bool(std::size_t, std::size_t)>& agree);

/// Bit-exact vote over digests.
VoteResult voteDigests(std::span<const Digest> digests, std::size_t quorum);

/// The quorum for N replicas: a strict majority (N/2 + 1); 1 for N = 1.
std::size_t majorityQuorum(std::size_t n);

}  // namespace ftsim::voter
