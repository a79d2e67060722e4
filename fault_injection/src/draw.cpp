#include "ftsim/fault_injection/draw.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <map>
#include <optional>
#include <span>
#include <string_view>

#include "ftsim/base/check.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/base/random.h"
#include "ftsim/nav/gestalt.h"
#include "ftsim/vision/stereo.h"

namespace ftsim::fault_injection {
namespace {

using coproc::JobKind;
using timing::Tick;

// Salt of the landing stream (arrival times use another, arrivals.cpp).
constexpr std::uint64_t kLandingStream = 0x1A4D1466ull;

// The job thread's registers as the injector names them, with their widths
// [bits]: a register is hit in proportion to its width.
struct Register {
  std::string_view name;
  int width;
};
constexpr Register kRegisters[] = {
    {"rax", 64},    {"rbx", 64},    {"rcx", 64},    {"rdx", 64},    {"rsi", 64},    {"rdi", 64},
    {"rbp", 64},    {"rsp", 64},    {"r8", 64},     {"r9", 64},     {"r10", 64},    {"r11", 64},
    {"r12", 64},    {"r13", 64},    {"r14", 64},    {"r15", 64},    {"rip", 64},    {"eflags", 32},
    {"xmm0", 128},  {"xmm1", 128},  {"xmm2", 128},  {"xmm3", 128},  {"xmm4", 128},  {"xmm5", 128},
    {"xmm6", 128},  {"xmm7", 128},  {"xmm8", 128},  {"xmm9", 128},  {"xmm10", 128}, {"xmm11", 128},
    {"xmm12", 128}, {"xmm13", 128}, {"xmm14", 128}, {"xmm15", 128},
};

// Stage buffers of each job kind, weighted by their rough size: stereo in
// bytes per output pixel, GESTALT in bytes per map cell (the tables in
// vision/stereo.h and nav/gestalt.h). Lifetimes are not modelled.
struct StageBuffer {
  JobKind job;
  std::string_view stage, buffer;
  double weight;
};
namespace ss = vision::stereo_stage;
namespace gs = nav::gestalt_stage;
constexpr StageBuffer kStageBuffers[] = {
    {JobKind::kStereo, ss::kRectify, ss::kLeft, 1},
    {JobKind::kStereo, ss::kRectify, ss::kRight, 1},
    {JobKind::kStereo, ss::kPrefilter, ss::kLeft, 2},  // s16
    {JobKind::kStereo, ss::kPrefilter, ss::kRight, 2},
    {JobKind::kStereo, ss::kPreprocess, ss::kLeft, 1},
    {JobKind::kStereo, ss::kPreprocess, ss::kRight, 1},
    // One band row of s16 costs over the disparities: about a quarter of an
    // image for 64 disparities over ~500 rows.
    {JobKind::kStereo, ss::kCorrelateRow, ss::kCosts, 0.25},
    {JobKind::kStereo, ss::kCorrelateRow, ss::kLeftDisparity, 0.01},  // one row
    {JobKind::kStereo, ss::kFilter, ss::kDisparity, 2},
    {JobKind::kStereo, ss::kFilter, ss::kStatus, 1},
    {JobKind::kStereo, ss::kBlobFilter, ss::kDisparity, 2},
    {JobKind::kStereo, ss::kBlobFilter, ss::kStatus, 1},
    // 12 bytes per point; about half the pixels have one (estimate).
    {JobKind::kStereo, ss::kTriangulate, ss::kPoints, 6},
    {JobKind::kGestalt, gs::kInit, gs::kMoments, 80},  // 10 f64 per cell
    {JobKind::kGestalt, gs::kAddToGrid, gs::kMoments, 80},
    {JobKind::kGestalt, gs::kAddToGrid, gs::kIdle, 4},
    {JobKind::kGestalt, gs::kTraversability, gs::kGoodness, 1},
    {JobKind::kGestalt, gs::kTraversability, gs::kCertainty, 1},
    {JobKind::kGestalt, gs::kTraversability, gs::kUnknown, 1},
    // The vote rows have one entry per candidate arc: tiny beside the map.
    {JobKind::kGestalt, gs::kPathVotes, gs::kHazardGoodness, 0.01},
    {JobKind::kGestalt, gs::kPathVotes, gs::kHazardCertainty, 0.01},
    {JobKind::kGestalt, gs::kPathVotes, gs::kWaypointGoodness, 0.01},
    {JobKind::kGestalt, gs::kPathVotes, gs::kWaypointCertainty, 0.01},
    {JobKind::kGestalt, gs::kPathVotes, gs::kMergedGoodness, 0.01},
    {JobKind::kGestalt, gs::kPathVotes, gs::kMergedCertainty, 0.01},
    {JobKind::kGestalt, gs::kPathVotes, gs::kVetoed, 0.01},
};

// An index drawn with probability weights[i] / Σ weights (Σ > 0).
std::size_t drawIndex(Rng& rng, std::span<const double> weights) {
  double total = 0;
  for (const double w : weights) total += w;
  FTSIM_CHECK(total > 0, "a weighted draw needs a positive weight");
  const double u = rng.uniform() * total;
  double sum = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    sum += weights[i];
    if (u < sum && weights[i] > 0) return i;
  }
  // Rounding left u at the very top: the last positive weight.
  for (std::size_t i = weights.size(); i-- > 0;)
    if (weights[i] > 0) return i;
  return 0;
}

template <class E, std::size_t N>
E drawOf(Rng& rng, const std::array<E, N>& choices) {
  return choices[static_cast<std::size_t>(rng.bits() % N)];
}

std::string jobText(const ScheduledExecution& e) {
  return "cycle " + std::to_string(e.cycle) + " " + std::string(coproc::toString(e.job)) +
         (e.job_index ? " #" + std::to_string(e.job_index) : "") + " replica " +
         std::to_string(e.replica) + (e.slot < 0 ? " on the master" : "");
}

// The schedule, indexed for the questions the draw asks.
class ScheduleIndex {
 public:
  ScheduleIndex(const std::vector<ScheduledExecution>& schedule, int slots) : by_slot_(slots) {
    for (const auto& e : schedule) {
      if (e.slot >= 0) by_slot_[static_cast<std::size_t>(e.slot)].push_back(&e);
      all_.push_back(&e);
      auto [it, fresh] = cycle_start_.try_emplace(e.cycle, e.start);
      if (!fresh) it->second = std::min(it->second, e.start);
    }
    const auto by_start = [](const ScheduledExecution* a, const ScheduledExecution* b) {
      return a->start < b->start;
    };
    for (auto& v : by_slot_) std::stable_sort(v.begin(), v.end(), by_start);
    std::stable_sort(all_.begin(), all_.end(), by_start);
  }

