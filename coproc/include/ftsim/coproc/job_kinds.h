// Job kinds in one place: for every kind the master can hand out, its name,
// its executor, how its result's work is counted for the processor models (modelled time),
// and how two results of it are compared in tolerant mode (heterogeneous
// co-processors). The executors themselves are jobs.h / nav_jobs.h.
//
// Adding a kind: a JobKind value (jobs.h), its executor, and one row of the
// table in job_kinds.cpp; executeJob and toString(JobKind) read the table.
//
// Pure functions; thread-safe.
#pragma once

#include <span>
#include <string_view>

#include "ftsim/base/params.h"
#include "ftsim/coproc/codec.h"
#include "ftsim/coproc/jobs.h"
#include "ftsim/nav/gestalt.h"
#include "ftsim/timing/processor_model.h"
#include "ftsim/vision/stereo.h"

namespace ftsim::coproc {

/// Tolerant agreement of two results of one job kind, for heterogeneous
/// co-processors: the GESTALT chosen arc and command exactly, the map and
/// the range points within an epsilon (voter::compare).
struct ToleranceParams {
  double points_eps_m = 0.01;      ///< [m] range point coordinates
  double map_rel_eps = 1e-4;       ///< relative, map moment sums
  double max_bad_fraction = 0.01;  ///< of elements allowed outside epsilon

  template <class V>
  void visit(V& v) {
    v("points-eps", points_eps_m, "m", "range points agree within this; > 0");
    v("map-rel-eps", map_rel_eps, "", "map moment sums agree within this relative error; > 0");
    v("max-bad-fraction", max_bad_fraction, "",
      "fraction of elements allowed beyond epsilon; 0..1");
  }
  ParamCheck validate() const;
};
bool tolerantAgree(JobKind kind, const Bytes& a, const Bytes& b,
                   const ToleranceParams& tolerance = {});

/// What the master knows about one job kind.
struct JobKindInfo {
  JobKind kind;
  std::string_view name;  ///< "stereo", as in records and reports
  bool flight = false;    ///< a navigation job (charged, voted); false for protocol jobs
  /// The executor: decodes the body, runs, encodes the result; throws
  /// DecodeError / InputError for a bad body (executeJob turns them into a status).
  Bytes (*run)(std::span<const std::uint8_t> body, const StageProbes& probes) = nullptr;
  /// The work of a result body (decodes it); throws DecodeError on a bad one.
  timing::WorkVector (*work)(const Bytes& result) = nullptr;
  /// Tolerant agreement of two result bodies; nullptr = bit-exact only.
  bool (*tolerant)(const Bytes& a, const Bytes& b, const ToleranceParams& t) = nullptr;
};

/// Every job kind, in JobKind order.
std::span<const JobKindInfo> jobKinds();
/// The kind's row; nullptr for a value that is no JobKind.
const JobKindInfo* findJobKind(std::uint16_t kind);

/// The work of one accepted result, per timing row.
timing::WorkVector workOf(const vision::StereoWorkCounts& w);
timing::WorkVector workOf(const nav::GestaltWorkCounts& w);
/// The work of a job's result body (decodes it); empty for a kind without work.
timing::WorkVector workOfResult(JobKind kind, const Bytes& result);

}  // namespace ftsim::coproc
