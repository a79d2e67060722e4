#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <set>

#include "ftsim/base/errors.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/fault_injection/draw.h"
#include "ftsim/nav/gestalt.h"
#include "ftsim/vision/stereo.h"

namespace ftsim::fault_injection {
namespace {

using coproc::JobKind;
using timing::Tick;
using T = FaultTarget;

constexpr const char* kProcessors = "configs/processors";

ScheduledExecution exec(int slot, int cycle, JobKind job, int job_index, int replica, double start,
                        double end) {
  return {slot, cycle, job, job_index, replica, Tick::fromSeconds(start), Tick::fromSeconds(end)};
}

// Two cycles on a master and two co-processors, with idle spells between
// the jobs and after the last (a retry on slot 1 ends at 50 s).
std::vector<ScheduledExecution> schedule() {
  return {
      exec(0, 0, JobKind::kStereo, 0, 0, 0, 10),   exec(1, 0, JobKind::kStereo, 0, 1, 0, 10),
      exec(-1, 0, JobKind::kStereo, 1, 0, 10, 12),  // the rear pair, on the master
      exec(0, 0, JobKind::kGestalt, 0, 0, 14, 20), exec(1, 0, JobKind::kGestalt, 0, 1, 14, 20),
      exec(0, 1, JobKind::kStereo, 0, 0, 30, 40),  exec(1, 1, JobKind::kStereo, 0, 1, 30, 45),
      exec(1, 1, JobKind::kStereo, 0, 2, 46, 50),
  };
}

DrawInput input(std::uint64_t seed = 3) {
  DrawInput in;
  in.arrivals.env = loadEnvironment("mars-surface");
  in.arrivals.acceleration = 5e6;  // ~2000 upsets of a PPC750 in 70 s
  in.arrivals.seed = seed;
  in.arrivals.horizon = Tick::fromSeconds(70);
  in.master = loadSusceptibility(kProcessors, "rad750-133");
  in.coprocessors = {loadSusceptibility(kProcessors, "ppc750-400"),
                     loadSusceptibility(kProcessors, "g4-7455-1000")};
  in.reference = loadReference(kProcessors, in.arrivals.env);
  in.schedule = schedule();
  // Far more than a real master holds, so that a few hundred upsets land.
  in.master_state = {40'000'000, 4'000'000, 16'000'000};
  return in;
}

const ScheduledExecution* running(const std::vector<ScheduledExecution>& s, int slot, Tick t) {
  const ScheduledExecution* best = nullptr;
  for (const auto& e : s)
    if ((slot < 0 || e.slot == slot) && e.start <= t && t < e.end &&
        (!best || e.start < best->start))
      best = &e;
  return best;
}

const ScheduledExecution* nextAfter(const std::vector<ScheduledExecution>& s, int slot, Tick t) {
  const ScheduledExecution* best = nullptr;
  for (const auto& e : s)
    if (e.slot == slot && e.start > t && (!best || e.start < best->start)) best = &e;
  return best;
}

void expectOn(const Fault& f, const ScheduledExecution& e) {
  EXPECT_EQ(f.cycle, e.cycle);
  EXPECT_EQ(f.job, e.job);
  EXPECT_EQ(f.job_index, e.job_index);
  EXPECT_EQ(f.replica, e.replica);
}

HitCategory categoryOf(T t) {
  switch (t) {
    case T::kRegister:
      return HitCategory::kRegister;
    case T::kData:
      return HitCategory::kWorkingData;
    case T::kCode:
      return HitCategory::kCode;
    case T::kPersistent:
      return HitCategory::kPersistent;
    case T::kFrame:
      return HitCategory::kLink;
    default:
      return HitCategory::kInterrupt;
  }
}

std::set<std::pair<std::string, std::string>> stageBuffers(JobKind job) {
  namespace ss = vision::stereo_stage;
  namespace gs = nav::gestalt_stage;
  using P = std::pair<std::string, std::string>;
  if (job == JobKind::kStereo)
    return {P(ss::kRectify, ss::kLeft),         P(ss::kRectify, ss::kRight),
            P(ss::kPrefilter, ss::kLeft),       P(ss::kPrefilter, ss::kRight),
            P(ss::kPreprocess, ss::kLeft),      P(ss::kPreprocess, ss::kRight),
            P(ss::kCorrelateRow, ss::kCosts),   P(ss::kCorrelateRow, ss::kLeftDisparity),
            P(ss::kFilter, ss::kDisparity),     P(ss::kFilter, ss::kStatus),
            P(ss::kBlobFilter, ss::kDisparity), P(ss::kBlobFilter, ss::kStatus),
            P(ss::kTriangulate, ss::kPoints)};
  return {P(gs::kInit, gs::kMoments),
          P(gs::kAddToGrid, gs::kMoments),
          P(gs::kAddToGrid, gs::kIdle),
          P(gs::kTraversability, gs::kGoodness),
          P(gs::kTraversability, gs::kCertainty),
          P(gs::kTraversability, gs::kUnknown),
          P(gs::kPathVotes, gs::kHazardGoodness),
          P(gs::kPathVotes, gs::kHazardCertainty),
          P(gs::kPathVotes, gs::kWaypointGoodness),
          P(gs::kPathVotes, gs::kWaypointCertainty),
          P(gs::kPathVotes, gs::kMergedGoodness),
          P(gs::kPathVotes, gs::kMergedCertainty),
          P(gs::kPathVotes, gs::kVetoed)};
}

int registerWidth(const std::string& reg) {
  if (reg == "eflags") return 32;
  if (reg.starts_with("xmm")) return 128;
  static const std::set<std::string> k64{"rax", "rbx", "rcx", "rdx", "rsi", "rdi",
                                         "rbp", "rsp", "rip", "r8",  "r9",  "r10",
                                         "r11", "r12", "r13", "r14", "r15"};
  return k64.count(reg) ? 64 : 0;
}

TEST(Draw, CoprocessorHitsLandOnTheScheduleAsDocumented) {
  const DrawInput in = input();
  const std::vector<DrawnFault> faults = drawFaults(in);
  ASSERT_GT(faults.size(), 5000u);
  std::map<std::string, int> seen;  // outcome kinds, all of which must occur
  Tick last;
  for (const DrawnFault& d : faults) {
    const Fault& f = d.fault;
    SCOPED_TRACE(format(f) + " | " + d.why);
    EXPECT_GE(f.time, last);  // arrival order
    last = f.time;
    EXPECT_LT(f.time, in.arrivals.horizon);
    EXPECT_FALSE(validate(f));
    EXPECT_EQ(parseFault(format(f)), f);
    if (d.device == 0) continue;
    ASSERT_TRUE(d.device == 1 || d.device == 2);
    const int slot = d.device - 1;
    EXPECT_FALSE(hitsMaster(f.target));
    if (const ScheduledExecution* e = running(in.schedule, slot, f.time)) {
      EXPECT_FALSE(d.idle);
      expectOn(f, *e);
      ++seen["busy-" + std::string(detail::enumName(f.target))];
      if (f.target == T::kRegister) {
        const double progress = (f.time - e->start).seconds() / (e->end - e->start).seconds();
        EXPECT_EQ(f.hit, 1 + static_cast<std::uint64_t>(progress * kRegisterHitSpan));
      }
    } else if (f.target == T::kRegister || f.target == T::kData || f.target == T::kFrame) {
      EXPECT_TRUE(d.idle);
      ++seen["idle-masked"];
    } else if (const ScheduledExecution* n = nextAfter(in.schedule, slot, f.time)) {
      EXPECT_FALSE(d.idle);
      expectOn(f, *n);
      EXPECT_NE(d.why.find("persists into the next execution"), std::string::npos);
      ++seen["idle-persists"];
    } else {
      EXPECT_TRUE(d.idle);
      ++seen["idle-after-the-last"];
    }
    switch (f.target) {
      case T::kRegister:
        EXPECT_GT(registerWidth(f.reg), 0);
        EXPECT_LT(f.bit, static_cast<std::uint64_t>(registerWidth(f.reg)));
        EXPECT_EQ(f.function, "*");
        EXPECT_GE(f.hit, 1u);
        EXPECT_LE(f.hit, kRegisterHitSpan);
        break;
      case T::kData:
        if (f.place == DataPlace::kStage) {
          EXPECT_EQ(stageBuffers(f.job).count({f.stage, f.buffer}), 1u);
        }
        ++seen["place-" + std::string(detail::enumName(f.place))];
        break;
      case T::kCrash:
      case T::kHang:
        ++seen["how-" + std::string(detail::enumName(f.how))];
        break;
      default:
        break;
    }
  }
  for (const char* k :
       {"busy-register", "busy-data", "busy-code", "busy-persistent", "busy-frame", "busy-crash",
        "busy-hang", "idle-masked", "idle-persists", "idle-after-the-last", "place-input",
        "place-stage", "place-output", "how-segv", "how-kill", "how-stop", "how-spin"})
    EXPECT_GT(seen[k], 0) << k;
}

TEST(Draw, CategoriesFollowThePartsWeights) {
  const DrawInput in = input();
  const std::vector<DrawnFault> faults = drawFaults(in);
  for (int slot = 0; slot < 2; ++slot) {
    SCOPED_TRACE(slot);
    CategoryArray count{};
    double n = 0;
    for (const auto& d : faults)
      if (d.device == slot + 1) {
        count[static_cast<std::size_t>(categoryOf(d.fault.target))] += 1;
        n += 1;
      }
    const CategoryArray w = categoryWeights(in.coprocessors[static_cast<std::size_t>(slot)]);
    for (std::size_t c = 0; c < kHitCategoryCount; ++c)
      EXPECT_NEAR(count[c] / n, w[c], 4 * std::sqrt(w[c] * (1 - w[c]) / n) + 1e-9) << c;
    // The count itself is Poisson around the part's rate.
    const double expected =
        expectedCount(deviceRates(in)[static_cast<std::size_t>(slot + 1)], in.arrivals);
    EXPECT_NEAR(n, expected, 4 * std::sqrt(expected));
  }
}

TEST(Draw, MasterHitsLandOnItsStateAtTheNextCycleOrOnTheJobInFlight) {
  const DrawInput in = input();
  int map = 0, pose = 0, input_hits = 0, masked = 0, n = 0;
  for (const DrawnFault& d : drawFaults(in)) {
    if (d.device != 0) continue;
    ++n;
    const Fault& f = d.fault;
    SCOPED_TRACE(format(f) + " | " + d.why);
    ASSERT_TRUE(hitsMaster(f.target));
    if (f.target == T::kMasterInput) {
      if (const ScheduledExecution* e = running(in.schedule, -1, f.time)) {
        EXPECT_FALSE(d.idle);
        EXPECT_EQ(f.cycle, e->cycle);
        EXPECT_EQ(f.job, e->job);
        EXPECT_EQ(f.job_index, e->job_index);
        ++input_hits;
      } else {
        EXPECT_TRUE(d.idle);
        ++masked;
      }
      continue;
    }
    (f.target == T::kMasterMap ? map : pose) += 1;
    // Cycle 0 starts at 0 s, cycle 1 at 30 s; nothing starts after.
    if (f.time == Tick()) {
      EXPECT_EQ(f.cycle, 0);
    } else if (f.time <= Tick::fromSeconds(30)) {
      EXPECT_FALSE(d.idle);
      EXPECT_EQ(f.cycle, 1);
    } else {
      EXPECT_TRUE(d.idle);
      EXPECT_EQ(f.cycle, 1);  // the cycle in progress
      ++masked;
    }
  }
  // Map, pose and buffer in proportion to their bytes (40 : 4 : 16 MB).
  EXPECT_GT(n, 100);
  EXPECT_GT(masked, 0);
  EXPECT_GT(map, 4 * pose);
  EXPECT_GT(pose, 0);
  EXPECT_GT(input_hits, 0);
  const double rate = deviceRates(in)[0];
  EXPECT_DOUBLE_EQ(rate, 1.6e-10 / 86400 * 8 * 60e6);
  EXPECT_NEAR(n, expectedCount(rate, in.arrivals), 4 * std::sqrt(expectedCount(rate, in.arrivals)));
}

TEST(Draw, TheSeedDecidesAndSlotsAreIndependent) {
  const std::vector<DrawnFault> a = drawFaults(input(3));
  EXPECT_EQ(a, drawFaults(input(3)));
  EXPECT_NE(a, drawFaults(input(4)));
  // Slot 1's schedule and part change; slot 0's faults do not.
  DrawInput other = input(3);
  other.schedule.pop_back();
  other.coprocessors[1] = loadSusceptibility(kProcessors, "g4-7400-500");
  const auto of = [](const std::vector<DrawnFault>& all, int device) {
    std::vector<DrawnFault> out;
    for (const auto& d : all)
      if (d.device == device) out.push_back(d);
    return out;
  };
  EXPECT_EQ(of(a, 1), of(drawFaults(other), 1));
  EXPECT_NE(of(a, 2), of(drawFaults(other), 2));
}

TEST(Draw, ABadScheduleIsRejected) {
  DrawInput in = input();
  in.schedule.push_back(exec(2, 1, JobKind::kStereo, 0, 0, 50, 60));
  try {
    drawFaults(in);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("schedule[8]: slot = 2"), std::string::npos) << e.what();
  }
  in.schedule.back() = exec(1, 1, JobKind::kStereo, 0, 0, 60, 50);
  EXPECT_THROW(drawFaults(in), InputError);
}

}  // namespace
}  // namespace ftsim::fault_injection