  /// The execution on `slot` (−1: any) running at t, the earliest started.
  const ScheduledExecution* runningAt(int slot, Tick t) const {
    for (const auto* e : slot < 0 ? all_ : by_slot_[static_cast<std::size_t>(slot)]) {
      if (e->start > t) break;
      if (t < e->end) return e;
    }
    return nullptr;
  }
  /// The first execution on `slot` starting after t.
  const ScheduledExecution* nextAfter(int slot, Tick t) const {
    for (const auto* e : by_slot_[static_cast<std::size_t>(slot)])
      if (e->start > t) return e;
    return nullptr;
  }
  /// The first cycle starting at or after t.
  std::optional<int> cycleFrom(Tick t) const {
    std::optional<int> best;
    Tick best_start = Tick::max();
    for (const auto& [cycle, start] : cycle_start_)
      if (start >= t && start < best_start) {
        best = cycle;
        best_start = start;
      }
    return best;
  }
  /// The cycle in progress at t: the last one started at or before t (0
  /// before the first).
  int cycleAt(Tick t) const {
    int best = 0;
    Tick best_start;
    bool found = false;
    for (const auto& [cycle, start] : cycle_start_)
      if (start <= t && (!found || start >= best_start)) {
        best = cycle;
        best_start = start;
        found = true;
      }
    return best;
  }

