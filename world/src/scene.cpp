#include "ftsim/world/scene.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numbers>

#include "ftsim/base/check.h"
#include "ftsim/base/random.h"

namespace ftsim::world {
namespace {

constexpr double kDeg = std::numbers::pi / 180;
constexpr int kTile = 256;  // grain tile size (power of two)

double smooth(double f) { return f * f * (3 - 2 * f); }
double lerp(double a, double b, double w) { return a + w * (b - a); }

// One octave of lattice ("value") noise: a random value in [−1, 1] at each
// integer lattice point, smoothly interpolated. `seed` selects the lattice;
// the offset in the lattice is drawn from it so octaves do not line up.
struct Octave : detail::NoiseOctave {
  explicit Octave(const detail::NoiseOctave& o) : detail::NoiseOctave(o) {}
  Octave(std::uint64_t s, double wl, double amp) {
    seed = s;
    wavelength = wl;
    amplitude = amp;
    off_x = 1000 * unitFromBits(mix64(s ^ 0x1111));
    off_y = 1000 * unitFromBits(mix64(s ^ 0x2222));
  }
  static double lattice(std::uint64_t seed, std::int64_t i, std::int64_t j) {
    return 2 * unitFromBits(hash2(seed, i, j)) - 1;
  }
  double at(double x, double y) const {
    const double gx = x / wavelength + off_x, gy = y / wavelength + off_y;
    const double fi = std::floor(gx), fj = std::floor(gy);
    const auto i = static_cast<std::int64_t>(fi), j = static_cast<std::int64_t>(fj);
    const double wx = smooth(gx - fi), wy = smooth(gy - fj);
    const double a = lerp(lattice(seed, i, j), lattice(seed, i, j + 1), wy);
    const double b = lerp(lattice(seed, i + 1, j), lattice(seed, i + 1, j + 1), wy);
    return amplitude * lerp(a, b, wx);
  }
  // Adds the octave at every sample (i·cell, j·cell) of an nx × ny field.
  void addTo(std::vector<float>& field, int nx, int ny, double cell) const {
    const double s = cell / wavelength;
    const auto li0 = static_cast<std::int64_t>(std::floor(off_x));
    const auto li1 = static_cast<std::int64_t>(std::floor((nx - 1) * s + off_x)) + 1;
    const auto lj0 = static_cast<std::int64_t>(std::floor(off_y));
    const auto lj1 = static_cast<std::int64_t>(std::floor((ny - 1) * s + off_y)) + 1;
    const auto lnx = static_cast<std::size_t>(li1 - li0 + 1);
    std::vector<double> lat(lnx * static_cast<std::size_t>(lj1 - lj0 + 1));
    for (std::int64_t j = lj0; j <= lj1; ++j)
      for (std::int64_t i = li0; i <= li1; ++i)
        lat[static_cast<std::size_t>(j - lj0) * lnx + static_cast<std::size_t>(i - li0)] =
            lattice(seed, i, j);
    std::vector<std::size_t> col(static_cast<std::size_t>(nx));
    std::vector<double> wcol(static_cast<std::size_t>(nx));
    for (int i = 0; i < nx; ++i) {
      const double gx = i * s + off_x, fi = std::floor(gx);
      col[static_cast<std::size_t>(i)] =
          static_cast<std::size_t>(static_cast<std::int64_t>(fi) - li0);
      wcol[static_cast<std::size_t>(i)] = smooth(gx - fi);
    }
    std::vector<double> line(lnx);
    for (int j = 0; j < ny; ++j) {
      const double gy = j * s + off_y, fj = std::floor(gy);
      const std::size_t r = static_cast<std::size_t>(static_cast<std::int64_t>(fj) - lj0);
      const double wy = smooth(gy - fj);
      const double* l0 = &lat[r * lnx];
      const double* l1 = l0 + lnx;
      for (std::size_t i = 0; i < lnx; ++i) line[i] = lerp(l0[i], l1[i], wy);
      float* out = &field[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx)];
      for (int i = 0; i < nx; ++i) {
        const std::size_t c = col[static_cast<std::size_t>(i)];
        out[i] += static_cast<float>(amplitude *
                                     lerp(line[c], line[c + 1], wcol[static_cast<std::size_t>(i)]));
      }
    }
  }
};

std::vector<Octave> reliefOctaves(const TerrainParams& p, std::uint64_t seed) {
  std::vector<Octave> o;
  double wl = p.undulation_wavelength, amp = p.undulation_amplitude;
  for (int k = 0; k < p.undulation_octaves; ++k) {
    o.emplace_back(subSeed(seed, Stream::kRelief, static_cast<std::uint64_t>(k) + 1), wl, amp);
    wl *= 0.5;
    amp *= p.undulation_persistence;
  }
  return o;
}

// Soil texture octaves, normalised so their amplitudes sum to `contrast`.
std::vector<Octave> albedoOctaves(const AlbedoParams& p, std::uint64_t seed) {
  std::vector<Octave> o;
  double total = 0, amp = 1;
  for (int k = 0; k < p.octaves; ++k) {
    total += amp;
    amp *= p.persistence;
  }
  double wl = p.wavelength;
  amp = total > 0 ? p.contrast / total : 0;
  for (int k = 0; k < p.octaves; ++k) {
    o.emplace_back(subSeed(seed, Stream::kAlbedo, static_cast<std::uint64_t>(k) + 1), wl, amp);
    wl *= 0.5;
    amp *= p.persistence;
  }
  return o;
}

// log2(x) for x ≥ 1 within 0.01 (the exponent plus a quadratic in the
// mantissa): enough to pick and blend mip levels, and cheap.
double fastLog2(double x) {
  const auto bits = std::bit_cast<std::uint64_t>(x);
  const int e = static_cast<int>((bits >> 52) & 0x7FF) - 1023;
  const double y = static_cast<double>(bits & ((1ull << 52) - 1)) * 0x1.0p-52;  // [0, 1)
  return e + y * (1.3465735902799727 - 0.3465735902799727 * y);
}

// std::floor for |x| < 2^62 without a library call (baseline x86-64 has no
// rounding instruction): truncate, then step down for negative fractions.
inline double floorOf(double x) {
  const double t = static_cast<double>(static_cast<std::int64_t>(x));
  return t > x ? t - 1 : t;
}

// 2^-m for the mip levels.
constexpr auto kMipScale = [] {
  std::array<double, 64> s{};
  double v = 1;
  for (std::size_t m = 0; m < s.size(); ++m, v *= 0.5) s[m] = v;
  return s;
}();

float clampAlbedo(double a) { return static_cast<float>(std::clamp(a, 0.02, 0.95)); }

// Area of the union of the keep-out discs inside the yard [m²], by sampling.
double keepOutArea(std::span<const KeepOut> k, double width, double length) {
  if (k.empty()) return 0;
  double x0 = width, y0 = length, x1 = 0, y1 = 0;
  for (const auto& d : k) {
    x0 = std::min(x0, d.x - d.radius);
    y0 = std::min(y0, d.y - d.radius);
    x1 = std::max(x1, d.x + d.radius);
    y1 = std::max(y1, d.y + d.radius);
  }
  x0 = std::max(x0, 0.0);
  y0 = std::max(y0, 0.0);
  x1 = std::min(x1, width);
  y1 = std::min(y1, length);
  constexpr double kStep = 0.01;
  long inside = 0;
  for (double y = y0 + kStep / 2; y < y1; y += kStep)
    for (double x = x0 + kStep / 2; x < x1; x += kStep)
      for (const auto& d : k)
        if ((x - d.x) * (x - d.x) + (y - d.y) * (y - d.y) < d.radius * d.radius) {
          ++inside;
          break;
        }
  return static_cast<double>(inside) * kStep * kStep;
}

constexpr std::array<EnumName<Site>, 4> kSiteNames{{{Site::kPathfinder, "pathfinder"},
                                                    {Site::kGusev, "gusev"},
                                                    {Site::kInsight, "insight"},
                                                    {Site::kPhoenix, "phoenix"}}};

}  // namespace

