// What `ftsim traverse` writes: per-cycle records (CSV and JSON Lines), the
// traverse map (the seed's Figure 4: rocks, true and estimated paths,
// numbered steps) and diagnostic pictures (Figure 3: left image with the
// grid, elevation image, local goodness map with the candidate arcs, the
// three vote rows with the chosen arc boxed).
//
// Records are kept in memory and written at the end, each file atomically;
// pictures are written as they are made. Single-threaded.
#pragma once

#include <string>
#include <vector>

#include "ftsim/app/config.h"
#include "ftsim/experiments/simulated_rover.h"
#include "ftsim/rh_proc/traverse.h"

namespace ftsim::app {

/// World points along an arc driven from `pose` with `curvature` [1/m],
/// every ~2 cm to `length` [m] (signed: negative backwards).
std::vector<vision::Vec2> arcPoints(const vision::Pose& pose, double curvature, double length);

/// One line per cycle for the terminal.
std::string formatCycleLine(const CycleRecord& r);
/// The end of a traverse for the terminal.
std::string formatSummary(const world::ScenarioParams& s, const TraverseSummary& sum);
/// The end of a traverse as one JSON object.
std::string summaryJson(const world::ScenarioParams& s, const TraverseSummary& sum);

/// The record of one cycle as a JSON object (one line of cycles.jsonl).
std::string cycleJson(const CycleRecord& r);
/// The header and one row of cycles.csv.
std::string cycleCsvHeader();
std::string cycleCsvRow(const CycleRecord& r);

/// The diagnostic picture of one cycle (BGR).
/// `scene` (may be null) adds the true rocks.
cv::Mat diagnosticPicture(const CycleView& view, const nav::GestaltParams& gestalt,
                          const world::Scene* scene = nullptr);
/// The traverse map of a finished traverse (BGR).
cv::Mat traverseMap(const world::Scene& scene, const world::ScenarioParams& s,
                    const world::RoverParams& rover, const std::vector<CycleRecord>& records,
                    const TraverseSummary& sum);

class TraverseWriter {
 public:
  /// `dir` empty: write nothing. The directory is created if needed.
  TraverseWriter(std::string dir, const world::ScenarioParams& scenario, const Config& config,
                 const world::Scene* scene = nullptr);
  void cycle(const CycleRecord& r, const CycleView* picture);
  void finish(const experiments::YardTraverse& t, const TraverseSummary& sum);

 private:
  std::string dir_;
  world::ScenarioParams scenario_;
  const Config& config_;
  const world::Scene* scene_;
  std::string csv_, jsonl_;
};

}  // namespace ftsim::app