 private:
  std::vector<std::vector<const ScheduledExecution*>> by_slot_;
  std::vector<const ScheduledExecution*> all_;
  std::map<int, Tick> cycle_start_;
};

void checkSchedule(const DrawInput& in) {
  const int slots = static_cast<int>(in.coprocessors.size());
  for (std::size_t i = 0; i < in.schedule.size(); ++i) {
    const ScheduledExecution& e = in.schedule[i];
    const auto reject = [&](const std::string& key, const std::string& value,
                            const std::string& expected) {
      throw InputError("schedule[" + std::to_string(i) + "]: " + key + " = " + value +
                       ": expected " + expected);
    };
    if (e.slot < -1 || e.slot >= slots)
      reject("slot", std::to_string(e.slot),
             "-1 (the master) or a co-processor slot in [0, " + std::to_string(slots) + ")");
    if (e.cycle < 0) reject("cycle", std::to_string(e.cycle), "a cycle >= 0");
    if (e.job_index < 0 || e.job_index > 1)
      reject("job-index", std::to_string(e.job_index), "0 or 1");
    if (e.replica < 0 || e.replica > 63)
      reject("replica", std::to_string(e.replica), "an execution index in [0, 63]");
    if (e.end < e.start) reject("end", std::to_string(e.end.seconds()), "a time >= start [s]");
  }
}

// Draws the details of a data hit on an execution of `job`.
void drawData(Rng& rng, JobKind job, Fault& f) {
  const PlaceShares shares = job == JobKind::kStereo    ? kStereoPlaceShares
                             : job == JobKind::kGestalt ? kGestaltPlaceShares
                                                        : PlaceShares{0.5, 0, 0.5};
  const std::array<double, 3> w{shares.input, shares.stage, shares.output};
  constexpr std::array<DataPlace, 3> kPlaces{DataPlace::kInput, DataPlace::kStage,
                                             DataPlace::kOutput};
  f.target = FaultTarget::kData;
  f.place = kPlaces[drawIndex(rng, w)];
  if (f.place == DataPlace::kStage) {
    std::vector<const StageBuffer*> buffers;
    std::vector<double> weights;
    for (const auto& b : kStageBuffers)
      if (b.job == job) {
        buffers.push_back(&b);
        weights.push_back(b.weight);
      }
    const StageBuffer& b = *buffers[drawIndex(rng, weights)];
    f.stage = std::string(b.stage);
    f.buffer = std::string(b.buffer);
  }
  f.bit = rng.bits();
}

// The fault of a co-processor upset in category `c` on execution `e` (null
// while idle) at t.
Fault coprocessorFault(Rng& rng, HitCategory c, const Susceptibility& part,
                       const ScheduledExecution* e, Tick t) {
  Fault f;
  if (e) {
    f.cycle = e->cycle;
    f.job = e->job;
    f.job_index = e->job_index;
    f.replica = e->replica;
  }
  f.time = t;
  switch (c) {
    case HitCategory::kRegister: {
      std::array<double, std::size(kRegisters)> w{};
      for (std::size_t i = 0; i < w.size(); ++i) w[i] = kRegisters[i].width;
      const Register& r = kRegisters[drawIndex(rng, w)];
      f.target = FaultTarget::kRegister;
      f.reg = std::string(r.name);
      f.bit = rng.bits() % static_cast<std::uint64_t>(r.width);
      f.function = std::string(kAny);
      // How far into the execution the upset came, in [0, 1).
      double progress = 0;
      if (e && e->end > e->start)
        progress = std::clamp(static_cast<double>((t - e->start).nanoseconds()) /
                                  static_cast<double>((e->end - e->start).nanoseconds()),
                              0.0, 1.0);
      f.hit = 1 + std::min<std::uint64_t>(
                      kRegisterHitSpan - 1,
                      static_cast<std::uint64_t>(progress * static_cast<double>(kRegisterHitSpan)));
      break;
    }
    case HitCategory::kWorkingData:
      drawData(rng, f.job, f);
      break;
    case HitCategory::kCode:
      f.target = FaultTarget::kCode;
      f.function = std::string(kAny);
      f.bit = rng.bits();
      break;
    case HitCategory::kPersistent:
      f.target = FaultTarget::kPersistent;
      f.region = std::string(kAny);
      f.bit = rng.bits();
      break;
    case HitCategory::kLink:
      f.target = FaultTarget::kFrame;
      f.direction = drawOf(rng, std::array{Direction::kToWorker, Direction::kToMaster});
      f.bit = rng.bits();
      break;
    case HitCategory::kInterrupt:
      if (rng.bernoulli(part.params.crash_share)) {
        f.target = FaultTarget::kCrash;
        f.how = drawOf(rng, std::array{Interrupt::kSegv, Interrupt::kKill});
      } else {
        f.target = FaultTarget::kHang;
        f.how = drawOf(rng, std::array{Interrupt::kStop, Interrupt::kSpin});
      }
      f.at_stage = std::string(kAny);
      break;
  }
  return f;
}

// Code, state kept between jobs and a stopped part outlast an idle spell.
bool persists(HitCategory c) {
  return c == HitCategory::kCode || c == HitCategory::kPersistent || c == HitCategory::kInterrupt;
}

DrawnFault coprocessorHit(Rng& rng, const DrawInput& in, const ScheduleIndex& schedule,
                          const Arrival& a) {
  const int slot = a.device - 1;
  const Susceptibility& part = in.coprocessors[static_cast<std::size_t>(slot)];
  const CategoryArray weights = categoryWeights(part);
  const auto c = static_cast<HitCategory>(drawIndex(rng, weights));
  const std::string what = "slot " + std::to_string(slot) + " (" + part.processor +
                           "): " + std::string(detail::enumName(c)) + " upset";
  DrawnFault d;
  d.device = a.device;
  if (const ScheduledExecution* e = schedule.runningAt(slot, a.time)) {
    d.fault = coprocessorFault(rng, c, part, e, a.time);
    d.why = what + " during " + jobText(*e);
    return d;
  }
  const ScheduledExecution* next = persists(c) ? schedule.nextAfter(slot, a.time) : nullptr;
  d.fault = coprocessorFault(rng, c, part, next, a.time);
  if (next) {
    d.why = what + " while idle; it persists into the next execution, " + jobText(*next);
    return d;
  }
  d.fault.cycle = schedule.cycleAt(a.time);
  d.idle = true;
  d.why = what + (persists(c) ? " while idle, with no execution after it (masked)"
                              : " while idle: nothing live (masked)");
  return d;
}

DrawnFault masterHit(Rng& rng, const DrawInput& in, const ScheduleIndex& schedule,
                     const Arrival& a) {
  const MasterExposure& m = in.master_state;
  const std::array<double, 3> w{static_cast<double>(m.map_bytes), static_cast<double>(m.pose_bytes),
                                static_cast<double>(m.io_bytes)};
  const std::size_t where = drawIndex(rng, w);
  DrawnFault d;
  d.device = 0;
  d.fault.time = a.time;
  d.fault.bit = rng.bits();
  const std::string what = "master (" + in.master.processor + "): ";
  if (where == 2) {
    d.fault.target = FaultTarget::kMasterInput;
    if (const ScheduledExecution* e = schedule.runningAt(-1, a.time)) {
      d.fault.cycle = e->cycle;
      d.fault.job = e->job;
      d.fault.job_index = e->job_index;
      d.why = what + "I/O buffer upset holding the body of " + jobText(*e);
    } else {
      d.fault.cycle = schedule.cycleAt(a.time);
      d.idle = true;
      d.why = what + "I/O buffer upset while no job is in flight (masked)";
    }
    return d;
  }
  d.fault.target = where == 0 ? FaultTarget::kMasterMap : FaultTarget::kMasterPose;
  const std::string state = where == 0 ? "map" : "pose";
  if (const std::optional<int> cycle = schedule.cycleFrom(a.time)) {
    d.fault.cycle = *cycle;
    d.why = what + state + " upset, read at the start of cycle " + std::to_string(*cycle);
  } else {
    d.fault.cycle = schedule.cycleAt(a.time);
    d.idle = true;
    d.why = what + state + " upset after the last cycle started (masked)";
  }
  return d;
}

}  // namespace

