// The fault agent and its master-side armer. First the agent's actions alone
// (a stage-buffer bit, a persistent-state bit); then real ftsim-coproc-fi
// worker processes in a real WorkerPool, armed through a FaultArmer with the
// small deterministic jobs of tests/coproc: a stage bit changes that job
// only, a persistent bit every job until the worker restarts, crashes and
// hangs cost one worker and the re-sent job comes back right, frame bits in
// either direction are caught by the CRC; the flight worker refuses arms.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <cstddef>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "coproc_test_jobs.h"
#include "ftsim/coproc/channel.h"
#include "ftsim/fault_injection/agent.h"
#include "ftsim/fault_injection/armer.h"
#include "ftsim/rh_proc/worker_pool.h"
#include "listening_worker.h"

namespace ftsim::fault_injection {
namespace {

using coproc::Bytes;
using coproc::JobKind;
using rh_proc::JobOutcome;
using rh_proc::JobRequest;
using rh_proc::LossCause;
using ::testing::HasSubstr;

const std::string kCoprocFi = FTSIM_BINARY_DIR "/bin/ftsim-coproc-fi";
const std::string kCoproc = FTSIM_BINARY_DIR "/bin/ftsim-coproc";

// ---- The agent's actions, in this process ---------------------------------

TEST(FlipStageBit, SkipsRowPaddingAndReducesTheBitModuloTheValue) {
  // Two rows of 3 value bytes, 5 bytes apart.
  std::vector<std::byte> bytes(8, std::byte{0});
  StageBuffer b;
  b.stage = "preprocess";
  b.buffer = "left";
  b.bytes = bytes;
  b.rows = 2;
  b.row_bytes = 3;
  b.stride = 5;
  // Value byte 3 is the first of row 1, at offset 5.
  EXPECT_EQ(flipStageBit(b, 3 * 8 + 2), "flipped bit 2 of preprocess/left at byte 5");
  EXPECT_EQ(bytes[5], std::byte{0x04});
  // 48 value bits: bit 49 is bit 1 of value byte 0; padding is never hit.
  EXPECT_EQ(flipStageBit(b, 49), "flipped bit 1 of preprocess/left at byte 0");
  EXPECT_EQ(bytes[0], std::byte{0x02});
  for (const std::size_t pad : {3, 4}) EXPECT_EQ(bytes[pad], std::byte{0}) << pad;
  b.index = 7;
  EXPECT_EQ(flipStageBit(b, 0), "flipped bit 0 of preprocess#7/left at byte 0");
}

TEST(NamesStageBuffer, StageBufferAndIndexWithWildcards) {
  StageBuffer b;
  b.stage = "correlate-row";
  b.buffer = "costs";
  b.index = 4;
  Fault f;
  EXPECT_TRUE(namesStageBuffer(f, b));  // *, *, first
  f.stage = "correlate-row";
  EXPECT_TRUE(namesStageBuffer(f, b));
  f.buffer = "left-disparity";
  EXPECT_FALSE(namesStageBuffer(f, b));
  f.buffer = "costs";
  f.index = 5;
  EXPECT_FALSE(namesStageBuffer(f, b));
  f.index = 4;
  EXPECT_TRUE(namesStageBuffer(f, b));
  f.stage = "filter";
  EXPECT_FALSE(namesStageBuffer(f, b));
}

TEST(AppliedByAgent, OnlyStageDataPersistentCrashAndHang) {
  for (const char* text : {"target=data,place=stage,bit=1", "target=persistent,bit=1",
                           "target=crash,how=segv", "target=hang,how=spin"})
    EXPECT_TRUE(appliedByAgent(parseFault(text))) << text;
  for (const char* text :
       {"target=data,place=input,bit=1", "target=data,place=output,bit=1", "target=register,bit=1",
        "target=code,bit=1", "target=drop", "target=frame,bit=1", "target=master-map,bit=1"})
    EXPECT_FALSE(appliedByAgent(parseFault(text))) << text;
}

// Two sources: "a/x" (2 bytes), "a/y" (3 bytes), "b/z" (1 byte).
struct ThreeRegions {
  std::vector<std::byte> x = std::vector<std::byte>(2), y = std::vector<std::byte>(3),
                         z = std::vector<std::byte>(1);
  coproc::PersistentState state;
  ThreeRegions() {
    state.add("a", [this](const coproc::PersistentState::Visitor& v) {
      v("x", x);
      v("y", y);
    });
    state.add("b", [this](const coproc::PersistentState::Visitor& v) { v("z", z); });
  }
};

TEST(FlipPersistentBit, ANamedRegionOrBitsCountedOverAllRegions) {
  ThreeRegions r;
  // *: bits 0..15 are a/x, 16..39 a/y, 40..47 b/z.
  EXPECT_EQ(flipPersistentBit(r.state, "*", 3 * 8 + 1),
            (FaultReport{true, "flipped bit 1 of a/y at byte 1"}));
  EXPECT_EQ(r.y[1], std::byte{0x02});
  EXPECT_EQ(flipPersistentBit(r.state, "*", 48 + 42),  // reduced modulo the 48 bits
            (FaultReport{true, "flipped bit 2 of b/z at byte 0"}));
  EXPECT_EQ(r.z[0], std::byte{0x04});
  EXPECT_EQ(flipPersistentBit(r.state, "a/x", 16 + 9),  // modulo that region's 16 bits
            (FaultReport{true, "flipped bit 1 of a/x at byte 1"}));
  EXPECT_EQ(r.x[1], std::byte{0x02});
  const FaultReport missing = flipPersistentBit(r.state, "a/w", 0);
  EXPECT_FALSE(missing.applied);
  EXPECT_THAT(missing.detail, HasSubstr("no persistent region 'a/w'"));
  coproc::PersistentState none;
  const FaultReport empty = flipPersistentBit(none, "*", 0);
  EXPECT_FALSE(empty.applied);
  EXPECT_THAT(empty.detail, HasSubstr("keeps no persistent state"));
}

// ---- Real workers in a real pool ------------------------------------------

// Short supervision so that hangs are found quickly.
rh_proc::SupervisionParams quickSupervision() {
  rh_proc::SupervisionParams p;
  p.heartbeat_interval_ms = 50;
  p.heartbeat_misses = 4;
  p.min_deadline_ms = 1000;
  return p;
}

// Hides the close of a connection to a worker that went away (frame errors
// pass), so the pool learns of the loss from the child's exit status, which
// says how it ended ("killed by signal 11", "exited with status 3").
class ExitStatusOnly final : public coproc::ChannelWrapper {
 public:
  using ChannelWrapper::ChannelWrapper;
  void start(FrameHandler on_frame, CloseHandler on_close) override {
    inner().start(std::move(on_frame),
                  [on_close](coproc::CloseReason r, std::optional<coproc::FrameError> fe,
                             std::string detail) {
                    if (r == coproc::CloseReason::kFrameError) on_close(r, fe, std::move(detail));
                  });
  }
};

// A job that came back first time, ok, with no loss.
void expectClean(const JobOutcome& o) {
  ASSERT_TRUE(o.completed);
  EXPECT_EQ(o.result.status, coproc::JobStatus::kOk) << o.result.error;
  EXPECT_EQ(o.attempts, 1);
  EXPECT_TRUE(o.losses.empty());
}

// What an armed job that came back clean gave: its result and the report.
struct ArmedRun {
  Bytes body;
  FaultReport report;
};

// One worker slot running `coproc`, armed by `armer`.
class ArmedPool {
 public:
  enum class Losses { kAsThePoolSeesThem, kByExitStatus };
  explicit ArmedPool(const std::string& coproc = kCoprocFi,
                     Losses losses = Losses::kAsThePoolSeesThem,
                     rh_proc::SupervisionParams params = quickSupervision(),
                     rh_proc::HangCheck hang_check = nullptr)
      : pool(coproc, {"ppc7455-1000"}, params, wrap(armer.channelWrap(), losses)) {
    pool.setHangCheck(std::move(hang_check));
    pool.start();
  }

