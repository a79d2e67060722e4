// Stages 4–5: patch plane fits through summed-area tables of the moments,
// then the hazard tests (seed §4, step 3).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "ftsim/base/check.h"
#include "internal.h"

namespace ftsim::nav {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Channels of the summed-area table: the 10 moments in patch coordinates
// plus the count of cells holding more than one point.
constexpr int kChannels = 11;
using Sums = std::array<double, kChannels>;

// A cell's moments with x, y shifted by (a, b) and z by −c:
// X = x + a, Y = y + b, Z = z − c.
inline void shifted(const CellMoments& m, double a, double b, double c, double* v) {
  const double n = m.n;
  v[0] = n;
  v[1] = m.sx + n * a;
  v[2] = m.sy + n * b;
  v[3] = m.sz - n * c;
  v[4] = m.sxx + 2 * a * m.sx + n * a * a;
  v[5] = m.syy + 2 * b * m.sy + n * b * b;
  v[6] = m.szz - 2 * c * m.sz + n * c * c;
  v[7] = m.sxy + a * m.sy + b * m.sx + n * a * b;
  v[8] = m.sxz - c * m.sx + a * m.sz - n * a * c;
  v[9] = m.syz - c * m.sy + b * m.sz - n * b * c;
}

struct Plane {
  double lambda0 = 0, lambda1 = 0;  // two smallest scatter eigenvalues / n [m²]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

// Best plane of merged moments v (n >= 3): smallest eigenvector of the
// covariance (scatter / n).
Plane fitPlane(const double* v) {
  const double n = v[0];
  const double mx = v[1] / n, my = v[2] / n, mz = v[3] / n;
  Eigen::Matrix3d c;
  c(0, 0) = v[4] / n - mx * mx;
  c(1, 1) = v[5] / n - my * my;
  c(2, 2) = v[6] / n - mz * mz;
  c(1, 0) = c(0, 1) = v[7] / n - mx * my;
  c(2, 0) = c(0, 2) = v[8] / n - mx * mz;
  c(2, 1) = c(1, 2) = v[9] / n - my * mz;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(c);
  Plane p;
  p.lambda0 = es.eigenvalues()(0);
  p.lambda1 = es.eigenvalues()(1);
  p.normal = es.eigenvectors().col(0);
  p.centroid = {mx, my, mz};
  return p;
}

// Van Herk / Gil-Werman running extreme, three comparisons per element.
// `row(j)` gives element j of the padded sequence (length m); out(i) gets the
// extreme of elements [i, i + w). Elements are rows of `width` values, so
// one call handles a whole image direction at once.
template <class Op, class Row, class Out>
void vanHerk(int m, int w, int width, Row row, Out out, int n_out, std::vector<double>& g,
             std::vector<double>& h, Op op) {
  const int mb = (m + w - 1) / w * w;
  g.resize(static_cast<std::size_t>(mb) * width);
  h.resize(static_cast<std::size_t>(mb) * width);
  auto at = [&](std::vector<double>& v, int j) {
    return v.data() + static_cast<std::size_t>(j) * width;
  };
  for (int b = 0; b < mb; b += w) {
    std::copy_n(row(b), width, at(g, b));
    for (int j = b + 1; j < b + w; ++j) {
      const double* pr = row(j);
      const double* gp = at(g, j - 1);
      double* gj = at(g, j);
      for (int x = 0; x < width; ++x) gj[x] = op(gp[x], pr[x]);
    }
    std::copy_n(row(b + w - 1), width, at(h, b + w - 1));
    for (int j = b + w - 2; j >= b; --j) {
      const double* pr = row(j);
      const double* hp = at(h, j + 1);
      double* hj = at(h, j);
      for (int x = 0; x < width; ++x) hj[x] = op(hp[x], pr[x]);
    }
  }
  for (int i = 0; i < n_out; ++i) {
    const double* hi = at(h, i);
    const double* gi = at(g, i + w - 1);
    double* o = out(i);
    for (int x = 0; x < width; ++x) o[x] = op(hi[x], gi[x]);
  }
}

// Working buffers of windowExtreme.
struct WindowBuffers {
  std::vector<double> rows, line, pad_row, g, hb;
};

// The (2rx+1)×(2ry+1) window extreme of a w×h grid (cells outside count as
// `pad`) into `out`.
template <class Op>
void windowExtreme(const std::vector<double>& in, int w, int h, int rx, int ry, double pad, Op op,
                   WindowBuffers& buf, std::vector<double>& out) {
  std::vector<double>& rows = buf.rows;
  rows.resize(in.size());
  out.resize(in.size());
  // Along x, row by row: the window is short (2rx+1 cells), so a direct
  // running extreme over shifted copies of the padded row vectorises best.
  std::vector<double>& line = buf.line;
  line.assign(static_cast<std::size_t>(w + 2 * rx), pad);
  for (int iy = 0; iy < h; ++iy) {
    std::copy_n(in.data() + static_cast<std::ptrdiff_t>(iy) * w, w, line.data() + rx);
    double* dst = rows.data() + static_cast<std::ptrdiff_t>(iy) * w;
    std::copy_n(line.data(), w, dst);
    for (int k = 1; k <= 2 * rx; ++k) {
      const double* src = line.data() + k;
      for (int x = 0; x < w; ++x) dst[x] = op(dst[x], src[x]);
    }
  }
  // Along y, all columns at once (elements are whole rows).
  std::vector<double>& pad_row = buf.pad_row;
  pad_row.assign(static_cast<std::size_t>(w), pad);
  vanHerk(
      h + 2 * ry, 2 * ry + 1, w,
      [&](int j) {
        return (j >= ry && j < ry + h) ? rows.data() + static_cast<std::ptrdiff_t>(j - ry) * w
                                       : pad_row.data();
      },
      [&](int i) { return out.data() + static_cast<std::ptrdiff_t>(i) * w; }, h, buf.g, buf.hb, op);
}

int byteOf(double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 255.0))); }

