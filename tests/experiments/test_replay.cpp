// Fast-forward (replay.h) against full runs: a faulty traverse served from
// its golden run's pairs and executions must decide exactly what the same
// traverse decides when it renders and runs everything — the same modelled
// records (modelledRecordText), the same injections and the same verdict —
// for faults of every kind the replay has to get right: a changed body
// (master-input, replica input, a master map without EDAC), a worker-side
// upset that must taint its slot (stage buffer, code, crash) and find its
// worker with the full run's history (persistent state), and faults applied
// after the (replayed) run (output, drop). Host times and cache hits
// are printed, not asserted.
//
// Each case is a full and a fast-forwarded traverse of 12 cycles: the suite
// takes about 35 s in Release. Under ASan + UBSan (FTSIM_REPLAY_SANITIZED_ONLY)
// only the cases marked `sanitize` run.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <optional>

#include "ftsim/app/config.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/experiments/fault_run.h"
#include "ftsim/experiments/replay.h"
#include "ftsim/fault_injection/elf_symbols.h"

namespace ftsim::experiments {
namespace {

using namespace fault_injection;  // NOLINT: the faults under test

const std::string kFaultyWorker = FTSIM_BINARY_DIR "/bin/ftsim-coproc-fi";
constexpr int kCycles = 12;

RunInputs inputs() {
  // A stopped worker is noticed after 3 s of host time (as the SEU catalogue).
  const app::Config c =
      app::loadConfig(std::string("configs/throughput.yaml"), {"supervision.heartbeat-misses=12"});
  RunInputs in = app::runInputs(c);
  in.throughput.scenario = "configs/scenarios/pathfinder_17m.yaml";
  in.throughput.cycles = kCycles;
  return in;
}

// A code upset that gives wrong values in this build's worker (as the SEU
// catalogue's code-bit): bit 0 of the first SSE2 arithmetic opcode of
// `function`, at `at`.
Fault codeBitFault(const std::string& function, const std::string& at) {
  const FunctionChoice c = resolveFunction(jobCodeFunctions(kFaultyWorker), function, 0);
  if (!c.function) throw InputError("code-bit: " + c.not_applied);
  const auto bits = arithmeticOpcodeBits(functionCode(kFaultyWorker, *c.function));
  if (bits.empty()) throw InputError("code-bit: " + function + " has no arithmetic opcode");
  return parseFault(at + ",target=code,function=" + function + ",bit=" + std::to_string(bits[0]));
}

double secondsOf(const std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string statsText(const ReplayStats& s) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "pairs %llu/%llu served, executions %llu/%llu (%llu tainted)",
                static_cast<unsigned long long>(s.pair_hits),
                static_cast<unsigned long long>(s.pair_hits + s.pair_misses),
                static_cast<unsigned long long>(s.execution_hits),
                static_cast<unsigned long long>(s.execution_hits + s.execution_misses),
                static_cast<unsigned long long>(s.tainted));
  return buf;
}

// Everything the verdict says, as text (host-dependent loss details left
// out: a pid, exited-or-EOF). It includes every injection's reference
// digest: looked up from the golden executions when fast-forwarding,
// computed in-process in the full run.
std::string verdictText(const FaultRunResult& r) {
  std::string out;
  const RunVerdict& v = r.verdict;
  for (const int n : v.counts) out += std::to_string(n) + " ";
  out += "\n";
  for (const FaultVerdict& f : v.faults) {
    const Injection& in = f.injection;
    out += format(in.fault) + " -> " + std::string(toString(f.outcome)) + " status " +
           std::string(detail::enumName(in.status)) + " '" + in.detail + "' at " +
           std::to_string(in.record) + "/" + std::to_string(in.job) + " slot " +
           std::to_string(in.slot) + " ref " + (in.reference ? in.reference->hex() : "none");
    if (f.replica)
      out += " replica " + std::to_string(f.replica->execution) + "@" +
             std::to_string(f.replica->slot) + " " + std::string(toString(f.replica->outcome));
    if (f.job) out += " job " + std::string(toString(*f.job));
    out += "\n";
  }
  for (const JobVerdict& j : v.jobs) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "job %d/%d cycle %d kind %d %s arc %d recovery %.17g |",
                  j.record, j.job, j.cycle, static_cast<int>(j.kind), j.decisions.c_str(),
                  j.arc_as_golden ? 1 : 0, j.recovery_s);
    out += buf + std::string(toString(j.outcome));
    for (const ReplicaVerdict& x : j.replicas)
      out += " " + std::to_string(x.execution) + "@" + std::to_string(x.slot) + ":" +
             std::string(toString(x.outcome));
    out += "\n";
  }
  const NavigationVerdict& n = v.navigation;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "nav %d %d arcs %d/%d state %d/%d/%d hazards %u %u end %d %d dist %.17g %.17g "
                "dev %.17g lost %.17g mission %.17g %.17g\n",
                n.cycles, n.golden_cycles, n.first_arc_difference, n.arcs_differing,
                n.first_state_difference, n.state_cycles_differing, n.reconverged_at, n.hazards,
                n.golden_hazards, static_cast<int>(n.end), static_cast<int>(n.golden_end),
                n.final_distance, n.golden_final_distance, n.max_path_deviation, n.time_lost_s,
                n.mission_s, n.golden_mission_s);
  out += buf;
  const rh_proc::TraverseSummary& s = r.summary;
  std::snprintf(buf, sizeof buf, "summary %d %d %.17g %.17g %.17g %u\n", static_cast<int>(s.end),
                s.cycles, s.path_length, s.final_distance, s.final_estimated_distance, s.hazards);
  out += buf;
  return out;
}

