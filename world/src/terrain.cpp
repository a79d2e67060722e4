#include "ftsim/world/terrain.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "ftsim/base/check.h"

namespace ftsim::world {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Cells a ray cleared by a cone walks one by one before the block levels.
constexpr int kFineCells = 6;

// Block sizes [cells] per level and their inverses (powers of two: exact).
constexpr auto kBlockSize = [] {
  std::array<double, 32> s{};
  for (int k = 0; k < 32; ++k) s[static_cast<std::size_t>(k)] = static_cast<double>(1ull << k);
  return s;
}();
constexpr auto kInvBlockSize = [] {
  std::array<double, 32> s{};
  for (int k = 0; k < 32; ++k)
    s[static_cast<std::size_t>(k)] = 1.0 / static_cast<double>(1ull << k);
  return s;
}();

// The smallest τ in [0, tau_max] with A·τ² + B·τ + C = 0, given C > 0 (the ray
// starts above the patch); ∞ if none.
double firstRoot(double a, double b, double c, double tau_max) {
  if (a == 0) {
    if (b >= 0) return kInf;
    const double tau = -c / b;
    return tau <= tau_max ? tau : kInf;
  }
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return kInf;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  double r1 = q / a;
  double r2 = q != 0 ? c / q : kInf;
  if (r1 > r2) std::swap(r1, r2);
  if (r1 >= 0 && r1 <= tau_max) return r1;
  if (r2 >= 0 && r2 <= tau_max) return r2;
  return kInf;
}

// The first τ in [0, tau_max] at which the ray, entering the cell with
// corner heights h00…h11 at fractional position (s, r) and height za and
// moving (du, dv, dz) per unit t (cells, cells, m), meets its bilinear patch;
// 0 if it starts on or under it, ∞ if it leaves first.
inline double cellRoot(double h00, double h10, double h01, double h11, double s, double r,
                       double za, double du, double dv, double dz, double tau_max) {
  const double e1 = h10 - h00, e2 = h01 - h00, e3 = h00 - h10 - h01 + h11;
  const double c = za - (h00 + e1 * s + e2 * r + e3 * s * r);
  if (c <= 0) return 0;
  const double a = -e3 * du * dv;
  const double b = dz - e1 * du - e2 * dv - e3 * (s * dv + r * du);
  return firstRoot(a, b, c, tau_max);
}

}  // namespace

Heightfield::Heightfield(int nx, int ny, double cell) : nx_(nx), ny_(ny), cell_(cell) {
  FTSIM_CHECK(nx >= 2 && ny >= 2 && cell > 0, "a heightfield needs 2 x 2 samples and a cell > 0");
  h_.assign(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), 0.0f);
}

double Heightfield::heightAt(double x, double y) const {
  const double u = std::clamp(x / cell_, 0.0, static_cast<double>(nx_ - 1));
  const double v = std::clamp(y / cell_, 0.0, static_cast<double>(ny_ - 1));
  const int i = std::min(static_cast<int>(u), nx_ - 2);
  const int j = std::min(static_cast<int>(v), ny_ - 2);
  const double s = u - i, r = v - j;
  const double h00 = (*this)(i, j), h10 = (*this)(i + 1, j);
  const double h01 = (*this)(i, j + 1), h11 = (*this)(i + 1, j + 1);
  return (1 - r) * ((1 - s) * h00 + s * h10) + r * ((1 - s) * h01 + s * h11);
}

Vec2 Heightfield::gradientAt(double x, double y) const {
  const double u = std::clamp(x / cell_, 0.0, static_cast<double>(nx_ - 1));
  const double v = std::clamp(y / cell_, 0.0, static_cast<double>(ny_ - 1));
  const int i = std::min(static_cast<int>(u), nx_ - 2);
  const int j = std::min(static_cast<int>(v), ny_ - 2);
  const double s = u - i, r = v - j;
  const double h00 = (*this)(i, j), h10 = (*this)(i + 1, j);
  const double h01 = (*this)(i, j + 1), h11 = (*this)(i + 1, j + 1);
  return Vec2(((1 - r) * (h10 - h00) + r * (h11 - h01)) / cell_,
              ((1 - s) * (h01 - h00) + s * (h11 - h10)) / cell_);
}