  JobOutcome run(const JobRequest& job) { return pool.run({job}).at(0); }

  // Runs `job` armed with `fault`; it must come back clean, with a report.
  ArmedRun runArmed(const std::string& fault, const JobRequest& job) {
    armer.arm(0, parseFault(fault));
    const JobOutcome o = run(job);
    expectClean(o);
    EXPECT_FALSE(armer.armed(0)) << fault;
    const auto r = armer.takeReport(0);
    EXPECT_TRUE(r) << fault;
    return {o.result.body, r.value_or(FaultReport{false, "(no report)"})};
  }

  FaultArmer armer;  // before the pool: the pool's channels use it
  rh_proc::WorkerPool pool;

 private:
  static rh_proc::ChannelWrap wrap(rh_proc::ChannelWrap armed, Losses losses) {
    if (losses == Losses::kAsThePoolSeesThem) return armed;
    return [armed](int slot, std::shared_ptr<coproc::Channel> ch) {
      return std::shared_ptr<coproc::Channel>(
          std::make_shared<ExitStatusOnly>(armed(slot, std::move(ch))));
    };
  }
};

JobRequest stereo(bool rectify = false) {
  return {0, JobKind::kStereo, coproc::encode(test::stereoJob(rectify)), {}};
}
JobRequest gestalt() { return {0, JobKind::kGestalt, coproc::encode(test::gestaltJob()), {}}; }

// A job whose first worker was lost (`cause`, detail containing `how`) and
// that the replacement then ran to the golden result.
void expectRecovered(const JobOutcome& o, const Bytes& golden, LossCause cause,
                     const std::string& how) {
  ASSERT_TRUE(o.completed);
  EXPECT_EQ(o.result.status, coproc::JobStatus::kOk) << o.result.error;
  EXPECT_EQ(o.attempts, 2);
  ASSERT_EQ(o.losses.size(), 1u);
  EXPECT_EQ(o.losses[0].cause, cause) << o.losses[0].detail;
  EXPECT_THAT(o.losses[0].detail, HasSubstr(how));
  EXPECT_EQ(o.result.body, golden);
}

// Disparity of the centre pixel of the 160 × 96 stereo job, high byte.
const std::uint64_t kDisparityBit = (2 * (48 * 160 + 80) + 1) * 8 + 1;

TEST(FaultAgent, AStageBitChangesThatJobOnly) {
  ArmedPool p;
  const JobOutcome golden = p.run(stereo());
  expectClean(golden);
  const std::string fault =
      "cycle=0,job=stereo,target=data,place=stage,stage=filter,buffer=disparity,bit=" +
      std::to_string(kDisparityBit);
  const ArmedRun faulty = p.runArmed(fault, stereo());
  EXPECT_NE(faulty.body, golden.result.body);
  EXPECT_TRUE(faulty.report.applied) << faulty.report.detail;
  EXPECT_THAT(faulty.report.detail, HasSubstr("flipped bit 1 of filter/disparity at byte "));
  EXPECT_FALSE(p.armer.takeReport(0));  // taken
  // The next job is unarmed and right again; the same arm gives the same result.
  const JobOutcome next = p.run(stereo());
  expectClean(next);
  EXPECT_EQ(next.result.body, golden.result.body);
  EXPECT_FALSE(p.armer.takeReport(0));
  const ArmedRun again = p.runArmed(fault, stereo());
  EXPECT_EQ(again.body, faulty.body);
  EXPECT_EQ(again.report, faulty.report);
}

TEST(FaultAgent, AGestaltVoteBitAndTheFirstBufferOfAJob) {
  ArmedPool p;
  const JobOutcome golden = p.run(gestalt());
  expectClean(golden);
  const nav::GestaltOutput g = coproc::decodeGestaltResult(golden.result.body);
  const ArmedRun votes = p.runArmed(
      "job=gestalt,target=data,place=stage,stage=path_votes,buffer=merged-goodness,bit=" +
          std::to_string(g.chosen * 8 + 7),
      gestalt());
  EXPECT_NE(votes.body, golden.result.body);
  EXPECT_TRUE(votes.report.applied);
  EXPECT_THAT(votes.report.detail,
              HasSubstr("of path_votes/merged-goodness at byte " + std::to_string(g.chosen)));
  // stage=*, buffer=*: the first buffer the job shows (init's moments).
  EXPECT_EQ(p.runArmed("job=gestalt,target=data,place=stage,bit=0", gestalt()).report,
            (FaultReport{true, "flipped bit 0 of init/moments at byte 0"}));
}

TEST(FaultAgent, ARepeatingBoundaryIsHitAtItsIndexAndAStageNeverReachedIsReported) {
  ArmedPool p;
  const JobOutcome golden = p.run(stereo());
  expectClean(golden);
  const FaultReport row =
      p.runArmed("target=data,place=stage,stage=correlate-row,buffer=costs,index=48,bit=12345",
                 stereo())
          .report;
  EXPECT_TRUE(row.applied);
  EXPECT_THAT(row.detail, HasSubstr(" of correlate-row#48/costs at byte "));
  // A row the job does not have, a stage it does not have: not applied, no effect.
  const ArmedRun past = p.runArmed(
      "target=data,place=stage,stage=correlate-row,buffer=costs,index=100000,bit=1", stereo());
  EXPECT_EQ(past.body, golden.result.body);
  EXPECT_EQ(past.report, (FaultReport{false,
                                      "stage 'correlate-row' reached, but no buffer 'costs' at "
                                      "index 100000 holding a value shown"}));
  const ArmedRun none = p.runArmed("target=data,place=stage,stage=no-such-stage,bit=1", stereo());
  EXPECT_EQ(none.body, golden.result.body);
  EXPECT_EQ(none.report, (FaultReport{false, "stage 'no-such-stage' never reached"}));
}

TEST(FaultAgent, TargetsAppliedElsewhereAreReportedNotAppliedAndChangeNothing) {
  ArmedPool p;
  const JobOutcome golden = p.run(stereo());
  for (const char* text : {"target=register,reg=rsi,function=*,hit=1,bit=2",
                           "target=data,place=input,bit=9", "target=drop"}) {
    const ArmedRun o = p.runArmed(text, stereo());
    EXPECT_EQ(o.body, golden.result.body) << text;
    EXPECT_FALSE(o.report.applied);
    EXPECT_THAT(o.report.detail, HasSubstr("not a worker-side target")) << text;
  }
}

TEST(FaultAgent, APersistentBitLastsUntilTheWorkerRestarts) {
  ArmedPool p(kCoprocFi, ArmedPool::Losses::kByExitStatus);
  const JobOutcome golden = p.run(stereo(true));  // builds and keeps the remap tables
  expectClean(golden);
  // An exponent bit of the centre pixel's source row in a remap table.
  const std::size_t byte = (48 * 160 + 80) * sizeof(float) + 3;
  const ArmedRun first =
      p.runArmed("target=persistent,region=stereo-pipeline/0/rectify/0/right-y,bit=" +
                     std::to_string(byte * 8 + 5),
                 stereo(true));
  EXPECT_NE(first.body, golden.result.body);
  EXPECT_EQ(first.report,
            (FaultReport{true, "flipped bit 5 of stereo-pipeline/0/rectify/0/right-y at byte " +
                                   std::to_string(byte)}));
  // Unarmed, the next job still reads the upset table.
  const JobOutcome second = p.run(stereo(true));
  expectClean(second);
  EXPECT_EQ(second.result.body, first.body);
  EXPECT_FALSE(p.armer.takeReport(0));
  // A crash restarts the worker: the replacement builds its tables afresh.
  p.armer.arm(0, parseFault("target=crash,how=kill"));
  expectRecovered(p.run(stereo(true)), golden.result.body, LossCause::kExited,
                  "killed by signal 9");
  const JobOutcome after = p.run(stereo(true));
  expectClean(after);
  EXPECT_EQ(after.result.body, golden.result.body);
}

TEST(FaultAgent, APersistentBitNeedsPersistentState) {
  ArmedPool p;
  const JobOutcome golden = p.run(gestalt());  // GESTALT keeps nothing between jobs
  const ArmedRun o = p.runArmed("target=persistent,bit=77", gestalt());
  EXPECT_EQ(o.body, golden.result.body);
  EXPECT_FALSE(o.report.applied);
  EXPECT_THAT(o.report.detail, HasSubstr("keeps no persistent state"));
}

// A crash or hang costs the worker (`cause`, `how`); the job, re-sent
// unarmed, comes back right, and the replacement keeps working.
void expectInterruptRecovered(const std::string& fault, LossCause cause, const std::string& how) {
  ArmedPool p(kCoprocFi, ArmedPool::Losses::kByExitStatus);
  const JobOutcome golden = p.run(stereo());
  expectClean(golden);
  const pid_t first = p.pool.pid(0);
  p.armer.arm(0, parseFault(fault));
  expectRecovered(p.run(stereo()), golden.result.body, cause, how);
  EXPECT_EQ(p.pool.losses().at(0).pid, first);
  EXPECT_NE(p.pool.pid(0), first);
  EXPECT_FALSE(p.armer.takeReport(0));  // the worker was lost before it could answer
  const JobOutcome next = p.run(stereo());
  expectClean(next);
  EXPECT_EQ(next.result.body, golden.result.body);
}

TEST(FaultAgent, ASegfaultOnTheJobThreadCostsTheWorkerAndTheJobIsRedone) {
  // Under AddressSanitizer its SEGV handler reports the fault and aborts
  // (signal 6); a plain build dies of the SIGSEGV itself.
#if defined(__SANITIZE_ADDRESS__)
  const char* kSegvEnd = "killed by signal 6";
#else
  const char* kSegvEnd = "killed by signal 11";
#endif
  expectInterruptRecovered("target=crash,how=segv", LossCause::kExited, kSegvEnd);
}

TEST(FaultAgent, AKillAtANamedStageCostsTheWorkerAndTheJobIsRedone) {
  expectInterruptRecovered("target=crash,how=kill,at-stage=filter", LossCause::kExited,
                           "killed by signal 9");
}

TEST(FaultAgent, AStoppedWorkerMissesHeartbeatsAndIsReplaced) {
  expectInterruptRecovered("target=hang,how=stop", LossCause::kHung, "heartbeats unanswered");
}

TEST(FaultAgent, ASpinningJobThreadOverrunsItsDeadlineAndIsReplaced) {
  expectInterruptRecovered("target=hang,how=spin,at-stage=prefilter", LossCause::kDeadline,
                           "deadline");
}

// A stereo job big enough to run for many heartbeats (~0.15 s of CPU here).
JobRequest bigStereo() {
  coproc::StereoJob j = test::stereoJob();
  cv::Mat left(1200, 1600, CV_8UC1), right;
  cv::resize(j.left, left, left.size(), 0, 0, cv::INTER_NEAREST);
  cv::resize(j.right, right, left.size(), 0, 0, cv::INTER_NEAREST);
  j.left = left;
  j.right = right;
  j.models.reset();
  j.params.ndisp = 192;
  j.params.window = 11;
  return {0, JobKind::kStereo, coproc::encode(j), {}};
}

// An arm whose fault the agent does not apply (ptrace's): only its CPU
// budget acts.
const char* kBudgetOnly = "target=drop";

// Heartbeats every 10 ms: a runaway is seen well within the big job.
rh_proc::SupervisionParams fastHeartbeats() {
  rh_proc::SupervisionParams p = quickSupervision();
  p.heartbeat_interval_ms = 10;
  p.heartbeat_misses = 100;
  return p;
}

TEST(FaultAgent, AnArmedJobThatBurnsItsCpuBudgetIsReportedHungAndRedone) {
  ArmedPool p(kCoprocFi, ArmedPool::Losses::kAsThePoolSeesThem, fastHeartbeats(),
              [](int, pid_t pid) { return agentReportsHang(pid); });
  const JobOutcome golden = p.run(bigStereo());
  expectClean(golden);
  // Without a budget the armed job runs to its end.
  EXPECT_EQ(p.runArmed(kBudgetOnly, bigStereo()).body, golden.result.body);
  // With 1 ms of CPU it is a runaway at the first heartbeat, dropped at
  // the next; the re-sent job (unarmed) comes back right.
  p.armer.setRunawayCpu(1);
  p.armer.arm(0, parseFault(kBudgetOnly));
  expectRecovered(p.run(bigStereo()), golden.result.body, LossCause::kHung,
                  "its fault injector reports it hung");
}

TEST(FaultAgent, AJobThatEndsAfterOverrunningItsBudgetTakesItsThreadNameBack) {
  // No hang check: the master never drops the worker for the name.
  ArmedPool p(kCoprocFi, ArmedPool::Losses::kAsThePoolSeesThem, fastHeartbeats());
  p.armer.setRunawayCpu(1);
  const JobOutcome golden = p.run(bigStereo());
  EXPECT_EQ(p.runArmed(kBudgetOnly, bigStereo()).body, golden.result.body);
  // Named hung while it overran, itself again once it ended: the next job
  // is not reported hung.
  EXPECT_FALSE(agentReportsHang(p.pool.pid(0)));
}

TEST(FaultAgent, ACpuBudgetCountsCpuNotWallTime) {
  ArmedPool p(kCoprocFi, ArmedPool::Losses::kAsThePoolSeesThem, fastHeartbeats(),
              [](int, pid_t pid) { return agentReportsHang(pid); });
  p.armer.setRunawayCpu(5);
  // 300 ms asleep: several heartbeats, hardly any CPU.
  const JobRequest sleeper{0, JobKind::kEcho, coproc::encodeEchoJob({300, Bytes{7}}), {}};
  EXPECT_EQ(p.runArmed(kBudgetOnly, sleeper).body, Bytes{7});
}

TEST(FaultAgent, AnInterruptAtAStageNeverReachedDoesNothing) {
  ArmedPool p;
  const JobOutcome golden = p.run(gestalt());
  const ArmedRun o = p.runArmed("target=crash,how=segv,at-stage=filter", gestalt());  // stereo's
  EXPECT_EQ(o.body, golden.result.body);
  EXPECT_EQ(o.report, (FaultReport{false, "stage 'filter' never reached"}));
}

// A bit of the job's frame or of its result's, flipped in transit: the
// receiver's check drops the connection (`cause`, `how`), the pool re-sends
// the job and it comes back right. The armer reports the flip. Frame arms
// need no agent: the same with the flight worker and with ftsim-coproc-fi.
void expectFrameFlipCaught(const std::string& fault, LossCause cause, const std::string& how,
                           const std::string& flipped) {
  for (const std::string& coproc : {kCoproc, kCoprocFi}) {
    SCOPED_TRACE(coproc);
    ArmedPool p(coproc, ArmedPool::Losses::kByExitStatus);
    const JobOutcome golden = p.run(stereo());
    expectClean(golden);
    p.armer.arm(0, parseFault(fault));
    expectRecovered(p.run(stereo()), golden.result.body, cause, how);
    EXPECT_FALSE(p.armer.armed(0));
    const auto r = p.armer.takeReport(0);
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->applied);
    EXPECT_THAT(r->detail, HasSubstr(flipped));
  }
}

TEST(FrameArms, AJobFrameBitIsCaughtByTheWorkersCrc) {
  expectFrameFlipCaught(
      "target=frame,direction=to-worker,bit=" + std::to_string((24 + 100) * 8 + 3),
      LossCause::kExited, "exited with status 3",
      "flipped bit 3 of byte 124 (payload byte 100) of the job frame to the worker");
}

TEST(FrameArms, AResultFrameBitIsCaughtByTheMastersCrc) {
  expectFrameFlipCaught(
      "target=frame,direction=to-master,bit=" + std::to_string((24 + 40) * 8 + 6),
      LossCause::kBadFrame, "payload CRC mismatch",
      "flipped bit 6 of byte 64 (payload byte 40) of the result frame to the master");
}

TEST(FrameArms, AResultHeaderBitFailsTheHeaderCheck) {
  expectFrameFlipCaught("target=frame,direction=to-master,bit=3", LossCause::kBadFrame, "bad magic",
                        "flipped bit 3 of byte 0 (header) of the result frame");
}

TEST(FrameArms, AResultThatNeverArrivesIsReportedNotFlipped) {
  rh_proc::SupervisionParams once = quickSupervision();
  once.min_deadline_ms = 300;
  once.max_attempts = 1;
  ArmedPool p(kCoproc, ArmedPool::Losses::kAsThePoolSeesThem, once);
  p.armer.arm(0, parseFault("target=frame,direction=to-master,bit=0"));
  const JobRequest slow{0, JobKind::kEcho, coproc::encodeEchoJob({5000, Bytes(8, 1)}), {}};
  const JobOutcome o = p.run(slow);  // overruns its deadline: no result ever comes
  EXPECT_FALSE(o.completed);
  ASSERT_EQ(o.losses.size(), 1u);
  EXPECT_EQ(o.losses[0].cause, LossCause::kDeadline);
  EXPECT_FALSE(p.armer.armed(0));
  const auto r = p.armer.takeReport(0);
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->applied);
  EXPECT_THAT(r->detail, HasSubstr("never arrived: nothing flipped"));
  // The arm is spent: the replacement's next result goes through untouched.
  const JobOutcome next = p.run({0, JobKind::kEcho, coproc::encodeEchoJob({0, Bytes(8, 2)}), {}});
  expectClean(next);
  EXPECT_EQ(next.result.body, Bytes(8, 2));
  EXPECT_FALSE(p.armer.takeReport(0));
}

