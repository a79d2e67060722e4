// Processor, bus and master-cost models: how work counts become modelled
// seconds.
//
// A job's work is a WorkVector: per timing row of the seed's Tables 2–3 (the
// Row enum), how many calls and how many units of that row's work were done
// (e.g. correlations: pixel × disparity scores). A processor model charges
//
//   t = Σ_row  per_call[row] × calls[row] + per_unit[row] × units[row]
//
// ( to two units per row: t_row = per_call·calls + per_unit·units +
// per_unit2·units2). Costs of the RAD6000 20 MHz, Sparc 300 MHz and Pentium III 500 MHz are
// fitted to Table 3 (and of the R3000 12 MHz to Table 2) by `ftsim calibrate`;
// other processors are derived from one of those by a documented speed ratio.
// Processor files live in configs/processors/*.yaml. Buses charge latency +
// bytes / bandwidth. Everything is deterministic: the same counts give the
// same Ticks on any host.
//
// Value types; thread-safe once loaded.
#pragma once

#include <array>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "ftsim/base/params.h"
#include "ftsim/timing/tick.h"

namespace ftsim::timing {

/// Timing rows of the seed's Tables 2 and 3.
enum class Row : std::uint8_t {
  kInit,            ///< "Rover and grid initialization"
  kBoxFilter,       ///< "Pyramid level box filter" (Table 2)
  kDog,             ///< "DoG and pyrlevel downsample"
  kRectification,   ///< "Rectification"
  kPreprocessing,   ///< "Pre-processing"
  kCorrelation,     ///< "Correl, minim, subpix, lrlos"
  kBlob,            ///< "Blob filtering"
  kXyzMap,          ///< "Generating float range XYZ map" (Table 3)
  kAddToGrid,       ///< "Time to add disparity map to grid" (Table 2)
  kFitPlanes,       ///< "Fit planes"
  kTraversability,  ///< "Traversability analysis"
  kArcCreation,     ///< "Time for arc creation" (Table 2)
  kPathVotes,       ///< "Path votes"
};
constexpr std::size_t kRowCount = 13;

struct RowInfo {
  Row row;
  const char* key;    ///< config key
  const char* label;  ///< the seed's wording
};
inline constexpr RowInfo kRowInfo[kRowCount] = {
    {Row::kInit, "init", "Rover and grid initialization"},
    {Row::kBoxFilter, "box-filter", "Pyramid level box filter"},
    {Row::kDog, "dog", "DoG and pyrlevel downsample"},
    {Row::kRectification, "rectification", "Rectification"},
    {Row::kPreprocessing, "preprocessing", "Pre-processing"},
    {Row::kCorrelation, "correlation", "Correl, minim, subpix, lrlos"},
    {Row::kBlob, "blob", "Blob filtering"},
    {Row::kXyzMap, "xyz-map", "Generating float range XYZ map"},
    {Row::kAddToGrid, "add-to-grid", "Add disparity map to grid"},
    {Row::kFitPlanes, "fit-planes", "Fit planes"},
    {Row::kTraversability, "traversability", "Traversability analysis"},
    {Row::kArcCreation, "arc-creation", "Arc creation"},
    {Row::kPathVotes, "path-votes", "Path votes"},
};
std::string_view rowKey(Row r);    ///< "correlation", "fit-planes", …
std::string_view rowLabel(Row r);  ///< the seed's wording
std::array<Row, kRowCount> allRows();

/// Measures of a row's work: calls, its main unit and a second unit (e.g.
/// fit-planes: planes fitted and patch cells merged).
constexpr std::size_t kMeasures = 3;

/// The work of one job execution, per row.
struct WorkVector {
  std::array<std::array<double, kMeasures>, kRowCount> n{};  ///< [row][calls, units, units2]
  void add(Row r, double units, double units2 = 0, double calls = 1) {
    auto& m = n[static_cast<std::size_t>(r)];
    m[0] += calls;
    m[1] += units;
    m[2] += units2;
  }
  const std::array<double, kMeasures>& operator[](Row r) const {
    return n[static_cast<std::size_t>(r)];
  }
  WorkVector& operator+=(const WorkVector& o) {
    for (std::size_t i = 0; i < kRowCount; ++i)
      for (std::size_t k = 0; k < kMeasures; ++k) n[i][k] += o.n[i][k];
    return *this;
  }
  bool operator==(const WorkVector&) const = default;
};

/// Cost of one row: [s per call, s per unit, s per second unit].
using RowCost = std::array<double, kMeasures>;

/// Per-row costs, one config key per row.
struct RowCosts {
  std::array<RowCost, kRowCount> row{};
  RowCost& operator[](Row r) { return row[static_cast<std::size_t>(r)]; }
  const RowCost& operator[](Row r) const { return row[static_cast<std::size_t>(r)]; }
  template <class V>
  void visit(V& v) {
    for (std::size_t i = 0; i < kRowCount; ++i)
      v(kRowInfo[i].key, row[i], "s, s/unit, s/unit2", kRowInfo[i].label);
  }
  ParamCheck validate() const;
};

/// A processor derived from another by a documented speed ratio.
struct Derivation {
  std::string from;             ///< base processor name; "" = costs are given directly
  double speedup = 1.0;         ///< base time ÷ this processor's time, > 0
  double stereo_speedup = 1.0;  ///< extra factor on the stereo rows (SIMD units), > 0
  std::string source;           ///< where the ratio comes from