Terrain::Terrain(Heightfield heights, GroundPlane outside)
    : hf_(std::move(heights)), plane_(outside) {
  FTSIM_CHECK(hf_.nx() >= 2 && hf_.ny() >= 2, "terrain needs a heightfield");
  const auto s = hf_.samples();
  const auto [lo, hi] = std::minmax_element(s.begin(), s.end());
  zmin_ = *lo;
  zmax_ = *hi;
  // Level 1: blocks of 2 x 2 cells, i.e. up to 3 x 3 samples.
  const int ncx = hf_.nx() - 1, ncy = hf_.ny() - 1;
  Level first;
  first.nx = (ncx + 1) / 2;
  first.ny = (ncy + 1) / 2;
  first.lo.resize(static_cast<std::size_t>(first.nx) * static_cast<std::size_t>(first.ny));
  first.hi.resize(first.lo.size());
  for (int bj = 0; bj < first.ny; ++bj)
    for (int bi = 0; bi < first.nx; ++bi) {
      float mn = std::numeric_limits<float>::max(), mx = std::numeric_limits<float>::lowest();
      for (int j = 2 * bj; j <= std::min(2 * bj + 2, ncy); ++j)
        for (int i = 2 * bi; i <= std::min(2 * bi + 2, ncx); ++i) {
          mn = std::min(mn, hf_(i, j));
          mx = std::max(mx, hf_(i, j));
        }
      const std::size_t k = static_cast<std::size_t>(bj) * static_cast<std::size_t>(first.nx) +
                            static_cast<std::size_t>(bi);
      first.lo[k] = mn;
      first.hi[k] = mx;
    }
  levels_.push_back(std::move(first));
  while (levels_.back().nx > 1 || levels_.back().ny > 1) {
    FTSIM_CHECK(levels_.size() < 30, "heightfield too large for the block levels");
    const Level& c = levels_.back();
    Level p;
    p.nx = (c.nx + 1) / 2;
    p.ny = (c.ny + 1) / 2;
    p.lo.resize(static_cast<std::size_t>(p.nx) * static_cast<std::size_t>(p.ny));
    p.hi.resize(p.lo.size());
    for (int bj = 0; bj < p.ny; ++bj)
      for (int bi = 0; bi < p.nx; ++bi) {
        float mn = std::numeric_limits<float>::max(), mx = std::numeric_limits<float>::lowest();
        for (int j = 2 * bj; j <= std::min(2 * bj + 1, c.ny - 1); ++j)
          for (int i = 2 * bi; i <= std::min(2 * bi + 1, c.nx - 1); ++i) {
            const std::size_t k = static_cast<std::size_t>(j) * static_cast<std::size_t>(c.nx) +
                                  static_cast<std::size_t>(i);
            mn = std::min(mn, c.lo[k]);
            mx = std::max(mx, c.hi[k]);
          }
        const std::size_t k = static_cast<std::size_t>(bj) * static_cast<std::size_t>(p.nx) +
                              static_cast<std::size_t>(bi);
        p.lo[k] = mn;
        p.hi[k] = mx;
      }
    levels_.push_back(std::move(p));
  }
  inv_cell_ = 1.0 / hf_.cell();
  lnx_ = {ncx};
  lny_ = {ncy};
  loff_ = {0};
  for (const Level& l : levels_) {
    lnx_.push_back(l.nx);
    lny_.push_back(l.ny);
    loff_.push_back(hi_all_.size());
    hi_all_.insert(hi_all_.end(), l.hi.begin(), l.hi.end());
    lo_all_.insert(lo_all_.end(), l.lo.begin(), l.lo.end());
  }
  // The 3 × 3 neighbourhood max of every block, level by level (separable).
  hi3_all_.resize(hi_all_.size());
  for (std::size_t l = 1; l < lnx_.size(); ++l) {
    const std::size_t w = static_cast<std::size_t>(lnx_[l]), hgt = static_cast<std::size_t>(lny_[l]);
    const float* src = hi_all_.data() + loff_[l];
    float* dst = hi3_all_.data() + loff_[l];
    std::vector<float> rows(w * hgt);
    for (std::size_t j = 0; j < hgt; ++j)
      for (std::size_t i = 0; i < w; ++i) {
        float m = src[j * w + i];
        if (i > 0) m = std::max(m, src[j * w + i - 1]);
        if (i + 1 < w) m = std::max(m, src[j * w + i + 1]);
        rows[j * w + i] = m;
      }
    for (std::size_t j = 0; j < hgt; ++j)
      for (std::size_t i = 0; i < w; ++i) {
        float m = rows[j * w + i];
        if (j > 0) m = std::max(m, rows[(j - 1) * w + i]);
        if (j + 1 < hgt) m = std::max(m, rows[(j + 1) * w + i]);
        dst[j * w + i] = m;
      }
  }
  for (Level& l : levels_) {  // kept once, concatenated
    std::vector<float>().swap(l.lo);
    std::vector<float>().swap(l.hi);
  }
}