struct Verdict {
  int goodness = 255, certainty = 255;
  void consider(int g, int c) {
    if (g < goodness) {
      goodness = g;
      certainty = c;
    }
  }
};

enum CellStatus : std::uint8_t { kEdge, kNoData, kTooLittle, kValid };

// Working buffers of one analysis, kept per thread between calls: fresh,
// they would be about 1 MB per call at 10 cm cells, which the allocator
// takes from the OS and gives back as zeroed pages (a tenth of a step).
// Only their storage outlives a call, not their values: every element an
// analysis reads it has written earlier in the same call (assign / resize
// then a full pass; windowExtreme and vanHerk write every element they read
// back). So they are not persistent state — an upset left in them is
// overwritten before the next analysis could see it — and a worker does not
// declare them (DESIGN.md, "Anything a worker does keep between jobs").
struct Scratch {
  std::vector<double> sat, hi, lo, zmax, zmin, plane_step, mean_x, mean_y, mean_z;
  std::vector<std::uint8_t> status;
  std::vector<int> removed;
  WindowBuffers window;
};

// Grids up to this many cells keep their buffers between calls.
constexpr std::size_t kScratchKeptCells = std::size_t{1} << 18;

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

}  // namespace

CellAnalysis analyseTraversability(const GestaltParams& p, MapState& m, GestaltWorkCounts* work_out,
                                   GestaltHostTimes* host_ms) {
  FTSIM_CHECK(m.consistent(), "map vectors sized xelts*yelts");
  detail::StageTimer timer(host_ms);
  GestaltWorkCounts work;
  const int w = m.xelts, h = m.yelts;
  const std::size_t cells = m.cellCount();
  const int rx = p.patchRadiusX(), ry = p.patchRadiusY();
  const int pw = 2 * rx + 1, ph = 2 * ry + 1;
  const int patch = pw * ph;
  const double xs = m.xstep, ys = m.ystep;

  Scratch& tmp = scratch();
  CellAnalysis out;
  out.elevation.assign(cells, kNaN);
  out.step.assign(cells, kNaN);
  out.roughness.assign(cells, kNaN);
  out.slope.assign(cells, kNaN);

  // Heights relative to the mean height of all data (keeps the sums small).
  double total_n = 0, total_z = 0;
  for (const CellMoments& c : m.moments) {
    total_n += c.n;
    total_z += c.sz;
  }
  const double zref = total_n > 0 ? total_z / total_n : 0.0;

  // ---- Fit planes ---------------------------------------------------------
  // Summed-area table of the moments in patch coordinates (origin at the
  // grid centre), kept as a ring of the 2ry+2 rows the current patch row
  // needs: row k holds the sums over cell rows [0, k) and columns [0, x).
  const int sw = w + 1;
  const int ring = 2 * ry + 2;
  std::vector<double>& sat = tmp.sat;
  sat.assign(static_cast<std::size_t>(ring) * sw * kChannels, 0.0);
  auto satRow = [&](int k) {
    return sat.data() + static_cast<std::size_t>(k % ring) * sw * kChannels;
  };
  auto offsetX = [&](int ix) { return (ix + 0.5 - 0.5 * w) * xs; };
  auto offsetY = [&](int iy) { return (iy + 0.5 - 0.5 * h) * ys; };
  int built = 0;                // SAT row 0 is all zeros
  auto buildRow = [&](int k) {  // from SAT row k-1 and cell row k-1
    const int iy = k - 1;
    const double* up = satRow(k - 1);
    double* dst = satRow(k);
    std::fill_n(dst, kChannels, 0.0);
    double row[kChannels] = {};
    const double b = offsetY(iy);
    for (int ix = 0; ix < w; ++ix) {
      const CellMoments& c = m.moments[m.index(ix, iy)];
      if (c.n > 0) {  // (most cells are empty: their row sums do not change)
        double v[kChannels];
        shifted(c, offsetX(ix), b, zref, v);
        v[10] = c.n > 1 ? 1.0 : 0.0;
        for (int k2 = 0; k2 < kChannels; ++k2) row[k2] += v[k2];
      }
      const double* u = up + static_cast<std::size_t>(ix + 1) * kChannels;
      double* d = dst + static_cast<std::size_t>(ix + 1) * kChannels;
      for (int k2 = 0; k2 < kChannels; ++k2) d[k2] = u[k2] + row[k2];
    }
  };

  for (std::size_t i = 0; i < cells; ++i) {
    const CellMoments& c = m.moments[i];
    if (c.n > 0) out.elevation[i] = static_cast<float>(c.sz / c.n);
  }
  std::vector<std::uint8_t>& status = tmp.status;
  status.assign(cells, kEdge);
  const bool step_on = p.testEnabled(HazardTest::kStep);
  const double hgt = p.obst_height;
  // Step: the range of the patch's cell mean heights (sliding extremes).
  std::vector<double>& zmax = tmp.zmax;
  std::vector<double>& zmin = tmp.zmin;
  if (step_on) {
    std::vector<double>& hi = tmp.hi;
    std::vector<double>& lo = tmp.lo;
    hi.resize(cells);
    lo.resize(cells);
    for (std::size_t i = 0; i < cells; ++i) {
      const CellMoments& c = m.moments[i];
      hi[i] = c.n > 0 ? c.sz / c.n : -kInf;
      lo[i] = c.n > 0 ? c.sz / c.n : kInf;
    }
    windowExtreme(
        hi, w, h, rx, ry, -kInf, [](double a, double b) { return a > b ? a : b; }, tmp.window,
        zmax);
    windowExtreme(
        lo, w, h, rx, ry, kInf, [](double a, double b) { return a < b ? a : b; }, tmp.window, zmin);
  }
  // With step-from-plane: each cell's mean point (patch coordinates; NaN
  // for an empty cell, which every comparison below then passes over),
  // computed once, and for each valid cell whose raw range could be a
  // hazard, the range of those means above its patch plane (found while the
  // plane is at hand).
  const bool plane_step_on = step_on && p.step_from_plane;
  std::vector<double>& plane_step = tmp.plane_step;
  std::vector<double>&mean_x = tmp.mean_x, &mean_y = tmp.mean_y, &mean_z = tmp.mean_z;
  plane_step.assign(plane_step_on ? cells : 0, kInf);
  if (plane_step_on) {
    for (std::vector<double>* v : {&mean_x, &mean_y, &mean_z})
      v->assign(cells, std::numeric_limits<double>::quiet_NaN());
    for (int jy = 0; jy < h; ++jy)
      for (int jx = 0; jx < w; ++jx) {
        const std::size_t j = m.index(jx, jy);
        const CellMoments& cj = m.moments[j];
        if (cj.n == 0) continue;
        mean_x[j] = cj.sx / cj.n + offsetX(jx);
        mean_y[j] = cj.sy / cj.n + offsetY(jy);
        mean_z[j] = cj.sz / cj.n - zref;
      }
  }
  std::vector<int>& removed = tmp.removed;
  removed.assign(static_cast<std::size_t>(p.outliers_per_cell), 0);
  for (int iy = ry; iy < h - ry; ++iy) {
    while (built < iy + ry + 1) buildRow(++built);
    const double* top = satRow(iy + ry + 1);
    const double* bottom = satRow(iy - ry);
    for (int ix = rx; ix < w - rx; ++ix) {
      const std::size_t i = m.index(ix, iy);
      ++work.plane_cells;
      const double* s11 = top + static_cast<std::size_t>(ix + rx + 1) * kChannels;
      const double* s01 = top + static_cast<std::size_t>(ix - rx) * kChannels;
      const double* s10 = bottom + static_cast<std::size_t>(ix + rx + 1) * kChannels;
      const double* s00 = bottom + static_cast<std::size_t>(ix - rx) * kChannels;
      if (!((s11[0] - s01[0]) - (s10[0] - s00[0]) > 0.5)) {
        status[i] = kNoData;
        continue;
      }
      double v[kChannels];
      for (int k = 0; k < kChannels; ++k) v[k] = (s11[k] - s01[k]) - (s10[k] - s00[k]);
      const double n = v[0];
      ++work.useful_cells;
      work.patch_cells_merged += static_cast<std::uint64_t>(patch);
      status[i] = kTooLittle;
      // Preliminary tests: enough points, at least half the patch cells with
      // more than one point, coverage in x and in y.
      if (n < 2.5 || 2.0 * std::lround(v[10]) < patch) continue;
      const double var_x = v[4] / n - (v[1] / n) * (v[1] / n);
      const double var_y = v[5] / n - (v[2] / n) * (v[2] / n);
      const double cover_x = std::sqrt(12.0 * std::max(var_x, 0.0)) / (pw * xs);
      const double cover_y = std::sqrt(12.0 * std::max(var_y, 0.0)) / (ph * ys);
      if (cover_x < p.min_cell_coverage || cover_y < p.min_cell_coverage) continue;

      Plane plane = fitPlane(v);
      ++work.planes_fitted;
      // Outlier rejection: drop the patch cell whose mean lies farthest from
      // the plane, refit; outliers-per-cell times.
      int n_removed = 0;
      for (int k = 0; k < p.outliers_per_cell; ++k) {
        work.outlier_cells_tested += static_cast<std::uint64_t>(patch);
        double worst = -1;
        int worst_j = -1;
        double worst_v[10] = {};
        for (int jy = iy - ry; jy <= iy + ry; ++jy) {
          for (int jx = ix - rx; jx <= ix + rx; ++jx) {
            const int j = static_cast<int>(m.index(jx, jy));
            const CellMoments& cj = m.moments[static_cast<std::size_t>(j)];
            if (cj.n == 0) continue;
            if (std::find(removed.begin(), removed.begin() + n_removed, j) !=
                removed.begin() + n_removed)
              continue;
            const Eigen::Vector3d mean(cj.sx / cj.n + offsetX(jx), cj.sy / cj.n + offsetY(jy),
                                       cj.sz / cj.n - zref);
            const double res = std::abs(plane.normal.dot(mean - plane.centroid));
            if (res > worst) {
              worst = res;
              worst_j = j;
              shifted(cj, offsetX(jx), offsetY(jy), zref, worst_v);
            }
          }
        }
        if (worst_j < 0 || v[0] - worst_v[0] < 2.5) break;
        for (int q = 0; q < 10; ++q) v[q] -= worst_v[q];
        removed[static_cast<std::size_t>(n_removed++)] = worst_j;
        plane = fitPlane(v);
        ++work.planes_fitted;
      }
      // Eigen-ratio: the normal must be well defined (λ_mid ≥ ratio·λ_min).
      if (!(plane.lambda1 > 1e-12 && plane.lambda1 >= p.eigen_ratio * plane.lambda0)) continue;
      status[i] = kValid;
      if (plane_step_on && zmax[i] - zmin[i] >= hgt / 3.0) {
        // The step relative to the patch plane: the range of the cells'
        // mean heights above it (vertically), so that a slope or a gentle
        // undulation across the patch is not a step. Only needed where the
        // raw range could be a hazard: e = min(raw, plane). A mean's height
        // above the plane is n·(mean − centroid) / |n_z|: the range is that
        // of n·mean, over |n_z| (floored at 0.5, a 60° plane).
        const double nx = plane.normal.x(), ny = plane.normal.y(), nz = plane.normal.z();
        double lo = kInf, hi = -kInf;
        for (int jy = iy - ry; jy <= iy + ry; ++jy) {
          const std::size_t j0 = m.index(ix - rx, jy);
          const double *const ax = &mean_x[j0], *const ay = &mean_y[j0], *const az = &mean_z[j0];
          for (int k = 0; k < pw; ++k) {
            const double d = nx * ax[k] + ny * ay[k] + nz * az[k];
            lo = d < lo ? d : lo;  // NaN (an empty cell) never replaces
            hi = d > hi ? d : hi;
          }
        }
        plane_step[i] = (hi - lo) / std::max(std::abs(nz), 0.5);
      }
      out.roughness[i] = static_cast<float>(std::sqrt(std::max(plane.lambda0, 0.0)));
      out.slope[i] = static_cast<float>(std::acos(std::min(1.0, std::abs(plane.normal.z()))));
    }
  }
  timer.lap(GestaltStage::kFitPlanes);

  // ---- Traversability analysis --------------------------------------------
  for (std::size_t i = 0; i < cells; ++i) m.unknown[i] = status[i] == kValid ? 0 : 1;

  const bool rough_on = p.testEnabled(HazardTest::kRough);
  const bool pitch_on = p.testEnabled(HazardTest::kPitch);
  const bool border_on = p.testEnabled(HazardTest::kBorder);
  const double f = p.roughness_fraction;
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      const std::size_t i = m.index(ix, iy);
      if (status[i] != kValid) {
        const HazardValue& u = status[i] == kEdge ? p.unknown_rovers : p.unknown;
        m.goodness[i] = static_cast<std::uint8_t>(u[0]);
        m.certainty[i] = static_cast<std::uint8_t>(u[1]);
        continue;
      }
      ++work.cells_analysed;
      Verdict verdict;
      if (step_on) {
        work.step_cells_compared += static_cast<std::uint64_t>(patch);
        double e = zmax[i] - zmin[i];
        if (plane_step_on && e >= hgt / 3.0) e = std::min(e, plane_step[i]);
        out.step[i] = static_cast<float>(e);
        if (e >= hgt / 3.0)
          verdict.consider(e >= hgt ? p.step_obst[0] : byteOf(127.0 * (1.0 - e / hgt)),
                           p.step_obst[1]);
      }
      if (rough_on) {
        const double r = out.roughness[i];
        if (r >= f * hgt / 3.0)
          verdict.consider(f * r >= hgt ? p.rough_obst[0] : byteOf(255.0 * (1.0 - f * r / hgt)),
                           p.rough_obst[1]);
      }
      if (pitch_on) {
        const double s = out.slope[i];
        verdict.consider(
            s >= p.max_pitch ? p.pitch_obst[0] : byteOf(255.0 * (1.0 - s / p.max_pitch)),
            p.pitch_obst[1]);
      }
      if (border_on) {
        work.border_cells_checked += 8;
        bool next_to_unknown = false;
        for (int dy = -1; dy <= 1 && !next_to_unknown; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            if (dx == 0 && dy == 0) continue;
            const int jx = ix + dx, jy = iy + dy;
            if (!m.inside(jx, jy) || m.unknown[m.index(jx, jy)]) {
              next_to_unknown = true;
              break;
            }
          }
        if (next_to_unknown) verdict.consider(p.border[0], p.border[1]);
      }
      m.goodness[i] = static_cast<std::uint8_t>(verdict.goodness);
      m.certainty[i] = static_cast<std::uint8_t>(verdict.certainty);
    }
  }
  timer.lap(GestaltStage::kTraversability);

  // Very large grids do not keep their buffers (about 120 bytes a cell).
  if (cells > kScratchKeptCells) tmp = Scratch{};

  if (work_out) {
    work_out->plane_cells += work.plane_cells;
    work_out->useful_cells += work.useful_cells;
    work_out->patch_cells_merged += work.patch_cells_merged;
    work_out->planes_fitted += work.planes_fitted;
    work_out->outlier_cells_tested += work.outlier_cells_tested;
    work_out->cells_analysed += work.cells_analysed;
    work_out->step_cells_compared += work.step_cells_compared;
    work_out->border_cells_checked += work.border_cells_checked;
  }
  return out;
}

}  // namespace ftsim::nav
