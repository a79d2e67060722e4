#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "ftsim/voter/vote.h"

namespace ftsim::voter {
namespace {

std::vector<std::uint8_t> bytes(std::string_view s) { return {s.begin(), s.end()}; }

TEST(Digest, EqualBytesEqualDigestsAndOneBitChangesIt) {
  auto a = bytes("the chosen arc and the new map");
  auto b = a;
  EXPECT_EQ(digest(a), digest(b));
  b[3] ^= 0x04;
  EXPECT_NE(digest(a), digest(b));
  EXPECT_EQ(digest(a).hex().size(), 32u);
}

TEST(Vote, DigestMajorities) {
  const Digest x{1, 2}, y{3, 4}, z{5, 6};
  std::vector<Digest> two_same = {x, x};
  EXPECT_EQ(voteDigests(two_same, 2).outcome, VoteOutcome::kUnanimous);
  std::vector<Digest> two_diff = {x, y};
  const VoteResult dmr = voteDigests(two_diff, 2);
  EXPECT_EQ(dmr.outcome, VoteOutcome::kNoMajority);
  EXPECT_FALSE(dmr.winner);
  std::vector<Digest> tmr = {y, x, y};
  const VoteResult t = voteDigests(tmr, majorityQuorum(3));
  EXPECT_EQ(t.outcome, VoteOutcome::kMajority);
  EXPECT_EQ(*t.winner, 0u);
  EXPECT_EQ(t.dissenters, std::vector<std::size_t>{1});
  std::vector<Digest> all_diff = {x, y, z};
  EXPECT_EQ(voteDigests(all_diff, 2).outcome, VoteOutcome::kNoMajority);
  EXPECT_EQ(majorityQuorum(1), 1u);
  EXPECT_EQ(majorityQuorum(2), 2u);
  EXPECT_EQ(majorityQuorum(3), 2u);
  EXPECT_EQ(majorityQuorum(5), 3u);
}

TEST(Compare, ExactFieldsMustMatchApproxWithinEps) {
  const std::int32_t arc_a = 11, arc_b = 12;
  std::vector<float> map_a = {1.0f, 2.0f, NAN, INFINITY}, map_b = {1.0005f, 1.9996f, NAN, INFINITY};
  auto view = [](const std::int32_t& arc, const std::vector<float>& m, double eps) {
    ResultView v;
    v.exact.push_back({"arc", {reinterpret_cast<const std::uint8_t*>(&arc), sizeof arc}});
    v.approx.push_back({"map", m, eps, 0, 0});
    return v;
  };
  EXPECT_FALSE(compare(view(arc_a, map_a, 1e-3), view(arc_a, map_b, 1e-3)));
  const Difference tight = compare(view(arc_a, map_a, 1e-4), view(arc_a, map_b, 1e-4));
  EXPECT_EQ(tight.field, "map");
  EXPECT_EQ(compare(view(arc_a, map_a, 1e-3), view(arc_b, map_a, 1e-3)).field, "arc");
  std::vector<float> nan_vs_number = {1.0f, 2.0f, 0.0f, INFINITY};
  EXPECT_EQ(compare(view(arc_a, map_a, 1), view(arc_a, nan_vs_number, 1)).field, "map");
}

TEST(Compare, AllowedFractionOfOutliers) {
  std::vector<float> a(100, 1.0f), b(100, 1.0f);
  b[5] = 9.0f;
  ResultView va, vb;
  va.approx.push_back({"range", a, 1e-3, 0, 0.02});
  vb.approx.push_back({"range", b, 1e-3, 0, 0.02});
  EXPECT_FALSE(compare(va, vb));
  va.approx[0].max_bad_fraction = 0;
  EXPECT_TRUE(compare(va, vb));
}

TEST(Vote, TolerantVoteGroupsReplicas) {
  const std::vector<double> values = {1.0, 1.0001, 5.0};
  const VoteResult r = vote(
      3, 2, [&](std::size_t i, std::size_t j) { return std::abs(values[i] - values[j]) < 1e-3; });
  EXPECT_EQ(r.outcome, VoteOutcome::kMajority);
  EXPECT_EQ(r.classes, (std::vector<std::size_t>{0, 0, 1}));
  EXPECT_EQ(r.dissenters, std::vector<std::size_t>{2});
}

}  // namespace
}  // namespace ftsim::voter