float Terrain::blockMin(int level, int bi, int bj) const {
  const auto l = static_cast<std::size_t>(level);
  return lo_all_[loff_[l] + static_cast<std::size_t>(bj) * static_cast<std::size_t>(lnx_[l]) +
                 static_cast<std::size_t>(bi)];
}

float Terrain::blockMax(int level, int bi, int bj) const {
  const auto l = static_cast<std::size_t>(level);
  return hi_all_[loff_[l] + static_cast<std::size_t>(bj) * static_cast<std::size_t>(lnx_[l]) +
                 static_cast<std::size_t>(bi)];
}

double Terrain::height(double x, double y) const {
  return hf_.contains(x, y) ? hf_.heightAt(x, y) : plane_.at(x, y);
}

Vec3 Terrain::normal(double x, double y) const {
  const Vec2 g = hf_.contains(x, y) ? hf_.gradientAt(x, y) : Vec2(plane_.gx, plane_.gy);
  return Vec3(-g.x(), -g.y(), 1).normalized();
}

// The general case of shadingNormal (the header inlines the interior).
Vec3 Terrain::shadingNormalAnywhere(double x, double y) const {
  if (!hf_.contains(x, y)) return Vec3(-plane_.gx, -plane_.gy, 1).normalized();
  const int nx = hf_.nx(), ny = hf_.ny();
  const double u = x * inv_cell_, v = y * inv_cell_;
  const int i = std::min(static_cast<int>(u), nx - 2), j = std::min(static_cast<int>(v), ny - 2);
  const double s = u - i, r = v - j;
  double gx[4], gy[4];  // at corners (i, j), (i+1, j), (i, j+1), (i+1, j+1), ×2 cells
  if (i >= 1 && j >= 1 && i + 2 < nx && j + 2 < ny) {
    // Interior: central differences from the 4 × 4 samples around the cell.
    const std::size_t w = static_cast<std::size_t>(nx);
    const float* p =
        hf_.samples().data() + static_cast<std::size_t>(j) * w + static_cast<std::size_t>(i);
    gx[0] = p[1] - p[-1];
    gx[1] = p[2] - p[0];
    gx[2] = p[w + 1] - p[w - 1];
    gx[3] = p[w + 2] - p[w];
    gy[0] = p[w] - p[-static_cast<std::ptrdiff_t>(w)];
    gy[1] = p[w + 1] - p[1 - static_cast<std::ptrdiff_t>(w)];
    gy[2] = p[2 * w] - p[0];
    gy[3] = p[2 * w + 1] - p[1];
  } else {
    // At the edges: one-sided differences, scaled to two cells.
    for (int k = 0; k < 4; ++k) {
      const int a = i + (k & 1), b = j + (k >> 1);
      const int a0 = std::max(a - 1, 0), a1 = std::min(a + 1, nx - 1);
      const int b0 = std::max(b - 1, 0), b1 = std::min(b + 1, ny - 1);
      gx[k] = (hf_(a1, b) - hf_(a0, b)) * 2.0 / (a1 - a0);
      gy[k] = (hf_(a, b1) - hf_(a, b0)) * 2.0 / (b1 - b0);
    }
  }
  const double w00 = (1 - s) * (1 - r), w10 = s * (1 - r), w01 = (1 - s) * r, w11 = s * r;
  const double half = 0.5 * inv_cell_;
  const double ggx = (w00 * gx[0] + w10 * gx[1] + w01 * gx[2] + w11 * gx[3]) * half;
  const double ggy = (w00 * gy[0] + w10 * gy[1] + w01 * gy[2] + w11 * gy[3]) * half;
  return Vec3(-ggx, -ggy, 1).normalized();
}

