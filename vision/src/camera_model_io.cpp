#include "ftsim/vision/camera_model_io.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"
#include "ftsim/base/params.h"

namespace ftsim::vision {
namespace {

// Keys that carry no model data (derived values, covariances, provenance).
const std::vector<std::string> kInformationalKeys = {
    "Model", "Hs", "Hc", "Vs", "Vc", "Theta", "S", "S_internal", "S internal", "Serial", "Name"};
const std::vector<std::string> kModelKeys = {"Dimensions", "C", "A", "H", "V",
                                             "O",          "R", "E", "T", "P"};

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

// Whitespace-separated numbers; nullopt if any token is not a full number.
std::optional<std::vector<double>> parseNumbers(std::string_view text) {
  std::vector<double> out;
  std::istringstream in{std::string(text)};
  std::string tok;
  while (in >> tok) {
    double v = 0;
    const auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (ec != std::errc() || ptr != tok.data() + tok.size() || !std::isfinite(v))
      return std::nullopt;
    out.push_back(v);
  }
  return out;
}

struct Entry {
  int line = 0;
  std::string value;
};

class Parser {
 public:
  explicit Parser(std::string_view source) : source_(source) {}

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError(source_ + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                     what);
  }

  CameraModel parse(std::string_view text) {
    readEntries(text);
    CameraModel m;
    const auto dims = numbers("Dimensions", 2);
    if (!dims) fail(0, "missing required 'Dimensions = W H'");
    if ((*dims)[0] != std::floor((*dims)[0]) || (*dims)[1] != std::floor((*dims)[1]) ||
        (*dims)[0] < 1 || (*dims)[1] < 1)
      fail(entries_["Dimensions"].line, "Dimensions must be two positive integers");
    m.width = static_cast<int>((*dims)[0]);
    m.height = static_cast<int>((*dims)[1]);
    m.c = requiredVector("C");
    m.a = requiredVector("A");
    m.h = requiredVector("H");
    m.v = requiredVector("V");
    const auto o = vector("O"), r = vector("R"), e = vector("E");
    if (e && (!o || !r))
      fail(entries_["E"].line, "E given without both O and R (CAHVORE needs O, R and E)");
    if (o && !r) fail(entries_["O"].line, "O given without R (CAHVOR needs both)");
    if (r && !o) fail(entries_["R"].line, "R given without O (CAHVOR needs both)");
    m.type = e ? CameraModelType::kCahvore : o ? CameraModelType::kCahvor : CameraModelType::kCahv;
    if (o) m.o = *o;
    if (r) m.r = *r;
    if (e) m.e = *e;
    readCahvoreType(m);
    checkModelLine(m);
    if (const std::string why = checkModel(m); !why.empty()) fail(0, "invalid model: " + why);
    return m;
  }