  template <class V>
  void visit(V& v) {
    v("from", from, "", "base processor name; empty when costs are given directly");
    v("speedup", speedup, "", "base time / this processor's time; > 0");
    v("stereo-speedup", stereo_speedup, "",
      "extra speed-up on the stereo rows (e.g. a SIMD unit); > 0");
    v("source", source, "", "the document the ratio comes from");
  }
  ParamCheck validate() const;
};

/// A processor file (configs/processors/<name>.yaml).
struct ProcessorSpec {
  std::string name;         ///< e.g. "rad750-133"
  std::string description;  ///< e.g. "BAE RAD750, 133 MHz (rad-hard PowerPC 750)"
  double clock_mhz = 0;     ///< [MHz], > 0
  bool rad_hard = false;
  std::string calibration;  ///< how the costs were obtained
  RowCosts costs;           ///< used when derive.from is empty
  Derivation derive;
  double digest_ns_per_byte =
      0;  ///< [ns/byte] hashing cost when this processor is the master, >= 0

  template <class V>
  void visit(V& v) {
    v("name", name, "", "processor name, as architectures refer to it");
    v("description", description, "", "what the part is");
    v("clock-mhz", clock_mhz, "MHz", "core clock; > 0");
    v("rad-hard", rad_hard, "", "radiation-hardened part");
    v("calibration", calibration, "", "how the costs were obtained");
    v.section("costs", costs,
              "[s per call, s per unit, s per second unit] per timing row (when not derived)");
    v.section("derive", derive, "derivation from another processor (instead of costs)");
    v("digest-ns-per-byte", digest_ns_per_byte, "ns/byte",
      "cost of hashing result bytes when acting as the master; >= 0");
  }
  ParamCheck validate() const;
};

/// A resolved processor: its own costs after any derivation.
struct ProcessorModel {
  ProcessorSpec spec;
  RowCosts costs;  ///< resolved
  /// Modelled time of the work.
  double seconds(const WorkVector& w) const;
  /// Modelled time of one row of the work.
  double rowSeconds(Row r, const WorkVector& w) const;
};

/// Loads every configs/processors/*.yaml in `dir` and resolves derivations.
/// Throws ConfigError naming the file and key on a bad file, an unknown base
/// or a derivation cycle.
std::map<std::string, ProcessorModel> loadProcessors(const std::string& dir);

/// A data link between master and co-processors.
struct BusParams {
  std::string name = "cpci-32-33";  ///< for reports
  double latency_us = 5;            ///< [µs] per transfer, >= 0
  double bandwidth_mb_s = 80;       ///< [MB/s] effective payload bandwidth, > 0
  std::string source;               ///< where the figures come from

  template <class V>
  void visit(V& v) {
    v("name", name, "", "bus name");
    v("latency-us", latency_us, "us", "fixed cost per transfer; >= 0");
    v("bandwidth-mb-s", bandwidth_mb_s, "MB/s",
      "effective payload bandwidth (1 MB = 1e6 bytes); > 0");
    v("source", source, "", "where the figures come from");
  }
  ParamCheck validate() const;
  /// Modelled time of one transfer of `bytes`.
  Tick transfer(std::size_t bytes) const;
};

}  // namespace ftsim::timing