double golombekQ(double k) { return 1.79 + 0.152 / k; }

double golombekArea(double k, double diameter) {
  if (k <= 0) return 0;
  return k * std::exp(-golombekQ(k) * diameter);
}

ParamCheck TerrainParams::validate() const {
  return firstError({
      checkRange("width", width, 0.1, 500.0),
      checkRange("length", length, 0.1, 500.0),
      checkRange("cell", cell, 0.001, 1.0),
      checkThat(width / cell >= 2 && length / cell >= 2, "cell", cell,
                "at most a third of the yard's width and length"),
      checkThat((width / cell + 1) * (length / cell + 1) <= 1e8, "cell", cell,
                "a spacing giving at most 1e8 heightfield samples"),
      checkRange("undulation-amplitude", undulation_amplitude, 0.0, 10.0),
      checkPositive("undulation-wavelength", undulation_wavelength),
      checkRange("undulation-octaves", undulation_octaves, 0, 20),
      checkRange("undulation-persistence", undulation_persistence, 0.0, 1.0),
      checkRange("slope-deg", slope_deg, 0.0, 45.0),
      checkRange("slope-azimuth-deg", slope_azimuth_deg, -360.0, 360.0),
      checkRange("edge-taper", edge_taper, 0.0, 100.0),
  });
}

