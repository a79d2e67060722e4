// The configuration of one ftsim run: every module's parameter struct under
// its section key, loaded once from YAML (plus --set overrides), validated
// once, then passed by const reference. Immutable after load; thread-safe to
// read.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ftsim/base/params.h"
#include "ftsim/campaign/campaign.h"
#include "ftsim/coproc/job_kinds.h"
#include "ftsim/experiments/fault_run.h"
#include "ftsim/experiments/throughput.h"
#include "ftsim/nav/gestalt_params.h"
#include "ftsim/rh_proc/traverse.h"
#include "ftsim/rh_proc/worker_pool.h"
#include "ftsim/vision/stereo_params.h"
#include "ftsim/world/world_params.h"

namespace ftsim::app {

using coproc::ToleranceParams;
using experiments::ArchitectureResult;
using experiments::InjectParams;
using experiments::ThroughputParams;
using rh_proc::CycleRecord;
using rh_proc::CycleView;
using rh_proc::SupervisionParams;
using rh_proc::Traverse;
using rh_proc::TraverseEnd;
using rh_proc::TraverseParams;
using rh_proc::TraverseSummary;

/// The camera-model self-check (`ftsim camera check`), run on a real model.
struct CameraCheckParams {
  /// Camera model file in the JPL text format.
  std::string model = "data/mars/NRB_701383954RAS_F0933408NCAM00200M1.cahvor";
  double grid_step = 4.0;       ///< [px] spacing of the round-trip pixel grid, > 0
  double max_roundtrip = 1e-6;  ///< [px] largest allowed project∘unproject error, > 0
  double max_jacobian_rel =
      1e-5;                  ///< largest allowed relative Jacobian error vs central differences
  double probe_ahead = 3.0;  ///< [m] ground point this far ahead of the camera must image, > 0

  template <class V>
  void visit(V& v) {
    v("model", model, "", "camera model file (JPL CAHV/CAHVOR/CAHVORE text)");
    v("grid-step", grid_step, "px", "spacing of the round-trip pixel grid; > 0");
    v("max-roundtrip", max_roundtrip, "px", "largest allowed project(unproject(x)) - x; > 0");
    v("max-jacobian-rel", max_jacobian_rel, "",
      "largest allowed relative error of the analytic Jacobian; > 0");
    v("probe-ahead", probe_ahead, "m",
      "a ground point this far ahead of the camera must image; > 0");
  }
  ParamCheck validate() const;
};

/// [grey levels] The max-cost measured best with the x-gradient prefilter on
/// Tsukuba and Cones (README, stereo_vs_opencv --accuracy); the seed's DoG
/// was measured with no cost cut (0).
inline constexpr int kStereoXGradientMaxCost = 14;

/// The defaults of `ftsim stereo` (the `stereo:` section): the setting that
/// measured best against OpenCV StereoBM on Middlebury Tsukuba and Cones
/// (README), the x-gradient prefilter with max-cost 14. The seed's DoG with
/// no cost cut (vision::StereoParams' defaults) is `prefilter: dog`,
/// `max-cost: 0` (`ftsim stereo --prefilter dog`).
/// (constexpr: a constant default member initializer of Config.)
constexpr vision::StereoParams stereoCommandDefaults() {
  vision::StereoParams p;
  p.prefilter = vision::Prefilter::kXGradient;
  p.max_cost = kStereoXGradientMaxCost;
  return p;
}

struct Config {
  // Not an aggregate: GCC 12 at -O3 warns (maybe-uninitialized) on the
  // destruction of aggregate-initialized `Config{}` temporaries.
  Config() = default;

  CameraCheckParams camera_check;
  vision::StereoParams stereo = stereoCommandDefaults();
  nav::GestaltParams gestalt;
  world::WorldParams world;
  TraverseParams traverse;
  SupervisionParams supervision;
  /// Tolerant comparison of replicas (redundancy `tolerant: true`).
  ToleranceParams tolerance;
  ThroughputParams throughput;
  InjectParams inject;
  campaign::CampaignParams campaign;

  template <class V>
  void visit(V& v) {
    v.section("camera-check", camera_check, "camera-model self-check (ftsim camera check)");
    v.section("stereo", stereo,
              "the JPL stereo pipeline (seed section 2 steps 1-7; ftsim stereo); defaults "
              "x-gradient + max-cost 14, which beat StereoBM on Tsukuba and Cones; the seed's "
              "DoG is prefilter: dog, max-cost: 0");
    v.section("gestalt", gestalt, "GESTALT navigation (seed Table 1)");
    v.section("world", world, "the simulated rover: body, slip, cameras, rendering (ground truth)");
    v.section("traverse", traverse, "the closed navigation loop (ftsim traverse)");
    v.section("supervision", supervision, "how the master supervises its co-processor workers");
    v.section("tolerance", tolerance,
              "tolerant agreement of replicas on heterogeneous co-processors (architectures with "
              "tolerant: true): the GESTALT chosen arc and command and the point pixels exactly, "
              "range points and map moments within these epsilons");
    v.section("throughput", throughput, "throughput vs redundancy (ftsim throughput)");
    v.section("inject", inject, "traverses with faults (ftsim inject)");
    v.section("campaign", campaign,
              "fault campaigns (ftsim campaign): trials, environment, sizes, extrapolation");
  }
  /// The first violated constraint, with its full key path.
  ParamCheck validate() const;
};

/// Loads and validates a configuration: compiled-in defaults, then the YAML
/// file (if any), then each `section.key=value` override in order. Throws
/// ftsim::ConfigError naming the source, key, value and expectation.
Config loadConfig(const std::optional<std::string>& path,
                  const std::vector<std::string>& overrides = {});

/// The configuration as commented YAML (a valid input to loadConfig).
std::string dumpConfig(const Config& config);

/// What one traverse of the experiments needs, from the configuration.
experiments::RunInputs runInputs(const Config& config);

}  // namespace ftsim::app