TEST(FlightWorker, RefusesToBeArmedAndTheJobIsRedoneUnarmed) {
  ArmedPool p(kCoproc, ArmedPool::Losses::kByExitStatus);
  const JobOutcome golden = p.run(stereo());
  expectClean(golden);
  p.armer.arm(0, parseFault("target=data,place=stage,stage=filter,buffer=disparity,bit=" +
                            std::to_string(kDisparityBit)));
  // The worker rejects the unexpected message and exits with its protocol code.
  expectRecovered(p.run(stereo()), golden.result.body, LossCause::kExited, "exited with status 3");
  EXPECT_FALSE(p.armer.takeReport(0));
}

// ---- The agent on the wire (a worker listening on TCP) ---------------------

namespace asio = boost::asio;

// A blocking client of a listening worker: frames in, frames out.
class WireClient {
 public:
  explicit WireClient(std::uint16_t port) : socket_(io_) {
    socket_.connect({asio::ip::make_address("127.0.0.1"), port});
  }
  void send(coproc::MessageType type, std::uint64_t job_id, Bytes payload) {
    asio::write(socket_, asio::buffer(coproc::encodeFrame({type, job_id, std::move(payload)})));
  }
  // The next frame other than a heartbeat answer; nullopt at EOF.
  std::optional<coproc::Frame> next() {
    for (;;) {
      coproc::StreamResult r = coproc::takeFrames(buffer_);
      pending_.insert(pending_.end(), r.frames.begin(), r.frames.end());
      if (!pending_.empty()) {
        coproc::Frame f = std::move(pending_.front());
        pending_.erase(pending_.begin());
        return f;
      }
      std::uint8_t chunk[4096];
      boost::system::error_code ec;
      const std::size_t n = socket_.read_some(asio::buffer(chunk), ec);
      if (ec) return std::nullopt;
      buffer_.insert(buffer_.end(), chunk, chunk + n);
    }
  }

