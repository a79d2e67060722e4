#include "ftsim/rh_proc/mission.h"

#include <algorithm>

#include "ftsim/base/check.h"

namespace ftsim::rh_proc {

ParamCheck MasterCostParams::validate() const {
  return firstError({checkThat(dispatch_ms >= 0, "dispatch-ms", dispatch_ms, "a value >= 0"),
                     checkThat(vote_ms >= 0, "vote-ms", vote_ms, "a value >= 0"),
                     checkRange("watchdog-margin", watchdog_margin, 1.0, 1e6),
                     checkRange("first-deadline-s", first_deadline_s, 1e-6, 1e6),
                     checkRange("heartbeat-s", heartbeat_s, 1e-6, 1e6),
                     checkRange("restart-s", restart_s, 0.0, 1e6)});
}

Mission::Mission(MissionModels models) : models_(std::move(models)) {
  FTSIM_CHECK(models_.master != nullptr, "a mission needs the master's processor model");
  for (const ProcessorModel* p : models_.coprocessors)
    FTSIM_CHECK(p != nullptr, "every co-processor slot needs a processor model");
  procs_.resize(models_.coprocessors.size());
}

Resource& Mission::coprocessor(int slot) {
  FTSIM_CHECK(slot >= 0 && slot < coprocessors(), "co-processor slot out of range");
  return procs_[static_cast<std::size_t>(slot)];
}

void Mission::runUntil(const std::function<bool()>& done) {
  FTSIM_CHECK(queue_.runUntil(done), "mission clock ran dry before the awaited event");
}

Tick Mission::spend(Tick d, const std::string& label) {
  bool over = false;
  queue_.scheduleIn(
      d, EventPriority::kRover, [&over] { over = true; }, label);
  runUntil([&over] { return over; });
  return now();
}

double Mission::seconds(const ProcessorModel& p, WorkVector work) const {
  if (cycle_ > 0) work.n[static_cast<std::size_t>(Row::kInit)][0] = 0;
  return p.seconds(work);
}

Tick Mission::expected(std::uint16_t kind, int slot) const {
  const auto it = expected_.find({kind, slot});
  return it != expected_.end() ? it->second : Tick::fromSeconds(models_.costs.first_deadline_s);
}

void Mission::observe(std::uint16_t kind, int slot, Tick duration) {
  auto [it, fresh] = expected_.try_emplace({kind, slot}, duration);
  if (!fresh) it->second = timing::max(it->second, duration);
}

}  // namespace ftsim::rh_proc
