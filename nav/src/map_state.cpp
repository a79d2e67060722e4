// The moment grid: initialisation, scrolling, time-outs, adding points.
#include "ftsim/nav/map_state.h"

#include <algorithm>
#include <cmath>

#include "ftsim/base/check.h"
#include "internal.h"

namespace ftsim::nav {

bool MapState::cellOf(double x, double y, int* ix, int* iy) const {
  const double gx = (x - (x0 + static_cast<double>(origin_ix) * xstep)) / xstep;
  const double gy = (y - (y0 + static_cast<double>(origin_iy) * ystep)) / ystep;
  if (!(gx >= 0 && gy >= 0 && gx < xelts && gy < yelts)) return false;
  *ix = std::min(static_cast<int>(gx), xelts - 1);
  *iy = std::min(static_cast<int>(gy), yelts - 1);
  return true;
}

bool MapState::consistent() const {
  const std::size_t n = cellCount();
  return xelts > 0 && yelts > 0 && moments.size() == n && goodness.size() == n &&
         certainty.size() == n && unknown.size() == n && idle.size() == n;
}

std::vector<std::uint8_t> canonicalBytes(const MapState& map) {
  std::vector<std::uint8_t> out;
  out.reserve(64 + map.cellCount() * (sizeof(CellMoments) + 7));
  detail::ByteSink s(out);
  s.put(map.xelts);
  s.put(map.yelts);
  s.put(map.x0);
  s.put(map.y0);
  s.put(map.xstep);
  s.put(map.ystep);
  s.put(map.origin_ix);
  s.put(map.origin_iy);
  s.put(map.cycle);
  s.putVector(map.moments);
  s.putVector(map.goodness);
  s.putVector(map.certainty);
  s.putVector(map.unknown);
  s.putVector(map.idle);
  return out;
}

namespace {

// The lattice origin that puts the rover's cell at (xelts/2, yelts/2).
std::int64_t centredOrigin(double rover, double anchor, double step, int elts) {
  return static_cast<std::int64_t>(std::floor((rover - anchor) / step)) - elts / 2;
}

void clearCell(const GestaltParams& p, MapState& m, std::size_t i) {
  m.moments[i] = CellMoments{};
  m.goodness[i] = static_cast<std::uint8_t>(p.unknown[0]);
  m.certainty[i] = static_cast<std::uint8_t>(p.unknown[1]);
  m.unknown[i] = 1;
  m.idle[i] = 0;
}

// Moves the contents of a row-major w×h grid so that new (ix, iy) holds old
// (ix + dx, iy + dy); cells with no source get `fill`.
template <class T>
void shiftGrid(std::vector<T>& g, int w, int h, std::int64_t dx, std::int64_t dy, const T& fill) {
  if (dx == 0 && dy == 0) return;
  if (std::abs(dx) >= w || std::abs(dy) >= h) {
    std::fill(g.begin(), g.end(), fill);
    return;
  }
  const int sx = static_cast<int>(dx), sy = static_cast<int>(dy);
  auto moveRow = [&](int dst_row, int src_row) {
    T* dst = g.data() + static_cast<std::size_t>(dst_row) * w;
    const T* src = g.data() + static_cast<std::size_t>(src_row) * w;
    const int n = w - std::abs(sx);
    if (sx >= 0)
      std::copy(src + sx, src + sx + n, dst);  // dst <= src: forward copy is safe
    else
      std::copy_backward(src, src + n, dst - sx + n);
    if (sx >= 0)
      std::fill(dst + n, dst + w, fill);
    else
      std::fill(dst, dst - sx, fill);
  };
  if (sy >= 0) {
    for (int iy = 0; iy + sy < h; ++iy) moveRow(iy, iy + sy);
    std::fill(g.begin() + static_cast<std::ptrdiff_t>(h - sy) * w, g.end(), fill);
  } else {
    for (int iy = h - 1; iy + sy >= 0; --iy) moveRow(iy, iy + sy);
    std::fill(g.begin(), g.begin() + static_cast<std::ptrdiff_t>(-sy) * w, fill);
  }
}

}  // namespace

MapState initMap(const GestaltParams& p, const vision::Pose& estimate) {
  MapState m;
  m.xelts = p.xelts();
  m.yelts = p.yelts();
  m.x0 = p.x0;
  m.y0 = p.y0;
  m.xstep = p.xstep;
  m.ystep = p.ystep;
  m.origin_ix = centredOrigin(estimate.x, p.x0, p.xstep, m.xelts);
  m.origin_iy = centredOrigin(estimate.y, p.y0, p.ystep, m.yelts);
  const std::size_t n = m.cellCount();
  m.moments.assign(n, CellMoments{});
  m.goodness.assign(n, static_cast<std::uint8_t>(p.unknown[0]));
  m.certainty.assign(n, static_cast<std::uint8_t>(p.unknown[1]));
  m.unknown.assign(n, 1);
  m.idle.assign(n, 0);
  return m;
}

namespace detail {

void recentreMap(const GestaltParams& p, MapState& m, double rx, double ry,
                 GestaltWorkCounts& work) {
  const std::int64_t ox = centredOrigin(rx, m.x0, m.xstep, m.xelts);
  const std::int64_t oy = centredOrigin(ry, m.y0, m.ystep, m.yelts);
  const std::int64_t dx = ox - m.origin_ix, dy = oy - m.origin_iy;
  const int w = m.xelts, h = m.yelts;
  work.grid_cells += m.cellCount();
  if (dx != 0 || dy != 0) {
    const std::int64_t kept_x = std::max<std::int64_t>(0, w - std::abs(dx));
    const std::int64_t kept_y = std::max<std::int64_t>(0, h - std::abs(dy));
    work.cells_scrolled_in += m.cellCount() - static_cast<std::uint64_t>(kept_x * kept_y);
    shiftGrid(m.moments, w, h, dx, dy, CellMoments{});
    shiftGrid(m.goodness, w, h, dx, dy, static_cast<std::uint8_t>(p.unknown[0]));
    shiftGrid(m.certainty, w, h, dx, dy, static_cast<std::uint8_t>(p.unknown[1]));
    shiftGrid(m.unknown, w, h, dx, dy, std::uint8_t{1});
    shiftGrid(m.idle, w, h, dx, dy, std::uint32_t{0});
    m.origin_ix = ox;
    m.origin_iy = oy;
  }
  // grid-dist-timeout: throw out data whose cell centre is too far away.
  const double r2 = p.grid_dist_timeout * p.grid_dist_timeout;
  for (int iy = 0; iy < h; ++iy) {
    const double ey = m.cellCenterY(iy) - ry;
    for (int ix = 0; ix < w; ++ix) {
      const std::size_t i = m.index(ix, iy);
      if (m.moments[i].n == 0) continue;
      const double ex = m.cellCenterX(ix) - rx;
      if (ex * ex + ey * ey > r2) {
        clearCell(p, m, i);
        ++work.cells_timed_out;
      }
    }
  }
}

void accumulatePoints(MapState& m, const PointBins& points, std::vector<std::uint8_t>& touched,
                      GestaltWorkCounts& work) {
  const std::size_t n_pts = points.size;
  const std::int32_t* const cell = points.cell;
  const double *const ox = points.x, *const oy = points.y, *const oz = points.z;
  // Successive points of a range image mostly fall in the same cell, so
  // each run of them is summed in registers (no store-to-load chain through
  // the cell) and then added to the cell.
  std::uint64_t added = 0;
  std::size_t k = 0;
  while (k < n_pts) {
    const std::int32_t i = cell[k];
    if (i == kOffGrid) {
      ++k;
      continue;
    }
    double n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, syy = 0, szz = 0, sxy = 0, sxz = 0, syz = 0;
    for (; k < n_pts && cell[k] == i; ++k) {
      const double x = ox[k], y = oy[k], z = oz[k];
      n += 1;
      sx += x;
      sy += y;
      sz += z;
      sxx += x * x;
      syy += y * y;
      szz += z * z;
      sxy += x * y;
      sxz += x * z;
      syz += y * z;
    }
    CellMoments& c = m.moments[static_cast<std::size_t>(i)];
    c.n += n;
    c.sx += sx;
    c.sy += sy;
    c.sz += sz;
    c.sxx += sxx;
    c.syy += syy;
    c.szz += szz;
    c.sxy += sxy;
    c.sxz += sxz;
    c.syz += syz;
    touched[static_cast<std::size_t>(i)] = 1;
    added += static_cast<std::uint64_t>(n);
  }
  work.points_added += added;
  work.points_off_grid += n_pts - added;
}

void ageCells(const GestaltParams& p, MapState& m, const std::vector<std::uint8_t>& touched,
              GestaltWorkCounts& work) {
  const auto max_idles = static_cast<std::uint32_t>(p.max_idles);
  for (std::size_t i = 0; i < m.cellCount(); ++i) {
    if (m.moments[i].n == 0) continue;
    ++work.cells_aged;
    if (touched[i]) {
      m.idle[i] = 0;
    } else if (++m.idle[i] >= max_idles) {
      clearCell(p, m, i);
      ++work.cells_idled_out;
    }
  }
}

}  // namespace detail
}  // namespace ftsim::nav
