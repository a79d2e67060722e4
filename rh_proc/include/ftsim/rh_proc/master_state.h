// The master's state: everything the flight software carries from one
// navigation cycle to the next, held in the rad-hard master's memory as one
// value. Co-processors are stateless; this travels with every GESTALT job
// and comes back updated.
//
//   map       the GESTALT map (moment grid, goodness, certainty, idle ages)
//   estimate  the rover pose estimate GESTALT is given, read each cycle from
//             the wheel-odometry integrator after the drive
//   cycle     navigation cycles completed
//
// Its digest (XXH3-128 of a canonical encoding) is in every cycle record, so
// a campaign can compare a faulty run's state with the golden run's cycle by
// cycle and see a corruption persist or re-converge. A fault injector
// reaches it through Traverse's state hook.
//
// Value type.
#pragma once

#include <cstdint>

#include "ftsim/nav/map_state.h"
#include "ftsim/vision/pose.h"
#include "ftsim/voter/vote.h"

namespace ftsim::rh_proc {

struct MasterState {
  nav::MapState map;
  vision::Pose estimate;
  std::uint64_t cycle = 0;

  /// Digest of the canonical encoding of every field.
  voter::Digest digest() const;
};

}  // namespace ftsim::rh_proc