ParamCheck AlbedoParams::validate() const {
  return firstError({
      checkRange("sand", sand, 0.02, 0.95),
      checkRange("contrast", contrast, 0.0, 0.99),
      checkPositive("wavelength", wavelength),
      checkRange("octaves", octaves, 0, 20),
      checkRange("persistence", persistence, 0.0, 1.0),
      checkRange("detail-contrast", detail_contrast, 0.0, 0.99),
      checkRange("detail-scale", detail_scale, 0.0005, 0.1),
  });
}

ParamCheck RockParams::validate() const {
  return firstError({
      checkRange("abundance", abundance, 0.0, 0.5),
      checkRange("min-diameter", min_diameter, 0.01, 10.0),
      checkThat(max_diameter > min_diameter && max_diameter <= 20, "max-diameter", max_diameter,
                "a value > min-diameter and <= 20"),
      checkThat(bin_width > 0 && bin_width <= max_diameter - min_diameter, "bin-width", bin_width,
                "a value > 0 and <= max-diameter - min-diameter"),
      checkRange("height-ratio", height_ratio, 0.2, 0.9),
      checkRange("height-ratio-spread", height_ratio_spread, 0.0, 0.5),
      checkThat(axis_ratio_min > 0 && axis_ratio_min <= 1, "axis-ratio-min", axis_ratio_min,
                "a value in (0, 1]"),
      checkRange("albedo", albedo, 0.02, 0.95),
      checkRange("albedo-spread", albedo_spread, 0.0, 0.5),
  });
}

ParamCheck YardParams::validate() const {
  if (auto e = terrain.validate()) return e->within("terrain");
  if (auto e = albedo.validate()) return e->within("albedo");
  if (auto e = rocks.validate()) return e->within("rocks");
  return std::nullopt;
}

std::span<const EnumName<Site>> enumNames(Site) { return kSiteNames; }

std::string_view toString(Site s) {
  for (const auto& n : kSiteNames)
    if (n.value == s) return n.name;
  return "?";
}

YardParams sitePreset(Site site) {
  YardParams p;
  switch (site) {
    case Site::kPathfinder:  // Ares Vallis flood plain: rocky, gently undulating
      p.rocks.abundance = 0.19;
      p.terrain.undulation_amplitude = 0.06;
      break;
    case Site::kGusev:  // Spirit's plains: moderate rocks, hollows
      p.rocks.abundance = 0.05;
      p.terrain.undulation_amplitude = 0.08;
      p.albedo.sand = 0.25;
      break;
    case Site::kInsight:  // Homestead hollow: smooth, few rocks
      p.rocks.abundance = 0.03;
      p.terrain.undulation_amplitude = 0.03;
      p.albedo.sand = 0.30;
      break;
    case Site::kPhoenix:  // northern plains: very few rocks, low polygonal relief
      p.rocks.abundance = 0.02;
      p.terrain.undulation_amplitude = 0.04;
      p.terrain.undulation_wavelength = 3.0;
      p.albedo.sand = 0.26;
      break;
  }
  return p;
}

Vec2 Rock::normalized(double px, double py) const {
  const double dx = px - x, dy = py - y;
  const double c = std::cos(orientation), s = std::sin(orientation);
  return Vec2((dx * c + dy * s) / semi_major, (-dx * s + dy * c) / semi_minor);
}

double Rock::surfaceAt(double px, double py) const {
  const double q = normalized(px, py).squaredNorm();
  if (q >= 1) return -std::numeric_limits<double>::infinity();
  return base + height * std::sqrt(1 - q);
}

