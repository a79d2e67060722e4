#include "ftsim/world/text_io.h"

#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>

#include "ftsim/base/errors.h"

namespace ftsim::world {
namespace {

std::vector<std::string> split(std::string_view line, char sep) {
  std::vector<std::string> out;
  if (sep == ' ') {
    std::istringstream s{std::string(line)};
    std::string tok;
    while (s >> tok) out.push_back(tok);
    return out;
  }
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = line.find(sep, b);
    std::string f(line.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b));
    f.erase(0, f.find_first_not_of(" \t\r"));
    f.erase(f.find_last_not_of(" \t\r") + 1);
    out.push_back(f);
    if (e == std::string_view::npos) break;
    b = e + 1;
  }
  return out;
}

bool parseNumber(const std::string& s, double* v) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(*v);
}

std::string where(std::string_view source, int line) {
  return std::string(source) + ":" + std::to_string(line) + ": ";
}

}  // namespace

std::vector<Motion> parseMotions(std::string_view text, std::string_view source) {
  std::vector<Motion> motions;
  std::istringstream in{std::string(text)};
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    const std::vector<std::string> w = split(line, ' ');
    if (w.empty()) continue;
    std::vector<double> v(w.size() - 1);
    for (std::size_t i = 1; i < w.size(); ++i)
      if (!parseNumber(w[i], &v[i - 1]))
        throw InputError(where(source, n) + "'" + w[i] + "' is not a finite number");
    const std::string& k = w[0];
    auto need = [&](std::size_t count, const char* form) {
      if (v.size() != count)
        throw InputError(where(source, n) + "'" + k + "' takes " + std::to_string(count) +
                         " number" + (count == 1 ? "" : "s") + " (" + form + "), got " +
                         std::to_string(v.size()));
    };
    if (k == "arc") {
      need(2, "arc <curvature 1/m> <length m>");
      motions.push_back(Motion::arc(v[0], v[1]));
    } else if (k == "straight") {
      need(1, "straight <length m>");
      motions.push_back(Motion::straight(v[0]));
    } else if (k == "turn") {
      need(1, "turn <angle deg>");
      motions.push_back(Motion::pointTurn(v[0] * std::numbers::pi / 180));
    } else {
      throw InputError(where(source, n) + "unknown motion '" + k +
                       "' (expected arc <curvature> <length>, straight <length> or turn <deg>)");
    }
  }
  return motions;
}

std::vector<PosePath> parsePathCsv(std::string_view text, std::string_view source) {
  std::istringstream in{std::string(text)};
  std::string line;
  int n = 0;
  std::vector<std::string> header;
  while (header.empty() && std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    header = split(line, ',');
  }
  if (header.empty())
    throw InputError(std::string(source) + ": empty path file (expected a CSV header)");
  auto column = [&](const char* name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  };
  struct Spec {
    const char* name;
    int cx, cy;
  };
  std::vector<Spec> specs;
  for (const auto& [name, xs, ys] :
       {std::tuple{"path", "x", "y"}, std::tuple{"true", "true_x", "true_y"},
        std::tuple{"odometry", "odo_x", "odo_y"}}) {
    const int cx = column(xs), cy = column(ys);
    if (cx >= 0 && cy >= 0) specs.push_back({name, cx, cy});
  }
  if (specs.empty())
    throw InputError(std::string(source) +
                     ":1: the header names no path (expected columns x,y or true_x,true_y or "
                     "odo_x,odo_y)");
  std::vector<PosePath> paths;
  for (const Spec& s : specs) paths.push_back({s.name, {}});
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> f = split(line, ',');
    if (f.size() != header.size())
      throw InputError(where(source, n) + "expected " + std::to_string(header.size()) +
                       " fields like the header, got " + std::to_string(f.size()));
    for (std::size_t k = 0; k < specs.size(); ++k) {
      double x = 0, y = 0;
      const auto cx = static_cast<std::size_t>(specs[k].cx),
                 cy = static_cast<std::size_t>(specs[k].cy);
      if (!parseNumber(f[cx], &x) || !parseNumber(f[cy], &y))
        throw InputError(where(source, n) + "'" + f[cx] + "," + f[cy] +
                         "' is not a pair of finite numbers");
      paths[k].points.emplace_back(x, y);
    }
  }
  return paths;
}

}  // namespace ftsim::world