ShadowMap::ShadowMap(const Terrain& terrain, const Vec3& sun) {
  const Heightfield& hf = terrain.heights();
  nx_ = hf.nx();
  ny_ = hf.ny();
  cell_ = hf.cell();
  depth_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), 0.0f);
  const double horiz = std::hypot(sun.x(), sun.y());
  if (sun.z() <= 0) {  // the sun is down: everything is in shadow
    night_ = true;
    return;
  }
  if (horiz < 1e-9) return;  // overhead: no shadows
  const double tan_e = sun.z() / horiz;
  // Direction the light travels, horizontally.
  const double tx = -sun.x() / horiz, ty = -sun.y() / horiz;
  const bool along_x = std::abs(tx) >= std::abs(ty);
  const int si = tx >= 0 ? 1 : -1, sj = ty >= 0 ? 1 : -1;
  // Moving one cell along the major axis, the light moves `r` cells (|r| <= 1)
  // along the other and its shadow ceiling drops by `drop`.
  const double r = along_x ? ty / std::abs(tx) : tx / std::abs(ty);
  const double drop = cell_ * std::sqrt(1 + r * r) * tan_e;
  const std::size_t w = static_cast<std::size_t>(nx_);
  std::vector<float> prev(w), cur(w);
  // Rows in the order the light reaches them; the upstream samples of a row
  // are in the previous row (y-major) or in it and the previous row (x-major).
  const int jb = (along_x ? r >= 0 : sj > 0) ? 0 : ny_ - 1;
  const int jstep = jb == 0 ? 1 : -1;
  for (int n = 0; n < ny_; ++n) {
    const int j = jb + n * jstep;
    const bool first_row = n == 0;
    if (along_x) {
      const int ib = si > 0 ? 0 : nx_ - 1;
      const double f = std::abs(r);  // weight of the previous row
      for (int m = 0; m < nx_; ++m) {
        const int i = ib + m * si;
        const float h = hf(i, j);
        float ceiling = h, depth = 0;
        if (m > 0 && (!first_row || f == 0)) {
          const std::size_t up = static_cast<std::size_t>(i - si);
          const double s_up = (1 - f) * cur[up] + (f > 0 ? f * prev[up] : 0.0) - drop;
          if (s_up > h) {
            ceiling = static_cast<float>(s_up);
            depth = static_cast<float>(s_up - h);
          }
        }
        cur[static_cast<std::size_t>(i)] = ceiling;
        depth_[static_cast<std::size_t>(j) * w + static_cast<std::size_t>(i)] = depth;
      }
    } else {
      for (int i = 0; i < nx_; ++i) {
        const float h = hf(i, j);
        float ceiling = h, depth = 0;
        const double xu = i - r;  // upstream position in the previous row
        if (!first_row && xu >= 0 && xu <= nx_ - 1) {
          const int i0 = std::min(static_cast<int>(xu), nx_ - 2);
          const double f = xu - i0;
          const double s_up = (1 - f) * prev[static_cast<std::size_t>(i0)] +
                              f * prev[static_cast<std::size_t>(i0) + 1] - drop;
          if (s_up > h) {
            ceiling = static_cast<float>(s_up);
            depth = static_cast<float>(s_up - h);
          }
        }
        cur[static_cast<std::size_t>(i)] = ceiling;
        depth_[static_cast<std::size_t>(j) * w + static_cast<std::size_t>(i)] = depth;
      }
    }
    std::swap(prev, cur);
  }
}

double Terrain::planeHit(const Vec3& o, const Vec3& d, double t_max) const {
  const double den = d.z() - plane_.gx * d.x() - plane_.gy * d.y();
  if (!(den < 0)) return kInf;
  const double t = (plane_.at(o.x(), o.y()) - o.z()) / den;
  if (!(t >= 0) || t > t_max) return kInf;
  const Vec3 p = o + t * d;
  return hf_.contains(p.x(), p.y()) ? kInf : t;
}