std::vector<Rock> drawRocks(const RockParams& p, double width, double length,
                            std::span<const KeepOut> keep_outs, std::uint64_t seed) {
  std::vector<Rock> rocks;
  if (p.abundance <= 0) return rocks;
  Rng rng(seed);
  const double area = width * length - keepOutArea(keep_outs, width, length);
  const int bins =
      static_cast<int>(std::ceil((p.max_diameter - p.min_diameter) / p.bin_width - 1e-9));
  for (int b = 0; b < bins; ++b) {
    const double lo = p.min_diameter + b * p.bin_width;
    const double hi = std::min(lo + p.bin_width, p.max_diameter);
    const double d2 = (lo * lo + lo * hi + hi * hi) / 3;  // E[D²], D uniform in the bin
    const double expected = area * (golombekArea(p.abundance, lo) - golombekArea(p.abundance, hi)) /
                            (std::numbers::pi * d2 / 4);
    const double whole = std::floor(expected);
    const long n = static_cast<long>(whole) + (rng.uniform() < expected - whole ? 1 : 0);
    for (long r = 0; r < n; ++r) {
      Rock k;
      k.diameter = rng.uniform(lo, hi);
      k.height =
          k.diameter * std::clamp(p.height_ratio + p.height_ratio_spread * rng.normal(), 0.2, 0.9);
      const double ratio = rng.uniform(p.axis_ratio_min, 1.0);
      k.semi_major = k.diameter / 2 / std::sqrt(ratio);
      k.semi_minor = k.diameter / 2 * std::sqrt(ratio);
      k.orientation = rng.uniform(0, std::numbers::pi);
      k.albedo = std::clamp(p.albedo + p.albedo_spread * rng.normal(), 0.02, 0.95);
      bool placed = false;
      for (int attempt = 0; attempt < 100 && !placed; ++attempt) {
        k.x = rng.uniform(0, width);
        k.y = rng.uniform(0, length);
        placed = true;
        for (const auto& z : keep_outs) {
          const double reach = z.radius + k.semi_major;
          if ((k.x - z.x) * (k.x - z.x) + (k.y - z.y) * (k.y - z.y) < reach * reach) {
            placed = false;
            break;
          }
        }
      }
      if (placed) rocks.push_back(k);
    }
  }
  return rocks;
}

double rockAreaFraction(std::span<const Rock> rocks, double d, double area) {
  double sum = 0;
  for (const auto& r : rocks)
    if (r.diameter >= d) sum += std::numbers::pi * r.semi_major * r.semi_minor;
  return sum / area;
}

float AlbedoMap::grain(const Vec3& p, double footprint) const {
  const double g = params_.detail_scale;
  const double w = std::clamp(1 - (footprint - g) / (3 * g), 0.0, 1.0);
  if (w <= 0 || params_.detail_contrast <= 0) return 1.0f;
  // Rotated against the raster so the tile's rows never line up with it.
  constexpr double kC = 0.8191520442889918, kS = 0.573576436351046;  // 35°
  const double x = p.x() + 0.6 * p.z(), y = p.y() - 0.8 * p.z();
  const double gx = (x * kC + y * kS) / g, gy = (-x * kS + y * kC) / g;
  const double fx = floorOf(gx), fy = floorOf(gy);
  const auto i = static_cast<unsigned>(static_cast<std::int64_t>(fx)) & (kTile - 1);
  const auto j = static_cast<unsigned>(static_cast<std::int64_t>(fy)) & (kTile - 1);
  const unsigned i1 = (i + 1) & (kTile - 1), j1 = (j + 1) & (kTile - 1);
  const double sx = gx - fx, sy = gy - fy;
  const double a = lerp(tile_[j * kTile + i], tile_[j * kTile + i1], sx);
  const double b = lerp(tile_[j1 * kTile + i], tile_[j1 * kTile + i1], sx);
  return static_cast<float>(1 + params_.detail_contrast * w * lerp(a, b, sy));
}

float AlbedoMap::soil(double x, double y, double footprint) const {
  double v = 0;
  for (const detail::NoiseOctave& spec : octaves_) {
    const Octave o(spec);
    // Octaves finer than two footprints would alias: fade them out.
    const double w = std::clamp(o.wavelength / footprint - 2.0, 0.0, 1.0);
    if (w > 0) v += w * o.at(x, y);
  }
  return clampAlbedo(params_.sand * (1 + v));
}

