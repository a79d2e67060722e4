#include "ftsim/campaign/trial_result.h"

#include <array>
#include <charconv>
#include <string>
#include <system_error>
#include <type_traits>

#include "ftsim/base/errors.h"
#include "text_form.h"

namespace ftsim::campaign {
namespace {

constexpr std::array<EnumName<TrialLevel>, 2> kLevelNames{{
    {TrialLevel::kJob, "job"},
    {TrialLevel::kTraverse, "traverse"},
}};

// The wire form's first token: names the format and its version, so that a
// line from another program (or a later format) is refused by name.
constexpr std::string_view kMagic = "ftsim-trial/1";

// Every field of a trial, once, in wire order; the encoder, the decoder and
// the canonical results text all walk this list, so they cannot drift apart.
// Bookkeeping fields are marked: resultsLines leaves them out.
template <class V, class R>
void visitTrial(V& v, R& r) {
  v("idx", r.index);
  v("level", r.level);
  v("architecture", r.architecture);
  v("scenario", r.scenario);
  v("seed", r.seed);
  v("job-outcome", r.job_outcome);
  v("job", r.job);
  v("cycle", r.cycle);
  v("arc-as-golden", r.arc_as_golden);
  v("recovery-s", r.recovery_s);
  v("decisions", r.decisions);
  v("cycles", r.cycles);
  v("golden-cycles", r.golden_cycles);
  v("arcs-differing", r.arcs_differing);
  v("first-arc-difference", r.first_arc_difference);
  v("state-cycles-differing", r.state_cycles_differing);
  v("reconverged-at", r.reconverged_at);
  v("hazards", r.hazards);
  v("golden-hazards", r.golden_hazards);
  v("end", r.end);
  v("golden-end", r.golden_end);
  v("final-distance", r.final_distance);
  v("golden-final-distance", r.golden_final_distance);
  v("max-path-deviation", r.max_path_deviation);
  v("time-lost-s", r.time_lost_s);
  v("mission-s", r.mission_s);
  v("golden-mission-s", r.golden_mission_s);
  v("metres", r.metres);
  v.bookkeeping("runner", r.runner);
  v.bookkeeping("host-ms", r.host_ms);
}

template <class V, class F>
void visitFault(V& v, F& f) {
  v("text", f.text);
  v("target", f.target);
  v("device", f.device);
  v("cycle", f.cycle);
  v("job", f.job);
  v("job-index", f.job_index);
  v("replica", f.replica);
  v("time-s", f.time_s);
  v("status", f.status);
  v("detail", f.detail);
  v("outcome", f.outcome);
  v("replica-outcome", f.replica_outcome);
  v("job-outcome", f.job_outcome);
}

using detail::appendEscaped;
using detail::formatDouble;

// Appends " key=value" for every field (skipping bookkeeping when asked).
class Writer {
 public:
  Writer(std::string& out, bool with_bookkeeping, std::string prefix = {})
      : out_(out), with_bookkeeping_(with_bookkeeping), prefix_(std::move(prefix)) {}

  void operator()(std::string_view key, const std::string& v) {
    start(key);
    appendEscaped(out_, v);
  }
  void operator()(std::string_view key, double v) {
    start(key);
    out_ += formatDouble(v);
  }
  void operator()(std::string_view key, bool v) {
    start(key);
    out_ += v ? '1' : '0';
  }
  void operator()(std::string_view key, TrialLevel v) {
    start(key);
    out_ += levelName(v);
  }
  template <class T>
  requires std::is_integral_v<T>
  void operator()(std::string_view key, T v) {
    start(key);
    out_ += std::to_string(v);
  }
  template <class T>
  void bookkeeping(std::string_view key, const T& v) {
    if (with_bookkeeping_) (*this)(key, v);
  }

  static std::string_view levelName(TrialLevel v) {
    for (const auto& n : kLevelNames)
      if (n.value == v) return n.name;
    return "?";
  }

 private:
  void start(std::string_view key) {
    if (!out_.empty()) out_ += ' ';
    out_ += prefix_;
    out_ += key;
    out_ += '=';
  }
  std::string& out_;
  bool with_bookkeeping_;
  std::string prefix_;
};

// Reads the tokens of a wire line in visit order; every failure names the
// field and what was expected.
class Reader {
 public:
  explicit Reader(std::string_view line) : rest_(line) {}