std::vector<double> deviceRates(const DrawInput& in) {
  const Environment& env = in.arrivals.env;
  const MasterExposure& m = in.master_state;
  const double master_bits = 8.0 * static_cast<double>(m.map_bytes + m.pose_bytes + m.io_bytes);
  std::vector<double> rates{perBitRate(in.master, env, in.reference) * master_bits};
  for (const auto& c : in.coprocessors) rates.push_back(upsetRate(c, env, in.reference));
  return rates;
}

std::vector<DrawnFault> drawFaults(const DrawInput& in) {
  checkSchedule(in);
  const ScheduleIndex schedule(in.schedule, static_cast<int>(in.coprocessors.size()));
  const std::vector<double> rates = deviceRates(in);
  std::vector<DrawnFault> out;
  for (const Arrival& a : arrivals(rates, in.arrivals)) {
    Rng rng(mix64(deviceSeed(in.arrivals.seed, a.device, kLandingStream) ^
                  mix64(static_cast<std::uint64_t>(a.ordinal))));
    out.push_back(a.device == 0 ? masterHit(rng, in, schedule, a)
                                : coprocessorHit(rng, in, schedule, a));
    FTSIM_CHECK(!validate(out.back().fault), "a drawn fault is valid");
  }
  return out;
}

namespace {

// Busy spans per device (index 0 = master: the union of every execution's
// span, a job being in flight; 1 + slot: that slot's executions), in
// schedule order.
struct BusySpan {
  const ScheduledExecution* execution;
  Tick start, end;
};

std::vector<std::vector<BusySpan>> busySpans(const DrawInput& in) {
  std::vector<std::vector<BusySpan>> spans(1 + in.coprocessors.size());
  std::vector<const ScheduledExecution*> all;
  for (const ScheduledExecution& e : in.schedule) {
    if (e.end <= e.start) continue;
    all.push_back(&e);
    if (e.slot >= 0) spans[1 + static_cast<std::size_t>(e.slot)].push_back({&e, e.start, e.end});
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const auto* a, const auto* b) { return a->start < b->start; });
  // The master's I/O buffer holds a body from the earliest started job in
  // flight: the union, each piece credited to that job (as runningAt does).
  Tick covered;
  for (const ScheduledExecution* e : all) {
    const Tick from = timing::max(covered, e->start);
    if (e->end > from) {
      spans[0].push_back({e, from, e->end});
      covered = e->end;
    }
  }
  return spans;
}