namespace ftsim::fault_injection {
namespace {

// Job-level draws: one upset, always on a live execution, devices weighted
// by rate × busy time (the master by its I/O buffer's bits alone).
TEST(LiveDraw, ExposureIsRateTimesBusyTimeWithTheMastersIoBitsOnly) {
  const DrawInput in = input();
  const std::vector<double> rates = deviceRates(in);
  const std::vector<double> live = liveExposure(in);
  ASSERT_EQ(live.size(), 3u);
  // Slot 0 is busy 10 + 6 + 10 s; slot 1 10 + 6 + 15 + 4 s; a job is in
  // flight on any device over [0, 12) + [14, 20) + [30, 45) + [46, 50): 37 s.
  EXPECT_NEAR(live[1], rates[1] * 26, 1e-12 * rates[1] * 26);
  EXPECT_NEAR(live[2], rates[2] * 35, 1e-12 * rates[2] * 35);
  const double io = perBitRate(in.master, in.arrivals.env, in.reference) * 8.0 * 16'000'000;
  EXPECT_NEAR(live[0], io * 37, 1e-12 * io * 37);
  EXPECT_LT(live[0], rates[0] * 37);  // the map and pose are not job-level targets
}

TEST(LiveDraw, LandsOnLiveExecutionsInProportionToExposure) {
  const DrawInput in = input();
  const std::vector<double> live = liveExposure(in);
  const double total = live[0] + live[1] + live[2];
  std::array<int, 3> by_device{};
  constexpr int kDraws = 3000;
  for (int i = 0; i < kDraws; ++i) {
    const DrawnFault d = drawLiveFault(in, 1000 + static_cast<std::uint64_t>(i));
    EXPECT_EQ(d, drawLiveFault(in, 1000 + static_cast<std::uint64_t>(i)));  // from its seed alone
    ASSERT_FALSE(d.idle);
    ++by_device[static_cast<std::size_t>(d.device)];
    const ScheduledExecution* e = running(in.schedule, d.device - 1, d.fault.time);
    ASSERT_NE(e, nullptr) << d.why;
    if (d.device == 0) {
      EXPECT_EQ(d.fault.target, T::kMasterInput);
      EXPECT_EQ(d.fault.cycle, e->cycle);
    } else {
      expectOn(d.fault, *e);
    }
  }
  for (std::size_t k = 0; k < 3; ++k) {
    const double p = live[k] / total, mean = kDraws * p, sd = std::sqrt(kDraws * p * (1 - p));
    EXPECT_NEAR(by_device[k], mean, 4 * sd + 1) << "device " << k;
  }
}

TEST(LiveDraw, AGivenMixReplacesTheCoprocessorsWeights) {
  const DrawInput in = input();
  CategoryArray only_code{};
  only_code[static_cast<std::size_t>(HitCategory::kCode)] = 1;
  int coprocessor = 0;
  for (int i = 0; i < 500; ++i) {
    const DrawnFault d = drawLiveFault(in, 7 + static_cast<std::uint64_t>(i), only_code);
    if (d.device == 0) continue;
    ++coprocessor;
    EXPECT_EQ(d.fault.target, T::kCode) << d.why;
  }
  EXPECT_GT(coprocessor, 400);
}

}  // namespace
}  // namespace ftsim::fault_injection