  std::string_view token(std::string_view what) {
    if (rest_.empty()) fail(what, "the line ends before it");
    const auto sp = rest_.find(' ');
    const std::string_view t = rest_.substr(0, sp);
    rest_ = sp == std::string_view::npos ? std::string_view{} : rest_.substr(sp + 1);
    return t;
  }
  bool atEnd() const { return rest_.empty(); }

  void setPrefix(std::string prefix) { prefix_ = std::move(prefix); }

  void operator()(std::string_view key, std::string& v) { v = unescape(key, value(key)); }
  void operator()(std::string_view key, double& v) {
    const std::string_view s = value(key);
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size()) fail(key, "a number", s);
  }
  void operator()(std::string_view key, bool& v) {
    const std::string_view s = value(key);
    if (s != "0" && s != "1") fail(key, "0 or 1", s);
    v = s == "1";
  }
  void operator()(std::string_view key, TrialLevel& v) {
    const std::string_view s = value(key);
    for (const auto& n : kLevelNames)
      if (n.name == s) {
        v = n.value;
        return;
      }
    fail(key, "job or traverse", s);
  }
  template <class T>
  requires std::is_integral_v<T>
  void operator()(std::string_view key, T& v) {
    const std::string_view s = value(key);
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size())
      fail(key, std::is_signed_v<T> ? "an integer in range" : "a non-negative integer in range", s);
  }
  template <class T>
  void bookkeeping(std::string_view key, T& v) {
    (*this)(key, v);
  }

  [[noreturn]] void fail(std::string_view key, std::string_view expected,
                         std::string_view got = {}) const {
    std::string m = "trial result line: field '" + prefix_ + std::string(key) + "': expected " +
                    std::string(expected);
    if (!got.empty()) m += ", got '" + std::string(got.substr(0, 60)) + "'";
    throw InputError(m);
  }

 private:
  std::string_view value(std::string_view key) {
    const std::string_view t = token(key);
    const std::string want = prefix_ + std::string(key) + "=";
    if (t.substr(0, want.size()) != want)
      fail(key, "'" + want + "...' here", t.substr(0, t.find('=')));
    return t.substr(want.size());
  }
  std::string unescape(std::string_view key, std::string_view s) const {
    std::string out;
    out.reserve(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s[i] == '\n' || s[i] == '\r') fail(key, "no raw line break (written as \\n)");
      if (s[i] != '\\') {
        out += s[i];
        continue;
      }
      if (i + 1 == s.size()) fail(key, "an escape after '\\'", s);
      switch (s[++i]) {
        case '\\':
          out += '\\';
          break;
        case 's':
          out += ' ';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        default:
          fail(key, "one of \\\\ \\s \\n \\r \\t", s);
      }
    }
    return out;
  }

  std::string_view rest_;
  std::string prefix_;
};

}  // namespace

std::span<const EnumName<TrialLevel>> enumNames(TrialLevel) { return kLevelNames; }

std::string encode(const TrialResult& r) {
  std::string out(kMagic);
  Writer w(out, /*with_bookkeeping=*/true);
  visitTrial(w, r);
  w("faults", r.faults.size());
  Writer fw(out, true, "f.");
  for (const FaultRow& f : r.faults) visitFault(fw, f);
  return out;
}

TrialResult decodeTrialResult(std::string_view line) {
  Reader in(line);
  const std::string_view magic = in.token("format");
  if (magic != kMagic) in.fail("format", "'" + std::string(kMagic) + "' first", magic);
  TrialResult r;
  visitTrial(in, r);
  std::size_t n = 0;
  in("faults", n);
  for (std::size_t i = 0; i < n; ++i) {
    // A count larger than the faults present ends in "the line ends" below,
    // before anything is allocated for it.
    in.setPrefix("f.");
    FaultRow f;
    visitFault(in, f);
    r.faults.push_back(std::move(f));
  }
  in.setPrefix("");
  if (!in.atEnd()) in.fail("end of line", "nothing after the last fault", in.token("end"));
  return r;
}

std::string resultsLines(const TrialResult& r) {
  std::string out = "trial";
  {
    std::string fields;
    Writer w(fields, /*with_bookkeeping=*/false);
    visitTrial(w, r);
    w("faults", r.faults.size());
    out += ' ' + fields + '\n';
  }
  for (std::size_t i = 0; i < r.faults.size(); ++i) {
    std::string fields;
    Writer w(fields, false);
    w("trial", r.index);
    w("ordinal", i);
    visitFault(w, r.faults[i]);
    out += "fault " + fields + '\n';
  }
  return out;
}

}  // namespace ftsim::campaign