float AlbedoMap::sample(const Vec3& pt, double footprint) const {
  const double x = pt.x(), y = pt.y();
  const int nlev = static_cast<int>(levels_.size());
  const double u = x / cell_, v = y / cell_;
  if (!(u >= 0 && v >= 0 && u <= nx_[0] - 1 && v <= ny_[0] - 1))
    return soil(x, y, footprint) * grain(pt, footprint);
  const double f = footprint > cell_ ? fastLog2(footprint / cell_) : 0.0;
  const int m0 = std::min(static_cast<int>(f), nlev - 1);
  const double wm = m0 + 1 < nlev ? f - m0 : 0.0;
  auto bilinear = [&](int m) {
    const double scale = kMipScale[static_cast<std::size_t>(m)];
    const double um = std::min(u * scale, nx_[static_cast<std::size_t>(m)] - 1.0);
    const double vm = std::min(v * scale, ny_[static_cast<std::size_t>(m)] - 1.0);
    const int nx = nx_[static_cast<std::size_t>(m)], ny = ny_[static_cast<std::size_t>(m)];
    const int i = std::min(static_cast<int>(um), nx - 2),
              j = std::min(static_cast<int>(vm), ny - 2);
    const double s = um - i, r = vm - j;
    const float* p = &levels_[static_cast<std::size_t>(m)]
                             [static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
                              static_cast<std::size_t>(i)];
    const std::size_t st = static_cast<std::size_t>(nx);
    return lerp(lerp(p[0], p[1], s), lerp(p[st], p[st + 1], s), r);
  };
  double a = bilinear(m0);
  if (wm > 0) a = lerp(a, bilinear(m0 + 1), wm);
  return static_cast<float>(a) * grain(pt, footprint);
}

double Scene::rockArea() const {
  return width() * length() - keepOutArea(keep_outs_, width(), length());
}

Scene Scene::generate(const YardParams& params, std::uint64_t seed,
                      std::vector<KeepOut> keep_outs) {
  return build(params, seed, std::move(keep_outs), nullptr);
}

Scene Scene::withRocks(const YardParams& params, std::uint64_t seed, std::vector<Rock> rocks) {
  return build(params, seed, {}, &rocks);
}

