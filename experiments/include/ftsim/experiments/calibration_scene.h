// The reference scene of the Table 2/3 calibration: our own stereo and
// GESTALT run on the seed's set-up, with the work they did counted per timing
// row (timing/calibration.h fits processor costs to those counts).
//
// Deterministic; pure functions (they render and run jobs in this thread).
#pragma once

#include <vector>

#include "ftsim/nav/gestalt_params.h"
#include "ftsim/timing/calibration.h"
#include "ftsim/vision/stereo_params.h"
#include "ftsim/world/world_params.h"

namespace ftsim::experiments {

using timing::ReferenceWork;

/// The stereo set-up of the reference scene: 512×512 reduced by the pyramid
/// to 128×128 as in Table 2, searching the seed's example depth range of
/// 0.3–3 m (§2 step 4); other parameters at their defaults.
vision::StereoParams calibrationStereo();

/// The reference scene: the default scenario's first view through the front
/// hazard pair, stereo with calibrationStereo(), and one GESTALT step on a
/// 9 × 9 m grid at each of 50, 20 and 10 cm cells (Table 3). Deterministic.
std::vector<ReferenceWork> referenceWork(const world::WorldParams& world,
                                         const nav::GestaltParams& gestalt);

}  // namespace ftsim::experiments
