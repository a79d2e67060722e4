#include "ftsim/rh_proc/master_state.h"

#include "ftsim/coproc/codec.h"
#include "ftsim/coproc/nav_jobs.h"

namespace ftsim::rh_proc {

voter::Digest MasterState::digest() const {
  coproc::Encoder e;
  e.putBytes(coproc::encodeMap(map));
  for (const double v :
       {estimate.x, estimate.y, estimate.z, estimate.roll, estimate.pitch, estimate.yaw})
    e.put<double>(v);
  e.put<std::uint64_t>(cycle);
  return voter::digest(e.take());
}

}  // namespace ftsim::rh_proc