Scene Scene::build(const YardParams& params, std::uint64_t seed, std::vector<KeepOut> keep_outs,
                   const std::vector<Rock>* rocks) {
  FTSIM_CHECK(!params.validate(), "Scene::generate needs validated params");
  Scene s;
  s.params_ = params;
  s.seed_ = seed;
  s.keep_outs_ = std::move(keep_outs);
  const TerrainParams& tp = params.terrain;
  const int nx = static_cast<int>(std::llround(tp.width / tp.cell)) + 1;
  const int ny = static_cast<int>(std::llround(tp.length / tp.cell)) + 1;
  const std::size_t n = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  Heightfield hf(nx, ny, tp.cell);
  const double w = hf.width(), l = hf.length();

  // Relief: fractal octaves, faded into the regional plane at the edges.
  std::vector<float> relief(n, 0.0f);
  for (const Octave& o : reliefOctaves(tp, seed)) o.addTo(relief, nx, ny, tp.cell);
  const double slope = std::tan(tp.slope_deg * kDeg);
  GroundPlane plane;
  plane.gx = slope * std::cos(tp.slope_azimuth_deg * kDeg);
  plane.gy = slope * std::sin(tp.slope_azimuth_deg * kDeg);
  plane.z0 = -(plane.gx * w / 2 + plane.gy * l / 2);
  auto taper = [&](double d) {
    return tp.edge_taper > 0 ? smooth(std::clamp(d / tp.edge_taper, 0.0, 1.0)) : 1.0;
  };
  std::vector<double> taper_x(static_cast<std::size_t>(nx));
  for (int i = 0; i < nx; ++i) {
    const double x = i * tp.cell;
    taper_x[static_cast<std::size_t>(i)] = taper(std::min(x, w - x));
  }
  for (int j = 0; j < ny; ++j) {
    const double y = j * tp.cell, ty = taper(std::min(y, l - y));
    for (int i = 0; i < nx; ++i) {
      const std::size_t k =
          static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i);
      hf(i, j) = static_cast<float>(plane.at(i * tp.cell, y) +
                                    taper_x[static_cast<std::size_t>(i)] * ty * relief[k]);
    }
  }

  // Soil albedo.
  AlbedoMap& am = s.albedo_;
  am.params_ = params.albedo;
  am.cell_ = tp.cell;
  std::vector<float> albedo(n, 0.0f);
  for (const Octave& o : albedoOctaves(params.albedo, seed)) {
    o.addTo(albedo, nx, ny, tp.cell);
    am.octaves_.push_back(o);
  }
  for (float& a : albedo) a = clampAlbedo(params.albedo.sand * (1 + a));
  {
    Rng tile_rng(subSeed(seed, Stream::kAlbedo, 0));
    am.tile_.resize(kTile * kTile);
    for (float& t : am.tile_) t = static_cast<float>(2 * tile_rng.uniform() - 1);
  }

  // Rocks: bases on the relief, then merged by the maximum; a rock's albedo
  // carries the soil texture's relative variation (from a shifted copy, so
  // it does not continue the pattern of the ground around it).
  const std::vector<float> soil_albedo = albedo;
  auto soil_texture = [&](int i, int j) {
    const int si = (i + 137) % nx, sj = (j + 71) % ny;
    return soil_albedo[static_cast<std::size_t>(sj) * static_cast<std::size_t>(nx) +
                       static_cast<std::size_t>(si)] /
           params.albedo.sand;
  };
  s.rocks_ =
      rocks ? *rocks : drawRocks(params.rocks, w, l, s.keep_outs_, subSeed(seed, Stream::kRocks));
  for (Rock& r : s.rocks_) r.base = hf.heightAt(r.x, r.y);
  for (const Rock& r : s.rocks_) {
    const int i0 = std::max(0, static_cast<int>(std::floor((r.x - r.semi_major) / tp.cell)));
    const int i1 = std::min(nx - 1, static_cast<int>(std::ceil((r.x + r.semi_major) / tp.cell)));
    const int j0 = std::max(0, static_cast<int>(std::floor((r.y - r.semi_major) / tp.cell)));
    const int j1 = std::min(ny - 1, static_cast<int>(std::ceil((r.y + r.semi_major) / tp.cell)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double z = r.surfaceAt(i * tp.cell, j * tp.cell);
        if (z > hf(i, j)) {
          hf(i, j) = static_cast<float>(z);
          float& a = albedo[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
                            static_cast<std::size_t>(i)];
          a = clampAlbedo(r.albedo * soil_texture(i, j));
        }
      }
  }
  s.terrain_ = Terrain(std::move(hf), plane);

  // Mip chain of the albedo: [1 2 1]/4 in each axis, keeping every other sample.
  am.nx_.push_back(nx);
  am.ny_.push_back(ny);
  am.levels_.push_back(std::move(albedo));
  while (am.levels_.size() < 14 && am.nx_.back() >= 5 && am.ny_.back() >= 5) {
    const int cx = am.nx_.back(), cy = am.ny_.back();
    const int px = (cx - 1) / 2 + 1, py = (cy - 1) / 2 + 1;
    const std::vector<float>& c = am.levels_.back();
    auto at = [&](int i, int j) {
      i = std::clamp(i, 0, cx - 1);
      j = std::clamp(j, 0, cy - 1);
      return static_cast<double>(c[static_cast<std::size_t>(j) * static_cast<std::size_t>(cx) +
                                   static_cast<std::size_t>(i)]);
    };
    std::vector<float> p(static_cast<std::size_t>(px) * static_cast<std::size_t>(py));
    for (int j = 0; j < py; ++j)
      for (int i = 0; i < px; ++i) {
        double sum = 0;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di)
            sum += (2 - std::abs(di)) * (2 - std::abs(dj)) * at(2 * i + di, 2 * j + dj);
        p[static_cast<std::size_t>(j) * static_cast<std::size_t>(px) +
          static_cast<std::size_t>(i)] = static_cast<float>(sum / 16);
      }
    am.nx_.push_back(px);
    am.ny_.push_back(py);
    am.levels_.push_back(std::move(p));
  }
  return s;
}

}  // namespace ftsim::world