double seconds(const std::vector<BusySpan>& spans) {
  double s = 0;
  for (const BusySpan& b : spans) s += (b.end - b.start).seconds();
  return s;
}

}  // namespace

std::vector<double> liveExposure(const DrawInput& in) {
  checkSchedule(in);
  std::vector<double> rates = deviceRates(in);
  // The master's job-level target is the I/O buffer only (its map and pose
  // are hit in traverse-level trials): its bits alone.
  rates[0] = perBitRate(in.master, in.arrivals.env, in.reference) * 8.0 *
             static_cast<double>(in.master_state.io_bytes);
  const auto spans = busySpans(in);
  std::vector<double> out(rates.size());
  for (std::size_t d = 0; d < rates.size(); ++d) out[d] = rates[d] * seconds(spans[d]);
  return out;
}

DrawnFault drawLiveFault(const DrawInput& in, std::uint64_t seed,
                         const std::optional<CategoryArray>& mix) {
  const std::vector<double> weights = liveExposure(in);
  double total = 0;
  for (const double w : weights) total += w;
  if (!(total > 0))
    throw InputError("the schedule has no live execution on a device with a non-zero upset rate");
  const auto spans = busySpans(in);
  Rng rng(mix64(seed ^ kLandingStream));
  const std::size_t device = drawIndex(rng, weights);
  const std::vector<BusySpan>& mine = spans[device];
  // The instant: uniform over the device's busy time.
  double at = rng.uniform() * seconds(mine);
  const BusySpan* span = &mine.back();
  for (const BusySpan& b : mine) {
    const double len = (b.end - b.start).seconds();
    if (at < len) {
      span = &b;
      break;
    }
    at -= len;
  }
  const Tick length = span->end - span->start;
  const Tick t =
      span->start + timing::min(Tick::fromSeconds(at), length - Tick::fromNanoseconds(1));
  const ScheduledExecution& e = *span->execution;
  DrawnFault d;
  d.device = static_cast<int>(device);
  if (device == 0) {
    d.fault.target = FaultTarget::kMasterInput;
    d.fault.time = t;
    d.fault.bit = rng.bits();
    d.fault.cycle = e.cycle;
    d.fault.job = e.job;
    d.fault.job_index = e.job_index;
    d.why =
        "master (" + in.master.processor + "): I/O buffer upset holding the body of " + jobText(e);
  } else {
    const Susceptibility& part = in.coprocessors[device - 1];
    const CategoryArray w = mix ? *mix : categoryWeights(part);
    const auto c = static_cast<HitCategory>(drawIndex(rng, w));
    d.fault = coprocessorFault(rng, c, part, &e, t);
    d.why = "slot " + std::to_string(device - 1) + " (" + part.processor +
            "): " + std::string(detail::enumName(c)) + " upset during " + jobText(e);
  }
  FTSIM_CHECK(!validate(d.fault), "a drawn fault is valid");
  return d;
}

}  // namespace ftsim::fault_injection
