#include <gtest/gtest.h>

#include "ftsim/rh_proc/job_timing.h"

namespace ftsim::rh_proc {
namespace {

// A co-processor that takes `s` seconds per correlation unit.
ProcessorModel proc(const std::string& name, double s) {
  ProcessorModel m;
  m.spec.name = name;
  m.costs[Row::kCorrelation] = {0, s};
  return m;
}

Execution exec(int slot, int round = 0, bool completed = true) {
  Execution e;
  e.slot = slot;
  e.round = round;
  e.completed = completed;
  e.bytes_in = 1'000'000;  // 1 s on a 1 MB/s bus
  e.bytes_out = 500'000;   // 0.5 s
  return e;
}

WorkVector oneUnit() {
  WorkVector w;
  w.add(Row::kCorrelation, 1);
  return w;
}

class JobTiming : public ::testing::Test {
 protected:
  JobTiming() : master_(proc("master", 10)), fast_(proc("g4", 4)) {
    setup_.master = &master_;
    setup_.coprocessors = {&fast_, &fast_, &fast_};
    setup_.bus = BusParams{"test", 0, 1.0, ""};
    setup_.costs = MasterCostParams{0, 0, 3};
  }
  JobTime time(const JobDecision& d) {
    EventQueue q;
    return timeJob(q, Tick(), setup_, d, std::vector<WorkVector>(d.executions.size(), oneUnit()));
  }
  ProcessorModel master_, fast_;
  TimingSetup setup_;
};

TEST_F(JobTiming, SpatialReplicasOverlapAndShareTheBus) {
  JobDecision d;
  d.executions = {exec(0), exec(1)};
  const JobTime t = time(d);
  // in A [0,1], in B [1,2]; compute A [1,5], B [2,6]; out A [5,5.5], B [6,6.5].
  EXPECT_EQ(t.elapsed(), Tick::fromSeconds(6.5));
  EXPECT_EQ(t.compute_only, Tick::fromSeconds(4));
  EXPECT_DOUBLE_EQ(t.transfer_s, 3.0);
  EXPECT_DOUBLE_EQ(t.replica_compute_s, 8.0);
}

TEST_F(JobTiming, TemporalReplicasSerialiseOnOneCoprocessor) {
  JobDecision d;
  d.executions = {exec(0), exec(0)};
  const JobTime t = time(d);
  // compute A [1,5], B [5,9]; out B [9,9.5].
  EXPECT_EQ(t.elapsed(), Tick::fromSeconds(9.5));
  EXPECT_EQ(t.compute_only, Tick::fromSeconds(8));
}

TEST_F(JobTiming, MasterOnlyComputesOnTheMasterWithoutTransfers) {
  JobDecision d;
  d.executions = {exec(-1)};
  const JobTime t = time(d);
  EXPECT_EQ(t.elapsed(), Tick::fromSeconds(10));
  EXPECT_DOUBLE_EQ(t.transfer_s, 0);
}

TEST_F(JobTiming, RetryRoundsFollowOneAnother) {
  JobDecision d;
  d.executions = {exec(0), exec(1), exec(0, 1), exec(1, 1)};
  EXPECT_EQ(time(d).elapsed(), Tick::fromSeconds(13));
}

TEST_F(JobTiming, FallbackToTheMasterAfterAMismatch) {
  JobDecision d;
  d.executions = {exec(0), exec(1), exec(-1)};
  EXPECT_EQ(time(d).elapsed(), Tick::fromSeconds(16.5));
}

TEST_F(JobTiming, LostReplicaHoldsItsCoprocessorUntilTheWatchdog) {
  JobDecision d;
  d.executions = {exec(0), exec(1, 0, false)};
  // B computes [2, 2 + 3 x 4 = 14] and sends nothing back.
  EXPECT_EQ(time(d).elapsed(), Tick::fromSeconds(14));
}

TEST_F(JobTiming, MasterOverheadsAreCharged) {
  setup_.costs.dispatch_ms = 100;
  setup_.costs.vote_ms = 50;
  master_.spec.digest_ns_per_byte = 1000;  // 0.5 s per 500 kB result
  JobDecision d;
  d.executions = {exec(0), exec(1)};
  const JobTime t = time(d);
  // dispatch A [0,.1], B [.1,.2]; in A [.1,1.1], B [1.1,2.1]; compute A [1.1,5.1],
  // B [2.1,6.1]; out A [5.1,5.6], B [6.1,6.6]; digest A [5.6,6.1], B [6.6,7.1]; vote [7.1,7.15].
  EXPECT_EQ(t.elapsed(), Tick::fromSeconds(7.15));
  EXPECT_NEAR(t.master_overhead_s, 0.2 + 1.0 + 0.05, 1e-12);
  EXPECT_EQ(t.compute_only, Tick::fromSeconds(4));
}

TEST_F(JobTiming, IdenticalAcrossRuns) {
  JobDecision d;
  d.executions = {exec(0), exec(1), exec(2)};
  EXPECT_EQ(time(d).elapsed(), time(d).elapsed());
}

}  // namespace
}  // namespace ftsim::rh_proc