// Walks the blocks the ray crosses for t in [t, t_end] (which lies inside the
// grid), descending into blocks whose max the ray reaches and skipping the
// others. Returns the first hit t (for shadow rays: some t at which the ray is
// known to be under the ground), or ∞.
template <bool kShadow>
double Terrain::march(const Vec3& o, const Vec3& d, const Vec3& inv_d, double t, double t_end,
                      int start_level, int fine_cells) const {
  const double cell = hf_.cell(), inv_cell = inv_cell_;
  const double ou = o.x() * inv_cell, ov = o.y() * inv_cell, oz = o.z();
  const double du = d.x() * inv_cell, dv = d.y() * inv_cell, dz = d.z();
  // Next-boundary offsets: a block [b·size, (b+1)·size) is left at
  // (b + cu)·size along u. With du == 0 the huge inverse keeps tu beyond any t.
  const int su = du >= 0 ? 1 : -1, sv = dv >= 0 ? 1 : -1;
  const int cu = du >= 0 ? 1 : 0, cv = dv >= 0 ? 1 : 0;
  const double inv_du = d.x() != 0 ? inv_d.x() * cell : 1e300;
  const double inv_dv = d.y() != 0 ? inv_d.y() * cell : 1e300;
  const double inv_dz = inv_d.z();
  const int* const lnx = lnx_.data();
  const int* const lny = lny_.data();
  const std::size_t* const loff = loff_.data();
  const float* const hi_all = hi_all_.data();
  const float* const lo_all = lo_all_.data();
  const int top = levels();
  const float* const h = hf_.samples().data();
  const std::size_t stride = static_cast<std::size_t>(hf_.nx());

  // Truncation is the floor here: anything below 0 clamps to cell 0.
  const int ci = std::clamp(static_cast<int>(ou + t * du), 0, lnx[0] - 1);
  const int cj = std::clamp(static_cast<int>(ov + t * dv), 0, lny[0] - 1);
  int level = std::clamp(start_level, 0, top);
  int bi = ci >> level, bj = cj >> level;
  double za = oz + t * dz;  // the ray's height at t
  if (level == 0 && fine_cells > 0) {
    // Cell by cell first (a ray known to be clear up to t usually meets the
    // ground within a few cells): the level-0 steps below, without the
    // level bookkeeping.
    const float* p = h + static_cast<std::size_t>(bj) * stride + static_cast<std::size_t>(bi);
    const std::ptrdiff_t step_v = sv * static_cast<std::ptrdiff_t>(stride);
    const unsigned ncx = static_cast<unsigned>(lnx[0]), ncy = static_cast<unsigned>(lny[0]);
    double tu = ((bi + cu) * 1.0 - ou) * inv_du;
    double tv = ((bj + cv) * 1.0 - ov) * inv_dv;
    for (int n = 0; n < fine_cells; ++n) {
      const double te = std::min(std::min(tu, tv), t_end);
      const double zb = oz + te * dz;
      const float f00 = p[0], f10 = p[1], f01 = p[stride], f11 = p[stride + 1];
      if (std::min(za, zb) <= std::max(std::max(f00, f10), std::max(f01, f11))) {
        if constexpr (kShadow) {
          if (std::max(za, zb) < std::min(std::min(f00, f10), std::min(f01, f11))) return t;
        }
        const double tau = cellRoot(f00, f10, f01, f11, ou + t * du - bi, ov + t * dv - bj, za, du,
                                    dv, dz, te - t);
        if (tau < kInf) return t + tau;
      }
      if (te >= t_end) return kInf;
      t = te;
      za = zb;
      if (tu <= tv) {
        bi += su;
        if (static_cast<unsigned>(bi) >= ncx) return kInf;
        p += su;
        tu = ((bi + cu) * 1.0 - ou) * inv_du;
      } else {
        bj += sv;
        if (static_cast<unsigned>(bj) >= ncy) return kInf;
        p += step_v;
        tv = ((bj + cv) * 1.0 - ov) * inv_dv;
      }
    }
  }
  // The walk through the levels. Per level: the block size and the level's
  // maxima; per block, the t at which the ray leaves it along u and along v
  // (recomputed only for the axis it moved along).
  double size = 0, tu = 0, tv = 0;
  const float* hl = nullptr;
  std::size_t nxl = 0;
  unsigned nxu = 0, nyu = 0;
  auto enter = [&] {
    size = kBlockSize[level];
    hl = hi_all + loff[level];
    nxl = static_cast<std::size_t>(lnx[level]);
    nxu = static_cast<unsigned>(lnx[level]);
    nyu = static_cast<unsigned>(lny[level]);
    tu = ((bi + cu) * size - ou) * inv_du;
    tv = ((bj + cv) * size - ov) * inv_dv;
  };
  enter();
  for (;;) {
    const double te = std::min(std::min(tu, tv), t_end);
    const double zb = oz + te * dz;
    const double zlo = std::min(za, zb);
    if (level == 0) {
      const float* p = h + static_cast<std::size_t>(bj) * stride + static_cast<std::size_t>(bi);
      const float f00 = p[0], f10 = p[1], f01 = p[stride], f11 = p[stride + 1];
      if (zlo <= std::max(std::max(f00, f10), std::max(f01, f11))) {
        if constexpr (kShadow) {
          if (std::max(za, zb) < std::min(std::min(f00, f10), std::min(f01, f11))) return t;
        }
        const double tau = cellRoot(f00, f10, f01, f11, ou + t * du - bi, ov + t * dv - bj, za, du,
                                    dv, dz, te - t);
        if (tau < kInf) return t + tau;
      }
    } else {
      const std::size_t k = static_cast<std::size_t>(bj) * nxl + static_cast<std::size_t>(bi);
      const double hmax = hl[k];
      if (zlo <= hmax) {
        if constexpr (kShadow) {
          if (std::max(za, zb) < lo_all[loff[level] + k]) return t;
        }
        // A descending ray is clear of the block until it sinks to its max.
        if (za > hmax) {
          t = (hmax - oz) * inv_dz;
          za = oz + t * dz;
        }
        --level;
        const double inv_half = kInvBlockSize[level];
        const int ui = static_cast<int>((ou + t * du) * inv_half);
        const int vj = static_cast<int>((ov + t * dv) * inv_half);
        bi = std::clamp(ui, 2 * bi, std::min(2 * bi + 1, lnx[level] - 1));
        bj = std::clamp(vj, 2 * bj, std::min(2 * bj + 1, lny[level] - 1));
        enter();
        continue;
      }
    }
    if (te >= t_end) return kInf;
    t = te;
    za = zb;
    // Into the next block; up a level when that leaves the parent block.
    if (tu <= tv) {
      const int old = bi;
      bi += su;
      if (static_cast<unsigned>(bi) >= nxu) return kInf;
      if (level < top && (bi ^ old) > 1) {
        ++level;
        bi >>= 1;
        bj >>= 1;
        enter();
      } else {
        tu = ((bi + cu) * size - ou) * inv_du;
      }
    } else {
      const int old = bj;
      bj += sv;
      if (static_cast<unsigned>(bj) >= nyu) return kInf;
      if (level < top && (bj ^ old) > 1) {
        ++level;
        bi >>= 1;
        bj >>= 1;
        enter();
      } else {
        tv = ((bj + cv) * size - ov) * inv_dv;
      }
    }
  }
}