 private:
  void readEntries(std::string_view text) {
    std::istringstream in{std::string(text)};
    std::string raw;
    int line = 0;
    bool continuation_ok = false;  // numbers-only lines follow an informational key
    while (std::getline(in, raw)) {
      ++line;
      std::string s = raw.substr(0, raw.find('#'));
      s = trim(s);
      if (s.empty()) continue;
      const auto eq = s.find('=');
      if (eq == std::string::npos) {
        if (continuation_ok && parseNumbers(s)) continue;
        fail(line, "expected 'KEY = values', got '" + s + "'");
      }
      const std::string key = trim(s.substr(0, eq));
      const std::string value = trim(s.substr(eq + 1));
      const bool informational = std::find(kInformationalKeys.begin(), kInformationalKeys.end(),
                                           key) != kInformationalKeys.end();
      const bool model_key =
          std::find(kModelKeys.begin(), kModelKeys.end(), key) != kModelKeys.end();
      if (!informational && !model_key) {
        std::vector<std::string> all = kModelKeys;
        all.insert(all.end(), kInformationalKeys.begin(), kInformationalKeys.end());
        const std::string near = nearestSpelling(key, all);
        fail(line,
             "unknown key '" + key + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?"));
      }
      continuation_ok = informational;
      if (key == "Model") model_line_ = Entry{line, value};
      if (!model_key) continue;
      if (entries_.count(key)) fail(line, "duplicate key '" + key + "'");
      entries_[key] = Entry{line, value};
    }
  }

  std::optional<std::vector<double>> numbers(const std::string& key, std::size_t n) {
    const auto it = entries_.find(key);
    if (it == entries_.end()) return std::nullopt;
    auto v = parseNumbers(it->second.value);
    if (!v || v->size() != n)
      fail(it->second.line, "malformed " + key + ": expected " + std::to_string(n) +
                                " numbers, got '" + it->second.value + "'");
    return v;
  }

  std::optional<Vec3> vector(const std::string& key) {
    const auto v = numbers(key, 3);
    if (!v) return std::nullopt;
    return Vec3((*v)[0], (*v)[1], (*v)[2]);
  }

  Vec3 requiredVector(const std::string& key) {
    const auto v = vector(key);
    if (!v) fail(0, "missing required vector '" + key + " = x y z'");
    return *v;
  }

  // CAHVORE type and linearity from `T`/`P` and/or mrcal's `Model = CAHVOREt,p`.
  void readCahvoreType(CameraModel& m) {
    std::optional<int> t;
    std::optional<double> p;
    int t_line = 0;
    if (const auto tv = numbers("T", 1)) {
      t_line = entries_["T"].line;
      t = static_cast<int>((*tv)[0]);
      if ((*tv)[0] != *t || *t < 1 || *t > 3) fail(t_line, "T must be 1, 2 or 3");
    }
    if (const auto pv = numbers("P", 1)) p = (*pv)[0];
    if (model_line_) {
      const std::string& v = model_line_->value;
      if (v.rfind("CAHVORE", 0) == 0 && v.size() > 7 && std::isdigit(v[7])) {
        const int mt = v[7] - '0';
        if (mt < 1 || mt > 3) fail(model_line_->line, "CAHVORE type must be 1, 2 or 3");
        if (t && *t != mt) fail(model_line_->line, "Model type disagrees with T");
        t = mt;
        t_line = model_line_->line;
        const auto comma = v.find(',');
        if (comma != std::string::npos) {
          const std::string rest = trim(v.substr(comma + 1, v.find('=', comma) - comma - 1));
          const auto lv = parseNumbers(rest);
          if (!lv || lv->size() != 1)
            fail(model_line_->line, "malformed CAHVORE linearity '" + rest + "'");
          if (p && *p != (*lv)[0]) fail(model_line_->line, "Model linearity disagrees with P");
          p = (*lv)[0];
        }
      }
    }
    if (m.type != CameraModelType::kCahvore) {
      if (t || p) fail(t ? t_line : entries_["P"].line, "T/P given but the model has no E");
      return;
    }
    switch (t.value_or(1)) {
      case 1:
        m.linearity = 1.0;
        break;
      case 2:
        m.linearity = 0.0;
        break;
      default:
        if (!p) fail(t_line, "general CAHVORE (type 3) needs its linearity P");
        m.linearity = *p;
    }
  }

  void checkModelLine(const CameraModel& m) {
    if (!model_line_) return;
    std::string name = model_line_->value.substr(0, model_line_->value.find_first_of(" ,="));
    if (name.rfind("CAHVORE", 0) == 0) name = "CAHVORE";
    if ((name == "CAHV" || name == "CAHVOR" || name == "CAHVORE") && name != toString(m.type))
      fail(model_line_->line,
           "Model says " + name + " but the vectors given make a " + std::string(toString(m.type)));
  }

  std::string source_;
  std::map<std::string, Entry> entries_;
  std::optional<Entry> model_line_;
};

std::string formatVec(const Vec3& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", v[0], v[1], v[2]);
  return buf;
}

std::string formatNum(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

CameraModel parseCameraModel(std::string_view text, std::string_view source) {
  return Parser(source).parse(text);
}

CameraModel readCameraModel(const std::string& path) {
  return parseCameraModel(readFile(path), path);
}

std::string formatCameraModel(const CameraModel& m) {
  std::ostringstream s;
  if (m.type == CameraModelType::kCahvore) {
    const int t = m.linearity == 1.0 ? 1 : m.linearity == 0.0 ? 2 : 3;
    s << "Model = CAHVORE" << t;
    if (t == 3) s << "," << formatNum(m.linearity);
    s << " = " << (t == 1 ? "perspective" : t == 2 ? "fisheye" : "general") << "\n";
  } else {
    s << "Model = " << toString(m.type) << "\n";
  }
  s << "Dimensions = " << m.width << " " << m.height << "\n";
  s << "C = " << formatVec(m.c) << "\n";
  s << "A = " << formatVec(m.a) << "\n";
  s << "H = " << formatVec(m.h) << "\n";
  s << "V = " << formatVec(m.v) << "\n";
  if (m.type != CameraModelType::kCahv) {
    s << "O = " << formatVec(m.o) << "\n";
    s << "R = " << formatVec(m.r) << "\n";
  }
  if (m.type == CameraModelType::kCahvore) {
    s << "E = " << formatVec(m.e) << "\n";
    const int t = m.linearity == 1.0 ? 1 : m.linearity == 0.0 ? 2 : 3;
    s << "T = " << t << "\n";
    if (t == 3) s << "P = " << formatNum(m.linearity) << "\n";
  }
  const CahvInternals in = internals(m);
  s << "# derived (informational)\n";
  s << "Hs = " << formatNum(in.hs) << "\nHc = " << formatNum(in.hc) << "\n";
  s << "Vs = " << formatNum(in.vs) << "\nVc = " << formatNum(in.vc) << "\n";
  s << "Theta = " << formatNum(in.theta) << "\n";
  return s.str();
}

void writeCameraModel(const std::string& path, const CameraModel& m) {
  writeFileAtomically(path, formatCameraModel(m));
}

}  // namespace ftsim::vision