 private:
  asio::io_context io_;
  asio::ip::tcp::socket socket_;
  Bytes buffer_;
  std::vector<coproc::Frame> pending_;
};

TEST(FaultAgentOnTheWire, ReportsJustBeforeTheArmedJobsResultWithItsJobId) {
  test::ListeningWorker worker(kCoprocFi, "g4", "wire-token");
  WireClient c(worker.port());
  c.send(coproc::MessageType::kAuth, 0, coproc::encode(coproc::Auth{"wire-token"}));
  ASSERT_EQ(c.next()->type, coproc::MessageType::kAuthResult);
  ASSERT_EQ(c.next()->type, coproc::MessageType::kHello);
  const Bytes job = coproc::encode(coproc::JobMessage{static_cast<std::uint16_t>(JobKind::kStereo),
                                                      coproc::encode(test::stereoJob())});
  c.send(coproc::MessageType::kFaultArm, 41,
         coproc::encode(coproc::FaultArm{"target=data,place=stage,stage=no-such-stage,bit=1"}));
  c.send(coproc::MessageType::kJob, 41, job);
  const auto report = c.next();
  ASSERT_TRUE(report);
  EXPECT_EQ(report->type, coproc::MessageType::kFaultReport);
  EXPECT_EQ(report->job_id, 41u);
  EXPECT_EQ(coproc::decodeFaultReport(report->payload),
            (FaultReport{false, "stage 'no-such-stage' never reached"}));
  const auto result = c.next();
  ASSERT_TRUE(result);
  EXPECT_EQ(result->type, coproc::MessageType::kResult);
  EXPECT_EQ(result->job_id, 41u);
  // An unarmed job: a result and no report; a malformed arm is reported.
  c.send(coproc::MessageType::kJob, 42, job);
  EXPECT_EQ(c.next()->type, coproc::MessageType::kResult);
  c.send(coproc::MessageType::kFaultArm, 43, coproc::encode(coproc::FaultArm{"target=nonsense"}));
  c.send(coproc::MessageType::kJob, 43, job);
  const auto bad = c.next();
  ASSERT_TRUE(bad);
  ASSERT_EQ(bad->type, coproc::MessageType::kFaultReport);
  const FaultReport r = coproc::decodeFaultReport(bad->payload);
  EXPECT_FALSE(r.applied);
  EXPECT_THAT(r.detail, HasSubstr("cannot parse the armed fault"));
}