namespace {
// Componentwise 1/d (0 where d is 0: callers test d first).
Vec3 inverse(const Vec3& d) {
  return Vec3(d.x() != 0 ? 1 / d.x() : 0, d.y() != 0 ? 1 / d.y() : 0, d.z() != 0 ? 1 / d.z() : 0);
}

// Clips origin + t·dir to the grid's box in x and y and to z ≤ zmax; false if
// nothing is left.
bool clipToGrid(const Vec3& o, const Vec3& d, const Vec3& inv_d, double w, double l, double zmax,
                double* t0, double* t1) {
  for (int a = 0; a < 2; ++a) {
    const double hi = a == 0 ? w : l;
    if (d[a] != 0) {
      const double ta = (0 - o[a]) * inv_d[a], tb = (hi - o[a]) * inv_d[a];
      *t0 = std::max(*t0, std::min(ta, tb));
      *t1 = std::min(*t1, std::max(ta, tb));
    } else if (o[a] < 0 || o[a] > hi) {
      return false;
    }
  }
  if (d.z() < 0) {
    *t0 = std::max(*t0, (zmax - o.z()) * inv_d.z());
  } else if (d.z() > 0) {
    *t1 = std::min(*t1, (zmax - o.z()) * inv_d.z());
  } else if (o.z() > zmax) {
    return false;
  }
  return *t0 <= *t1;
}
}  // namespace

RayHit Terrain::castRay(const Vec3& o, const Vec3& d, double t_max) const {
  FTSIM_CHECK(o.allFinite() && d.allFinite(), "castRay needs a finite ray");
  RayHit hit;
  const double tp = planeHit(o, d, t_max);
  double t0 = 0, t1 = std::min(t_max, tp);
  double tg = kInf;
  const Vec3 inv_d = inverse(d);
  if (clipToGrid(o, d, inv_d, hf_.width(), hf_.length(), zmax_, &t0, &t1)) {
    // Start at blocks about a quarter of the way to where the ray would meet
    // the mean ground: any level is correct, this one needs the fewest steps.
    int level = levels();
    if (d.z() < 0) {
      const double reach = (o.z() - 0.5 * (zmin_ + zmax_)) * -inv_d.z() * d.head<2>().norm();
      const double cells = std::max(reach, 0.0) * inv_cell_ * (1.0 / 8);
      level = cells < 1 ? 0 : std::min(levels(), std::ilogb(cells));
    }
    tg = march<false>(o, d, inv_d, t0, t1, level);
  }
  hit.t = std::min(tg, tp);
  if (hit.hit()) {
    hit.point = o + hit.t * d;
    hit.inside = tg <= tp;
  }
  return hit;
}