struct Case {
  std::string name;
  std::string architecture;
  std::vector<std::string> faults;         ///< `ftsim inject --fault` texts
  std::optional<std::string> code_bit_at;  ///< a code upset of triangulate at this job
  bool edac = true;
  bool sanitize = false;  ///< also run under ASan + UBSan
  /// Every execution is served: the faults are applied after the run
  /// (output, drop) and the traverse stays on the golden path.
  bool runs_nothing = false;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::vector<Case> allCases() {
  const std::string m = "master-only-rad750-133", s = "simplex-g4", t = "dmr-temporal-g4";
  return {
      {"master_only_map_edac_off", m, {"cycle=2,target=master-map,bit=3000011"}, {}, false, true},
      {"master_only_master_input_and_data_input",
       m,
       {"cycle=3,job=stereo,target=master-input,bit=1050631",
        "cycle=1,job=stereo,replica=0,target=data,place=input,bit=1050631"},
       {}},
      {"simplex_input_and_stage",
       s,
       {"cycle=1,job=stereo,replica=0,target=data,place=input,bit=1050631",
        "cycle=5,job=stereo,replica=0,target=data,place=stage,stage=filter,buffer=disparity,"
        "bit=526349"},
       {},
       true,
       true},
      {"simplex_output_then_drop",
       s,
       {"cycle=3,job=gestalt,replica=0,target=data,place=output,bit=90001",
        "cycle=7,job=stereo,replica=0,target=drop"},
       {},
       true,
       false,
       true},
      {"simplex_crash", s, {"cycle=4,job=gestalt,replica=0,target=crash,how=segv"}, {}},
      {"simplex_code_persists", s, {}, "cycle=6,job=stereo,replica=0"},
      {"dmr_temporal_stage_retried_and_scrubbed",
       t,
       {"cycle=2,job=stereo,replica=1,target=data,place=stage,stage=filter,buffer=disparity,"
        "bit=526349"},
       {},
       true,
       true},
      {"dmr_temporal_code_fools_both", t, {}, "cycle=5,job=stereo,replica=0"},
      // The regions a persistent upset can hit exist once the worker has run
      // a stereo job: its served history is run before the arm.
      {"dmr_temporal_persistent_after_served_cycles",
       t,
       {"cycle=4,job=stereo,replica=0,target=persistent,region=*,bit=777777"},
       {}},
      {"dmr_temporal_crash_master_input_map",
       t,
       {"cycle=1,job=stereo,replica=0,target=crash,how=segv,at-stage=correlate-row",
        "cycle=4,job=gestalt,target=master-input,bit=1234567",
        "cycle=8,target=master-map,bit=3000011"},
       {},
       false},
  };
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (Case& c : allCases()) {
#ifdef FTSIM_REPLAY_SANITIZED_ONLY
    if (!c.sanitize) continue;
#endif
    out.push_back(std::move(c));
  }
  return out;
}

class FastForward : public ::testing::TestWithParam<Case> {};

TEST_P(FastForward, EqualsTheFullRun) {
  const Case& c = GetParam();
  const RunInputs in = inputs();
  const ArchitectureParams& arch = architectureNamed(in, c.architecture);
  InjectParams inject;
  inject.edac = c.edac;
  inject.coproc_fi_path = kFaultyWorker;
  std::vector<Fault> faults;
  for (const std::string& f : c.faults) faults.push_back(parseFault(f));
  if (c.code_bit_at) faults.push_back(codeBitFault("ftsim::vision::triangulate", *c.code_bit_at));

  auto t0 = std::chrono::steady_clock::now();
  goldenRun(arch, in);
  const double golden_s = secondsOf(t0);
  t0 = std::chrono::steady_clock::now();
  const FaultRunResult full = runWithFaults(arch, in, faults, inject, {}, {.fast_forward = false});
  const double full_s = secondsOf(t0);
  t0 = std::chrono::steady_clock::now();
  const FaultRunResult fast = runWithFaults(arch, in, faults, inject, {}, {.fast_forward = true});
  const double fast_s = secondsOf(t0);
  std::printf(
      "[ replay ] %s: golden %.2f s (0: an earlier test ran it), full %.2f s, fast-forward %.2f s; "
      "%s\n",
      c.name.c_str(), golden_s, full_s, fast_s, statsText(fast.replay).c_str());

  ASSERT_EQ(full.records.size(), fast.records.size());
  EXPECT_EQ(modelledRecordText(full.records), modelledRecordText(fast.records));
  EXPECT_EQ(verdictText(full), verdictText(fast));
  // The full run replayed nothing; the fast one was served the cycles
  // before the fault and really ran what the fault reached (or, for faults
  // applied after the run on the golden path, nothing at all).
  EXPECT_EQ(full.replay.execution_hits + full.replay.pair_hits, 0u);
  if (c.runs_nothing) {
    EXPECT_EQ(fast.replay.execution_misses, 0u);
  } else {
    EXPECT_GT(fast.replay.execution_misses, 0u);
  }
  EXPECT_GT(fast.replay.execution_hits, 0u);
  EXPECT_GT(fast.replay.pair_hits, 0u);
  // Every fault was reached: none of these cases is vacuous.
  for (const Injection& i : fast.injections)
    EXPECT_NE(i.status, InjectionStatus::kNotReached) << format(i.fault);
}

std::string caseName(const ::testing::TestParamInfo<Case>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(Replay, FastForward, ::testing::ValuesIn(cases()), caseName);

class FaultFree : public ::testing::TestWithParam<std::string> {};

TEST_P(FaultFree, ReplayedRunEqualsGoldenAndRunsNothing) {
  const RunInputs in = inputs();
  const ArchitectureParams& arch = architectureNamed(in, GetParam());
  InjectParams inject;
  inject.coproc_fi_path = kFaultyWorker;
  auto t0 = std::chrono::steady_clock::now();
  const GoldenRun& golden = goldenRun(arch, in);
  const double golden_s = secondsOf(t0);
  t0 = std::chrono::steady_clock::now();
  const FaultRunResult r = runWithFaults(arch, in, {}, inject);
  const double replay_s = secondsOf(t0);
  const ReplayCache& cache = *golden.replay;
  std::printf(
      "[ replay ] %s fault-free: golden %.2f s (0: an earlier test ran it; pairs %llu served, %llu "
      "rendered), "
      "replayed %.2f s; %s; cache: %zu pairs %.1f MiB, %zu executions %.1f MiB\n",
      GetParam().c_str(), golden_s, static_cast<unsigned long long>(golden.pairs.pair_hits),
      static_cast<unsigned long long>(golden.pairs.pair_misses), replay_s,
      statsText(r.replay).c_str(), cache.pairs().size(),
      static_cast<double>(cache.pairs().bytes()) / (1 << 20), cache.executions(),
      static_cast<double>(cache.bytes()) / (1 << 20));

  EXPECT_EQ(modelledRecordText(r.records), modelledRecordText(golden.records));
  EXPECT_EQ(r.summary.end, golden.summary.end);
  EXPECT_EQ(r.summary.cycles, golden.summary.cycles);
  EXPECT_EQ(r.verdict.navigation.arcs_differing, 0);
  EXPECT_EQ(r.verdict.navigation.state_cycles_differing, 0);
  // Nothing rendered, nothing run: every pair and execution was the golden run's.
  EXPECT_EQ(r.replay.pair_misses, 0u);
  EXPECT_EQ(r.replay.execution_misses, 0u);
  EXPECT_GT(r.replay.pair_hits, 0u);
  EXPECT_GT(r.replay.execution_hits, 0u);
  EXPECT_GE(cache.pairs().size(), static_cast<std::size_t>(golden.summary.cycles));
}

INSTANTIATE_TEST_SUITE_P(Replay, FaultFree,
                         ::testing::Values("master-only-rad750-133", "simplex-g4",
                                           "dmr-temporal-g4"),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (char& ch : s)
                             if (ch == '-') ch = '_';
                           return s;
                         });

// Unit checks of the cache and the runner on a scripted inner runner.
class ScriptedRunner : public rh_proc::ReplicaRunner {
 public:
  std::vector<rh_proc::Execution> runOnCoprocessors(
      coproc::JobKind kind, std::vector<rh_proc::ReplicaRequest> replicas) override {
    std::vector<rh_proc::Execution> out;
    for (const rh_proc::ReplicaRequest& r : replicas) {
      ++dispatched;
      log.emplace_back(r.slot, r.body.bytes());
      rh_proc::Execution e;
      e.slot = r.slot;
      e.replica = r.replica;
      e.round = r.round;
      e.processor = "g4";
      e.bytes_in = r.body.bytes().size();
      e.attempts = 1;
      e.host_ms = 5;
      e.completed = !reject;
      e.rejected = reject;
      if (e.completed) {
        e.result = r.body.bytes();  // an echo
        e.result.push_back(static_cast<std::uint8_t>(kind));
        rh_proc::describeResult(kind, e);
      }
      out.push_back(std::move(e));
    }
    return out;
  }
  rh_proc::Execution runOnMaster(coproc::JobKind kind, const rh_proc::JobBody& body) override {
    ++on_master;
    rh_proc::Execution e;
    e.processor = "rad750";
    e.bytes_in = body.bytes().size();
    e.completed = true;
    e.result = body.bytes();
    rh_proc::describeResult(kind, e);
    return e;
  }
  int coprocessors() const override { return 2; }
  void restartCoprocessor(int) override { ++restarts; }