TEST(FaultAgentOnTheWire, AnArmedJobTheWorkerIsTooBusyToRunIsReportedNotApplied) {
  test::ListeningWorker worker(kCoprocFi, "g4", "wire-token");
  auto connect = [&] {
    auto c = std::make_unique<WireClient>(worker.port());
    c->send(coproc::MessageType::kAuth, 0, coproc::encode(coproc::Auth{"wire-token"}));
    EXPECT_EQ(c->next()->type, coproc::MessageType::kAuthResult);
    EXPECT_EQ(c->next()->type, coproc::MessageType::kHello);
    return c;
  };
  // A master that leaves while its long job still runs…
  auto first = connect();
  first->send(coproc::MessageType::kJob, 1,
              coproc::encode(coproc::JobMessage{static_cast<std::uint16_t>(JobKind::kEcho),
                                                coproc::encodeEchoJob({60000, Bytes(4, 1)})}));
  first.reset();
  // …and the next one arms a job the worker cannot take yet.
  auto second = connect();
  second->send(coproc::MessageType::kFaultArm, 2,
               coproc::encode(coproc::FaultArm{"target=hang,how=spin"}));
  second->send(coproc::MessageType::kJob, 2,
               coproc::encode(coproc::JobMessage{static_cast<std::uint16_t>(JobKind::kEcho),
                                                 coproc::encodeEchoJob({0, Bytes(4, 2)})}));
  const auto report = second->next();
  ASSERT_TRUE(report);
  ASSERT_EQ(report->type, coproc::MessageType::kFaultReport);
  EXPECT_EQ(coproc::decodeFaultReport(report->payload),
            (FaultReport{false, "the worker refused the job: busy: one job at a time"}));
  const auto result = second->next();
  ASSERT_TRUE(result);
  EXPECT_EQ(coproc::decodeResult(result->payload).status, coproc::JobStatus::kRejected);
}

TEST(FaultAgentOnTheWire, AnArmBeforeAuthenticationIsRefused) {
  test::ListeningWorker worker(kCoprocFi, "g4", "wire-token");
  WireClient c(worker.port());
  c.send(coproc::MessageType::kFaultArm, 1,
         coproc::encode(coproc::FaultArm{"target=crash,how=kill"}));
  const auto answer = c.next();
  ASSERT_TRUE(answer);
  ASSERT_EQ(answer->type, coproc::MessageType::kAuthResult);
  const coproc::AuthResult a = coproc::decodeAuthResult(answer->payload);
  EXPECT_FALSE(a.accepted);
  EXPECT_EQ(a.reason, "first message was not auth");
  EXPECT_FALSE(c.next());  // closed
}

}  // namespace
}  // namespace ftsim::fault_injection