RayHit Terrain::castRay(const Vec3& o, const Vec3& d, double t_max, double t_clear,
                        int start_level) const {
  FTSIM_CHECK(o.allFinite() && d.allFinite(), "castRay needs a finite ray");
  RayHit hit;
  const double w = hf_.width(), l = hf_.length();
  // From inside the grid's box the ray meets the plane outside only after
  // leaving the box: the plane is needed only when the grid has no hit.
  const bool from_inside = o.x() >= 0 && o.y() >= 0 && o.x() <= w && o.y() <= l;
  const double tp = from_inside ? kInf : planeHit(o, d, t_max);
  // The grid's box in x and y and z ≤ zmax, as clipToGrid.
  const Vec3 inv_d = inverse(d);
  double t0 = std::max(0.0, t_clear), t1 = std::min(t_max, tp);
  bool clear = true;
  if (d.x() != 0) {
    const double ta = (0 - o.x()) * inv_d.x(), tb = (w - o.x()) * inv_d.x();
    t0 = std::max(t0, std::min(ta, tb));
    t1 = std::min(t1, std::max(ta, tb));
  } else {
    clear = from_inside || (o.x() >= 0 && o.x() <= w);
  }
  if (d.y() != 0) {
    const double ta = (0 - o.y()) * inv_d.y(), tb = (l - o.y()) * inv_d.y();
    t0 = std::max(t0, std::min(ta, tb));
    t1 = std::min(t1, std::max(ta, tb));
  } else {
    clear = clear && (from_inside || (o.y() >= 0 && o.y() <= l));
  }
  if (d.z() < 0) {
    t0 = std::max(t0, (zmax_ - o.z()) * inv_d.z());
  } else if (d.z() > 0) {
    t1 = std::min(t1, (zmax_ - o.z()) * inv_d.z());
  } else {
    clear = clear && !(o.z() > zmax_);
  }
  const double tg =
      clear && t0 <= t1 ? march<false>(o, d, inv_d, t0, t1, start_level, kFineCells) : kInf;
  if (tg < kInf) {
    hit.t = tg;
    hit.inside = true;
  } else {
    hit.t = from_inside ? planeHit(o, d, t_max) : tp;
  }
  if (hit.hit()) hit.point = o + hit.t * d;
  return hit;
}