  int dispatched = 0, on_master = 0, restarts = 0;
  bool reject = false;
  std::vector<std::pair<int, coproc::Bytes>> log;  ///< (slot, body) of every dispatch
};

std::vector<rh_proc::ReplicaRequest> requests(const rh_proc::JobBody& body,
                                              std::initializer_list<int> slots) {
  std::vector<rh_proc::ReplicaRequest> r;
  int i = 0;
  for (const int s : slots) r.push_back({s, i++, 0, body});
  return r;
}

TEST(ReplayRunner, ServesRecordedExecutionsAndRunsTaintedSlotsUntilRestart) {
  ReplayCache cache;
  ScriptedRunner real;
  const rh_proc::JobBody body(coproc::Bytes{1, 2, 3, 4});
  const rh_proc::JobBody other(coproc::Bytes{9, 9});
  const rh_proc::JobBody unseen(coproc::Bytes{5});
  const coproc::JobKind stereo = coproc::JobKind::kStereo, gestalt = coproc::JobKind::kGestalt;
  std::vector<rh_proc::Execution> recorded;
  {
    RecordingRunner rec(real, cache);
    recorded = rec.runOnCoprocessors(stereo, requests(body, {0, 1}));
    rec.runOnCoprocessors(gestalt, requests(other, {0}));
    rec.runOnMaster(stereo, body);
  }
  EXPECT_EQ(real.dispatched, 3);
  EXPECT_EQ(cache.executions(), 3u);  // one per (kind, place, body)

  ReplayRunner replay(real, cache, {"g4", "g4"}, "rad750");
  std::vector<rh_proc::Execution> got = replay.runOnCoprocessors(stereo, requests(body, {0, 1}));
  EXPECT_EQ(real.dispatched, 3);  // nothing dispatched
  ASSERT_EQ(got.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const rh_proc::Execution& a = recorded[i];
    const rh_proc::Execution& b = got[i];
    EXPECT_EQ(b.slot, a.slot);
    EXPECT_EQ(b.replica, a.replica);
    EXPECT_EQ(b.processor, a.processor);
    EXPECT_EQ(b.completed, a.completed);
    EXPECT_EQ(b.rejected, a.rejected);
    EXPECT_EQ(b.bytes_in, a.bytes_in);
    EXPECT_EQ(b.bytes_out, a.bytes_out);
    EXPECT_EQ(b.result, a.result);
    EXPECT_EQ(b.digest, a.digest);
    EXPECT_EQ(b.work_known, a.work_known);
    EXPECT_EQ(b.attempts, a.attempts);
    EXPECT_TRUE(b.losses.empty());
    EXPECT_EQ(b.host_ms, 0);
  }
  replay.runOnCoprocessors(gestalt, requests(other, {0}));
  // A body the golden run never ran: really run (and not recorded).
  replay.runOnCoprocessors(stereo, requests(unseen, {1}));
  EXPECT_EQ(real.dispatched, 4);
  EXPECT_EQ(cache.executions(), 3u);
  // A master execution is served from the master's record.
  const rh_proc::Execution m = replay.runOnMaster(stereo, body);
  EXPECT_EQ(real.on_master, 1);
  EXPECT_EQ(m.slot, -1);
  EXPECT_EQ(m.processor, "rad750");
  EXPECT_EQ(m.attempts, 0);

  // Tainting slot 0 first gives its worker the history it had in the full
  // run: the two jobs served to it, in order.
  real.log.clear();
  replay.taint(0);
  ASSERT_EQ(real.log.size(), 2u);
  EXPECT_EQ(real.log[0], std::make_pair(0, body.bytes()));
  EXPECT_EQ(real.log[1], std::make_pair(0, other.bytes()));
  EXPECT_EQ(replay.stats().caught_up, 2u);
  // Then a tainted slot runs, the clean one is served, in one call; until
  // the tainted slot is restarted.
  got = replay.runOnCoprocessors(stereo, requests(body, {0, 1}));
  EXPECT_EQ(real.dispatched, 7);
  EXPECT_EQ(got[0].host_ms, 5);  // the real one
  EXPECT_EQ(got[1].host_ms, 0);
  EXPECT_EQ(got[0].digest, got[1].digest);
  replay.runOnCoprocessors(stereo, requests(body, {0}));
  EXPECT_EQ(real.dispatched, 8);
  replay.taint(0);  // tainted already: nothing owed
  EXPECT_EQ(real.dispatched, 8);
  replay.restartCoprocessor(0);
  EXPECT_EQ(real.restarts, 1);
  EXPECT_FALSE(replay.tainted(0));
  replay.runOnCoprocessors(stereo, requests(body, {0}));
  EXPECT_EQ(real.dispatched, 8);
  EXPECT_EQ(replay.stats().tainted, 2u);
  EXPECT_EQ(replay.stats().execution_hits, 6u);  // 2 + 1 + master + 1 + 1
  EXPECT_EQ(replay.stats().execution_misses, 3u);
  // After the restart, slot 0 owes only what was served since.
  real.log.clear();
  replay.taint(0);
  EXPECT_EQ(real.log.size(), 1u);
}

TEST(ReplayCache, KeepsOnlyCleanExecutions) {
  ReplayCache cache;
  ScriptedRunner real;
  real.reject = true;
  RecordingRunner rec(real, cache);
  const rh_proc::JobBody body(coproc::Bytes{1, 2, 3});
  rec.runOnCoprocessors(coproc::JobKind::kGestalt, requests(body, {0}));
  EXPECT_EQ(cache.executions(), 0u);  // rejected

  rh_proc::Execution lost;
  lost.completed = true;
  lost.result = {7};
  lost.losses.push_back({0, 1, rh_proc::LossCause::kExited, "exited"});
  EXPECT_FALSE(cache.record(coproc::JobKind::kGestalt, ExecutedOn::kCoprocessor,
                            voter::digest(body.bytes()), lost));
  EXPECT_EQ(cache.executions(), 0u);
  EXPECT_FALSE(cache.referenceDigest(coproc::JobKind::kGestalt, body.bytes()));

  real.reject = false;
  rec.runOnCoprocessors(coproc::JobKind::kGestalt, requests(body, {0}));
  ASSERT_EQ(cache.executions(), 1u);
  // Kind is part of the key.
  EXPECT_FALSE(cache.referenceDigest(coproc::JobKind::kStereo, body.bytes()));
  const auto ref = cache.referenceDigest(coproc::JobKind::kGestalt, body.bytes());
  ASSERT_TRUE(ref);
  coproc::Bytes expected = body.bytes();
  expected.push_back(static_cast<std::uint8_t>(coproc::JobKind::kGestalt));
  EXPECT_EQ(*ref, voter::digest(expected));
}

// A scripted world: counts renders, and a truth whose pose the test moves.
class CountingCamera : public rh_proc::CameraPort, public rh_proc::GroundTruthPort {
 public:
  rh_proc::AcquiredPair acquire(const std::string&, std::uint64_t frame) override {
    ++renders;
    rh_proc::AcquiredPair p;
    p.left = cv::Mat(4, 4, CV_8UC1, cv::Scalar(static_cast<double>(frame % 200)));
    p.right = cv::Mat(4, 4, CV_8UC1, cv::Scalar(static_cast<double>(renders)));
    return p;
  }
  rh_proc::TruthReport truth() const override {
    rh_proc::TruthReport t;
    t.true_pose = pose;
    return t;
  }
  vision::Pose pose;
  int renders = 0;
};

TEST(ReplayCameraPort, ServesPairsByCameraFrameAndExactPose) {
  CountingCamera world;
  PairCache pairs;
  ReplayCameraPort recording(world, world, pairs, &pairs);
  world.pose.x = 1.0;
  const rh_proc::AcquiredPair first = recording.acquire("front-haz", 3);
  EXPECT_EQ(world.renders, 1);
  EXPECT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs.bytes(), 32u);

  ReplayCameraPort replay(world, world, pairs);
  rh_proc::AcquiredPair again = replay.acquire("front-haz", 3);
  EXPECT_EQ(world.renders, 1);
  EXPECT_EQ(cv::norm(again.right, first.right, cv::NORM_INF), 0);
  again.right.setTo(cv::Scalar(99));  // the caller's copy: the cache keeps its own
  EXPECT_EQ(cv::norm(replay.acquire("front-haz", 3).right, first.right, cv::NORM_INF), 0);
  EXPECT_EQ(replay.hits(), 2u);

  // Another frame, another camera, a pose one ulp away: rendered.
  replay.acquire("front-haz", 4);
  replay.acquire("rear-haz", 3);
  world.pose.x = std::nextafter(1.0, 2.0);
  replay.acquire("front-haz", 3);
  EXPECT_EQ(world.renders, 4);
  EXPECT_EQ(replay.misses(), 3u);
  EXPECT_EQ(pairs.size(), 1u);  // a replaying port keeps nothing
}

}  // namespace
}  // namespace ftsim::experiments
