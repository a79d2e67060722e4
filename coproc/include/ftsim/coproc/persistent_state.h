// Persistent state: the regions of memory a worker keeps from one job to the
// next and reads again (caches, tables, copies of parameters). Workers are
// meant to be stateless (DESIGN.md); whatever they do keep is declared here,
// so that an upset in it is modelled as lasting until the worker restarts,
// and so that a master or an injector can ask for each region's name, size
// and digest (kStateRequest → kStateReport) or reach its live bytes.
//
// What is NOT declared, and why: scratch that every job overwrites before it
// reads it (nav's per-thread traversability buffers), memory freed to the
// heap (the worker keeps freed pages, but malloc hands them out uninitialised
// and nothing reads them before writing), and control state of the worker
// itself (job counters, sockets), which is not job data.
//
// A registry is a list of sources; each source enumerates its current
// regions when asked (a cache may grow or evict between jobs).
//
// Threading: add() before the registry is used from several threads;
// forEach() and report() are as thread-safe as the sources (the job
// executors' source locks its caches while it enumerates).
#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ftsim/coproc/frame.h"

namespace ftsim::coproc {

class PersistentState {
 public:
  using Visitor = std::function<void(std::string_view name, std::span<std::byte> bytes)>;
  using Source = std::function<void(const Visitor&)>;

  /// Adds a source; the names of its regions get `prefix` + "/" in front.
  void add(std::string prefix, Source source);
  /// Calls `f` for every current region with its live, mutable bytes (valid
  /// only during the call), sources in the order they were added.
  void forEach(const Visitor& f) const;
  /// Name, size and XXH3-128 digest of every current region, in forEach order.
  StateReport report() const;

 private:
  std::vector<std::pair<std::string, Source>> sources_;
};

/// The persistent state of this process's job executors (executeJob): the
/// stereo pipeline kept per parameter set, n-th in a fixed order —
/// "stereo-pipeline/<n>/params" and its cached rectification maps
/// "stereo-pipeline/<n>/rectify/<k>/{left,right}-{x,y}" (see
/// vision::StereoPipeline::forEachKeptBuffer).
PersistentState& jobPersistentState();

}  // namespace ftsim::coproc