// The cone's axis c(t) = o + t·a walks the blocks like march(), testing the
// cone's lowest point over each stretch, (o_z − radius) + t·(a_z − spread),
// against the block's 3 × 3 neighbourhood max: while the cone's radius
// radius + spread·t is at most one block, every ray of the cone lies
// horizontally within that neighbourhood. A level too fine for the radius is
// left for its parent; the walk stops where it would have to descend below
// level 1 or below the radius, or where the axis leaves the grid.
Terrain::Clearance Terrain::coneClearance(const Vec3& o, const Vec3& a, double radius,
                                          double spread, double t_max, double t_known,
                                          int start_level) const {
  FTSIM_CHECK(o.allFinite() && a.allFinite() && radius >= 0 && spread >= 0 && t_known >= 0,
              "coneClearance needs a finite cone");
  const int top = levels();
  const double ozl = o.z() - radius, dzl = a.z() - spread;  // the lowest edge
  const double zmax = zmax_;
  double t = t_known, t_end = t_max;
  bool free_after = false;  // past t_end the cone is above every sample
  if (dzl < 0) {
    if (ozl > zmax) t = std::max(t, (zmax - ozl) / dzl);
  } else {
    if (ozl > zmax) return {kInf, top};
    if (dzl > 0) {
      const double tz = (zmax - ozl) / dzl;
      if (tz <= t_end) {
        t_end = tz;
        free_after = true;
      }
    }
  }
  if (t >= t_end) return {free_after ? kInf : t, top};
  // The axis inside the grid's box; from where it leaves, nothing is known.
  const double cell = hf_.cell(), inv_cell = inv_cell_;
  const double w = hf_.width(), l = hf_.length();
  for (int k = 0; k < 2; ++k) {
    const double hi = k == 0 ? w : l;
    if (a[k] != 0) {
      const double ta = (0 - o[k]) / a[k], tb = (hi - o[k]) / a[k];
      if (std::min(ta, tb) > t) return {t, top};
      if (std::max(ta, tb) < t_end) {
        t_end = std::max(ta, tb);
        free_after = false;
      }
    } else if (o[k] < 0 || o[k] > hi) {
      return {t, top};
    }
  }
  if (t >= t_end) return {free_after ? kInf : t, top};

  const double ou = o.x() * inv_cell, ov = o.y() * inv_cell;
  const double du = a.x() * inv_cell, dv = a.y() * inv_cell;
  const int su = du >= 0 ? 1 : -1, sv = dv >= 0 ? 1 : -1;
  const int cu = du >= 0 ? 1 : 0, cv = dv >= 0 ? 1 : 0;
  const double inv_du = a.x() != 0 ? cell / a.x() : 1e300;
  const double inv_dv = a.y() != 0 ? cell / a.y() : 1e300;
  const int* const lnx = lnx_.data();
  const int* const lny = lny_.data();
  const std::size_t* const loff = loff_.data();
  const float* const hi3 = hi3_all_.data();
  // Per level: the t up to which the cone's radius fits in one block.
  double t_fit[32];
  for (int k = 1; k <= top; ++k) {
    const double size = kBlockSize[k] * cell;
    t_fit[k] = radius >= size ? -kInf : spread > 0 ? (size - radius) / spread : kInf;
  }
  t_fit[top] = kInf;  // one block holds the whole grid

  int level = std::clamp(start_level, 1, top);
  while (!(t < t_fit[level])) ++level;  // stops at top
  int bi = std::clamp(static_cast<int>(ou + t * du), 0, lnx[0] - 1) >> level;
  int bj = std::clamp(static_cast<int>(ov + t * dv), 0, lny[0] - 1) >> level;
  double za = ozl + t * dzl;
  for (;;) {
    const double size = kBlockSize[level];
    const double tu = ((bi + cu) * size - ou) * inv_du;
    const double tv = ((bj + cv) * size - ov) * inv_dv;
    const double te = std::min(std::min(tu, tv), t_end);
    const double tl = std::min(te, t_fit[level]);
    const double zb = ozl + tl * dzl;
    const double hmax =
        hi3[loff[level] + static_cast<std::size_t>(bj) * static_cast<std::size_t>(lnx[level]) +
            static_cast<std::size_t>(bi)];
    if (std::min(za, zb) <= hmax) {
      // Clear only until the lowest edge sinks to the max (dzl < 0 here).
      if (za > hmax) {
        t = (hmax - ozl) / dzl;
        za = ozl + t * dzl;
      }
      if (level == 1 || !(t < t_fit[level - 1])) return {t, level};
      --level;
      const double inv_half = kInvBlockSize[level];
      const int ui = static_cast<int>((ou + t * du) * inv_half);
      const int vj = static_cast<int>((ov + t * dv) * inv_half);
      bi = std::clamp(ui, 2 * bi, std::min(2 * bi + 1, lnx[level] - 1));
      bj = std::clamp(vj, 2 * bj, std::min(2 * bj + 1, lny[level] - 1));
      continue;
    }
    if (tl >= t_end) return {free_after ? kInf : t_end, level};
    t = tl;
    za = zb;
    if (tl < te) {  // the cone outgrew this level's blocks
      ++level;
      bi >>= 1;
      bj >>= 1;
      continue;
    }
    const int old_i = bi, old_j = bj;
    if (tu <= tv)
      bi += su;
    else
      bj += sv;
    if (static_cast<unsigned>(bi) >= static_cast<unsigned>(lnx[level]) ||
        static_cast<unsigned>(bj) >= static_cast<unsigned>(lny[level]))
      return {t, level};
    if (level < top && ((bi ^ old_i) | (bj ^ old_j)) > 1) {
      ++level;
      bi >>= 1;
      bj >>= 1;
    }
  }
}

bool Terrain::occluded(const Vec3& o, const Vec3& d, double t_max) const {
  FTSIM_CHECK(o.allFinite() && d.allFinite(), "occluded needs a finite ray");
  if (planeHit(o, d, t_max) < kInf) return true;
  double t0 = 0, t1 = t_max;
  const Vec3 inv_d = inverse(d);
  if (!clipToGrid(o, d, inv_d, hf_.width(), hf_.length(), zmax_, &t0, &t1)) return false;
  return march<true>(o, d, inv_d, t0, t1, 0) < kInf;
}

}  // namespace ftsim::world
