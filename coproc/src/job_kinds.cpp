#include "ftsim/coproc/job_kinds.h"

#include "ftsim/coproc/nav_jobs.h"
#include "ftsim/voter/vote.h"

namespace ftsim::coproc {

using timing::Row;
using timing::WorkVector;

ParamCheck ToleranceParams::validate() const {
  return firstError({checkPositive("points-eps", points_eps_m),
                     checkPositive("map-rel-eps", map_rel_eps),
                     checkRange("max-bad-fraction", max_bad_fraction, 0.0, 1.0)});
}

namespace {
template <class T>
std::span<const std::uint8_t> asBytes(const std::vector<T>& v) {
  return {reinterpret_cast<const std::uint8_t*>(v.data()), v.size() * sizeof(T)};
}
std::vector<float> flatten(const std::vector<Eigen::Vector3f>& p) {
  std::vector<float> f;
  f.reserve(3 * p.size());
  for (const auto& q : p) f.insert(f.end(), {q.x(), q.y(), q.z()});
  return f;
}
std::vector<float> moments(const nav::MapState& m) {
  std::vector<float> f;
  f.reserve(10 * m.moments.size());
  for (const auto& c : m.moments)
    f.insert(f.end(), {float(c.n), float(c.sx), float(c.sy), float(c.sz), float(c.sxx),
                       float(c.syy), float(c.szz), float(c.sxy), float(c.sxz), float(c.syz)});
  return f;
}
}  // namespace

bool tolerantAgree(JobKind kind, const Bytes& a, const Bytes& b, const ToleranceParams& t) {
  try {
    if (kind == JobKind::kStereo) {
      const auto ra = decodeStereoResult(a), rb = decodeStereoResult(b);
      const auto fa = flatten(ra.points), fb = flatten(rb.points);
      voter::ResultView va, vb;
      va.exact.push_back({"pixels", asBytes(ra.pixels)});
      vb.exact.push_back({"pixels", asBytes(rb.pixels)});
      va.approx.push_back({"points", fa, t.points_eps_m, 0, t.max_bad_fraction});
      vb.approx.push_back({"points", fb, t.points_eps_m, 0, t.max_bad_fraction});
      return !voter::compare(va, vb);
    }
    if (kind == JobKind::kGestalt) {
      const auto ga = decodeGestaltResult(a), gb = decodeGestaltResult(b);
      const auto ma = moments(ga.map), mb = moments(gb.map);
      voter::ResultView va, vb;
      // The decision, field by field (structs have padding).
      auto decision = [](const nav::GestaltOutput& g) {
        Encoder e;
        e.put<std::uint32_t>(g.chosen);
        e.put<std::uint8_t>(static_cast<std::uint8_t>(g.command.kind));
        e.put<double>(g.command.curvature);
        e.put<double>(g.command.length);
        e.put<double>(g.command.turn);
        return e.take();
      };
      const Bytes da = decision(ga), db = decision(gb);
      va.exact = {{"decision", da}};
      vb.exact = {{"decision", db}};
      va.approx.push_back({"map", ma, 1e-9, t.map_rel_eps, t.max_bad_fraction});
      vb.approx.push_back({"map", mb, 1e-9, t.map_rel_eps, t.max_bad_fraction});
      return !voter::compare(va, vb);
    }
  } catch (const DecodeError&) {
    return false;  // an undecodable result agrees with nothing
  }
  return a == b;
}

WorkVector workOf(const vision::StereoWorkCounts& w) {
  WorkVector v;
  auto add = [&](Row r, std::int64_t n) {
    if (n > 0) v.add(r, static_cast<double>(n));
  };
  add(Row::kBoxFilter, w.box_filtered_pixels);
  add(Row::kDog, w.prefiltered_pixels);
  add(Row::kRectification, w.rectified_pixels);
  add(Row::kPreprocessing, w.preprocessed_pixels);
  add(Row::kCorrelation, w.correlations);
  add(Row::kBlob, w.blob_filtered_pixels);
  add(Row::kXyzMap, w.triangulated_points);
  return v;
}

WorkVector workOf(const nav::GestaltWorkCounts& w) {
  WorkVector v;
  v.add(Row::kInit, static_cast<double>(w.grid_cells));
  // Putting points into the map frame is part of adding them to the grid.
  v.add(Row::kAddToGrid, static_cast<double>(w.xyz_points));
  // Planes are fitted at useful cells, each merging a rover-sized patch.
  v.add(Row::kFitPlanes, static_cast<double>(w.useful_cells),
        static_cast<double>(w.patch_cells_merged));
  // Hazard tests per analysed cell, and the step test's scan of the patch of
  // every useful cell (the reference algorithm scans it before it knows
  // whether the plane is valid).
  v.add(Row::kTraversability, static_cast<double>(w.cells_analysed),
        static_cast<double>(w.patch_cells_merged));
  v.add(Row::kArcCreation, static_cast<double>(w.arc_cells));
  v.add(Row::kPathVotes, static_cast<double>(w.arc_cells_voted));
  return v;
}

WorkVector workOfResult(JobKind kind, const Bytes& result) {
  const JobKindInfo* k = findJobKind(static_cast<std::uint16_t>(kind));
  return k && k->work ? k->work(result) : WorkVector{};
}

namespace {

WorkVector stereoWork(const Bytes& r) { return workOf(decodeStereoResult(r).work); }
WorkVector gestaltWork(const Bytes& r) { return workOf(decodeGestaltResult(r).work); }
WorkVector noWork(const Bytes&) { return {}; }
bool stereoTolerant(const Bytes& a, const Bytes& b, const ToleranceParams& t) {
  return tolerantAgree(JobKind::kStereo, a, b, t);
}
bool gestaltTolerant(const Bytes& a, const Bytes& b, const ToleranceParams& t) {
  return tolerantAgree(JobKind::kGestalt, a, b, t);
}

constexpr JobKindInfo kKinds[] = {
    {JobKind::kEcho, "echo", false, runEchoJob, noWork, nullptr},
    {JobKind::kStereo, "stereo", true, runStereoJob, stereoWork, stereoTolerant},
    {JobKind::kGestalt, "gestalt", true, runGestaltJob, gestaltWork, gestaltTolerant},
};

}  // namespace

std::span<const JobKindInfo> jobKinds() { return kKinds; }

const JobKindInfo* findJobKind(std::uint16_t kind) {
  for (const JobKindInfo& k : kKinds)
    if (static_cast<std::uint16_t>(k.kind) == kind) return &k;
  return nullptr;
}

}  // namespace ftsim::coproc
