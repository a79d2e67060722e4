// Internal to ftsim::world: the block walk of Terrain::castRay for many rays
// at once (Terrain::castRays), as a data-parallel kernel.
//
// A MarchBatch holds, per ray, exactly the quantities Terrain::march derives
// from the ray (grid units along x and y, metres along z), its span [t0, t1]
// and its start level; the kernel walks each ray through the same cells and
// blocks in the same order with the same arithmetic as march<false>, so every
// ray ends at the same t, bit for bit (tested against castRay). Eight rays
// share the vector lanes; a lane whose ray has ended takes the next ray of
// the batch, so rays of very different lengths do not wait for each other.
//
// The kernel file is built without floating-point contraction: a fused
// multiply-add would round differently from the scalar reference.
// Not thread-safe per batch; the grid is read-only.
#pragma once

#include <cstddef>
#include <vector>

namespace ftsim::world::detail {

/// The rays of one batch, structure of arrays (index = the ray's job number).
struct MarchBatch {
  std::vector<double> ou, ov, oz;      // origin [cells, cells, m]
  std::vector<double> du, dv, dz;      // direction per unit t [cells, cells, m]
  std::vector<double> inv_du, inv_dv;  // t per cell along u, v (1e300 if parallel)
  std::vector<double> inv_dz;          // 1 / dz (0 if dz is 0)
  std::vector<double> t0, t1;          // the span to walk [m along the ray]
  std::vector<int> level;              // start level, clamped to [0, top]
  std::vector<double> out;             // result: the hit t, or ∞
  int n = 0;                           // rays in the batch (the arrays may be longer)

  /// Room for `rays` rays, none in the batch yet.
  void reset(std::size_t rays);
  /// Adds a ray (reset() made room); returns its job number.
  int add(double ou_, double ov_, double oz_, double du_, double dv_, double dz_, double inv_du_,
          double inv_dv_, double inv_dz_, double t0_, double t1_, int level_) {
    const auto k = static_cast<std::size_t>(n);
    ou[k] = ou_;
    ov[k] = ov_;
    oz[k] = oz_;
    du[k] = du_;
    dv[k] = dv_;
    dz[k] = dz_;
    inv_du[k] = inv_du_;
    inv_dv[k] = inv_dv_;
    inv_dz[k] = inv_dz_;
    t0[k] = t0_;
    t1[k] = t1_;
    level[k] = level_;
    return n++;
  }
};

/// What the kernel reads of a Terrain (which owns the arrays).
struct MarchGrid {
  const float* heights = nullptr;  // samples, row-major
  int stride = 0;                  // samples per row
  const float* hi_all = nullptr;   // block maxima of levels 1…top, concatenated
  int top = 0;                     // the coarsest level
  int lnx[16] = {}, lny[16] = {};  // blocks per level along x and y (level 0: cells)
  int loff[16] = {};               // offset of each level in hi_all
  int fine_cells = 0;              // cells walked one by one first (march()'s fine_cells)
};

/// Whether this CPU runs marchVector (AVX-512 F, VL, DQ) and the grid fits
/// its 32-bit indices and 16-entry level tables.
bool vectorMarchUsable(int top, std::size_t samples, std::size_t blocks);

/// Walks every ray of `batch`, writing batch.out. Needs vectorMarchUsable.
void marchVector(const MarchGrid& grid, MarchBatch& batch);

}  // namespace ftsim::world::detail
