#include "ftsim/campaign/store.h"

#include <sqlite3.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <utility>

#include "ftsim/base/check.h"
#include "ftsim/base/errors.h"
#include "text_form.h"

namespace ftsim::campaign {
namespace {

// "ftsm": tells a campaign database from any other SQLite file.
constexpr int kApplicationId = 0x6674736d;

// Tables of schema version 1 (store.h documents them). Changing them means
// a new kSchemaVersion and a migration in openChecked().
constexpr const char* kSchema = R"sql(
CREATE TABLE campaign (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  name TEXT NOT NULL,
  config_text TEXT NOT NULL,
  config_digest TEXT NOT NULL,
  seed TEXT NOT NULL,
  version TEXT NOT NULL,
  planned INTEGER NOT NULL
);
CREATE TABLE plan (
  architecture TEXT NOT NULL,
  level TEXT NOT NULL CHECK (level IN ('job', 'traverse')),
  planned INTEGER NOT NULL,
  PRIMARY KEY (architecture, level)
);
CREATE TABLE golden (
  architecture TEXT NOT NULL,
  scenario TEXT NOT NULL,
  seed TEXT NOT NULL,
  records_digest TEXT NOT NULL,
  cycles INTEGER NOT NULL,
  traverse_end TEXT NOT NULL,
  mission_s REAL,
  metres REAL,
  compute_s REAL,
  live_upsets_per_cycle REAL,
  upsets_per_hour REAL,
  PRIMARY KEY (architecture, scenario)
);
CREATE TABLE trial (
  idx INTEGER PRIMARY KEY,
  level TEXT NOT NULL CHECK (level IN ('job', 'traverse')),
  architecture TEXT NOT NULL,
  scenario TEXT NOT NULL,
  seed TEXT NOT NULL,
  job TEXT NOT NULL,
  cycle INTEGER NOT NULL,
  job_outcome TEXT NOT NULL,
  arc_as_golden INTEGER NOT NULL,
  recovery_s REAL,
  decisions TEXT NOT NULL,
  cycles INTEGER NOT NULL,
  golden_cycles INTEGER NOT NULL,
  arcs_differing INTEGER NOT NULL,
  first_arc_difference INTEGER NOT NULL,
  state_cycles_differing INTEGER NOT NULL,
  reconverged_at INTEGER NOT NULL,
  hazards INTEGER NOT NULL,
  golden_hazards INTEGER NOT NULL,
  traverse_end TEXT NOT NULL,
  golden_end TEXT NOT NULL,
  final_distance REAL,
  golden_final_distance REAL,
  max_path_deviation REAL,
  time_lost_s REAL,
  mission_s REAL,
  golden_mission_s REAL,
  metres REAL,
  fault_count INTEGER NOT NULL,
  runner INTEGER NOT NULL,
  host_ms REAL
);
CREATE TABLE fault (
  trial INTEGER NOT NULL REFERENCES trial(idx),
  ordinal INTEGER NOT NULL,
  text TEXT NOT NULL,
  target TEXT NOT NULL,
  device INTEGER NOT NULL,
  cycle INTEGER NOT NULL,
  job TEXT NOT NULL,
  job_index INTEGER NOT NULL,
  replica INTEGER NOT NULL,
  time_s REAL,
  status TEXT NOT NULL,
  detail TEXT NOT NULL,
  outcome TEXT NOT NULL,
  replica_outcome TEXT NOT NULL,
  job_outcome TEXT NOT NULL,
  PRIMARY KEY (trial, ordinal)
);
)sql";

// A seed as a column value: decimal text, since INTEGER is signed 64-bit.
template <class T>
struct SeedText {
  T& v;
};
template <class T>
SeedText<T> seedText(T& v) {
  return {v};
}
template <class T>
struct LevelText {
  T& v;
};
template <class T>
LevelText<T> levelText(T& v) {
  return {v};
}
// trial.fault_count: written from faults.size(), read into a count that
// trials() checks against the fault rows it finds.
template <class T>
struct Count {
  T& v;
};
template <class T>
Count<T> count(T& v) {
  return {v};
}

// The trial table's columns, once, in order: the INSERT, its bindings, the
// SELECT and its reads all walk this list.
template <class V, class R, class N>
void visitTrialColumns(V& v, R& r, N& fault_count) {
  v("idx", r.index);
  v("level", levelText(r.level));
  v("architecture", r.architecture);
  v("scenario", r.scenario);
  v("seed", seedText(r.seed));
  v("job", r.job);
  v("cycle", r.cycle);
  v("job_outcome", r.job_outcome);
  v("arc_as_golden", r.arc_as_golden);
  v("recovery_s", r.recovery_s);
  v("decisions", r.decisions);
  v("cycles", r.cycles);
  v("golden_cycles", r.golden_cycles);
  v("arcs_differing", r.arcs_differing);
  v("first_arc_difference", r.first_arc_difference);
  v("state_cycles_differing", r.state_cycles_differing);
  v("reconverged_at", r.reconverged_at);
  v("hazards", r.hazards);
  v("golden_hazards", r.golden_hazards);
  v("traverse_end", r.end);
  v("golden_end", r.golden_end);
  v("final_distance", r.final_distance);
  v("golden_final_distance", r.golden_final_distance);
  v("max_path_deviation", r.max_path_deviation);
  v("time_lost_s", r.time_lost_s);
  v("mission_s", r.mission_s);
  v("golden_mission_s", r.golden_mission_s);
  v("metres", r.metres);
  v("fault_count", count(fault_count));
  v("runner", r.runner);
  v("host_ms", r.host_ms);
}

// The fault table's columns after (trial, ordinal).
template <class V, class F>
void visitFaultColumns(V& v, F& f) {
  v("text", f.text);
  v("target", f.target);
  v("device", f.device);
  v("cycle", f.cycle);
  v("job", f.job);
  v("job_index", f.job_index);
  v("replica", f.replica);
  v("time_s", f.time_s);
  v("status", f.status);
  v("detail", f.detail);
  v("outcome", f.outcome);
  v("replica_outcome", f.replica_outcome);
  v("job_outcome", f.job_outcome);
}

std::string_view levelName(TrialLevel l) {
  for (const auto& n : enumNames(TrialLevel{}))
    if (n.value == l) return n.name;
  return "?";
}

// Collects column names for generated SQL.
struct ColumnNames {
  std::vector<std::string> names;
  template <class T>
  void operator()(const char* name, const T&) {
    names.emplace_back(name);
  }
};

std::string joined(const std::vector<std::string>& names, std::string_view sep = ", ") {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : std::string(sep)) + n;
  return s;
}

std::string insertSql(const char* table, const std::vector<std::string>& cols) {
  std::string q;
  for (std::size_t i = 0; i < cols.size(); ++i) q += i ? ", ?" : "?";
  return "INSERT INTO " + std::string(table) + " (" + joined(cols) + ") VALUES (" + q + ")";
}

std::vector<std::string> trialColumns() {
  ColumnNames c;
  TrialResult r;
  std::size_t n = 0;
  visitTrialColumns(c, r, n);
  return c.names;
}

std::vector<std::string> faultColumns() {
  ColumnNames c;
  c.names = {"trial", "ordinal"};
  FaultRow f;
  visitFaultColumns(c, f);
  return c.names;
}

}  // namespace

// ---------------------------------------------------------------------------

struct detail::StoreConnection {
  std::string path;
  sqlite3* db = nullptr;

  StoreConnection(std::string p, sqlite3* d) : path(std::move(p)), db(d) {}
  ~StoreConnection() {
    // sqlite3_close_v2 defers the close until statements are finalized;
    // every Statement is scoped, so this closes now.
    sqlite3_close_v2(db);
  }
  StoreConnection(const StoreConnection&) = delete;
  StoreConnection& operator=(const StoreConnection&) = delete;

  [[noreturn]] void fail(std::string_view what) const {
    throw InputError(path + ": " + std::string(what) + ": " + sqlite3_errmsg(db));
  }

  void exec(const char* sql) {
    char* err = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string m = err ? err : sqlite3_errmsg(db);
      sqlite3_free(err);
      throw InputError(path + ": " + m);
    }
  }
};

using Impl = detail::StoreConnection;

namespace {

// One prepared statement; binds and reads by position (1-based binds,
// 0-based columns as SQLite counts them).
class Statement {
 public:
  Statement(Impl& s, const std::string& sql) : s_(s) {
    if (sqlite3_prepare_v2(s.db, sql.c_str(), -1, &st_, nullptr) != SQLITE_OK)
      s.fail("cannot prepare '" + sql.substr(0, 40) + "...'");
  }
  ~Statement() { sqlite3_finalize(st_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Binders, one per value type, in parameter order.
  void bind(const std::string& v) {
    check(sqlite3_bind_text(st_, ++bound_, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  void bind(double v) {
    // SQLite turns NaN into NULL anyway; say so explicitly and read it back.
    check(std::isnan(v) ? sqlite3_bind_null(st_, ++bound_) : sqlite3_bind_double(st_, ++bound_, v));
  }
  void bind(bool v) { bindInt(v ? 1 : 0); }
  void bind(int v) { bindInt(v); }
  void bind(unsigned v) { bindInt(v); }
  void bind(std::uint64_t v) {
    FTSIM_CHECK(v <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()),
                "an INTEGER column value beyond int64");
    bindInt(static_cast<std::int64_t>(v));
  }
  void bind(SeedText<const std::uint64_t> v) { bind(std::to_string(v.v)); }
  void bind(LevelText<const TrialLevel> v) { bind(std::string(levelName(v.v))); }
  void bind(Count<const std::size_t> v) { bind(static_cast<std::uint64_t>(v.v)); }

  /// True for a row, false when done — or on a primary-key conflict, which
  /// callers that can meet one tell by hitPrimaryKey(); InputError on any
  /// other failure (I/O, disk full, lock not granted within the timeout).
  bool step() {
    read_ = 0;
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    last_error_ = sqlite3_extended_errcode(s_.db);
    if (last_error_ == SQLITE_CONSTRAINT_PRIMARYKEY) return false;
    s_.fail("cannot execute statement");
  }
  /// The extended error code of a step that hit a primary-key conflict.
  bool hitPrimaryKey() const { return last_error_ == SQLITE_CONSTRAINT_PRIMARYKEY; }
  void reset() {
    sqlite3_reset(st_);
    sqlite3_clear_bindings(st_);
    bound_ = 0;
    read_ = 0;
    last_error_ = 0;
  }

  // Readers, one per value type, in column order (each new row starts at 0).
  void read(const char*, std::string& out) {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(st_, read_));
    const int n = sqlite3_column_bytes(st_, read_++);
    out.assign(p ? p : "", p ? static_cast<std::size_t>(n) : 0);
  }
  void read(const char*, double& out) {
    out = sqlite3_column_type(st_, read_) == SQLITE_NULL ? std::numeric_limits<double>::quiet_NaN()
                                                         : sqlite3_column_double(st_, read_);
    ++read_;
  }
  void read(const char*, bool& out) { out = sqlite3_column_int64(st_, read_++) != 0; }
  void read(const char*, int& out) { out = static_cast<int>(sqlite3_column_int64(st_, read_++)); }
  void read(const char*, unsigned& out) {
    out = static_cast<unsigned>(sqlite3_column_int64(st_, read_++));
  }
  void read(const char*, std::uint64_t& out) {
    out = static_cast<std::uint64_t>(sqlite3_column_int64(st_, read_++));
  }
  void read(const char* name, SeedText<std::uint64_t> out) {
    std::string s;
    read(name, s);
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out.v);
    if (ec != std::errc() || end != s.data() + s.size())
      throw InputError(s_.path + ": column " + name + " holds '" + s +
                       "', expected a 64-bit seed in decimal: the database is damaged");
  }
  void read(const char* name, LevelText<TrialLevel> out) {
    std::string s;
    read(name, s);
    for (const auto& n : enumNames(TrialLevel{}))
      if (n.name == s) {
        out.v = n.value;
        return;
      }
    throw InputError(s_.path + ": column " + name + " holds '" + s +
                     "', expected job or traverse: the database is damaged");
  }
  void read(const char* name, Count<std::size_t> out) {
    std::uint64_t n = 0;
    read(name, n);
    out.v = static_cast<std::size_t>(n);
  }
  std::int64_t int64At(int col) const { return sqlite3_column_int64(st_, col); }
  void skip(int n) { read_ += n; }

 private:
  void bindInt(std::int64_t v) { check(sqlite3_bind_int64(st_, ++bound_, v)); }
  void check(int rc) {
    if (rc != SQLITE_OK) s_.fail("cannot bind a value");
  }

  Impl& s_;
  sqlite3_stmt* st_ = nullptr;
  int bound_ = 0;
  int read_ = 0;
  int last_error_ = 0;
};

// The visitor forms of a Statement for visit*Columns.
struct Binder {
  Statement& st;
  template <class T>
  void operator()(const char*, const T& v) {
    st.bind(v);
  }
};
struct Reader {
  Statement& st;
  template <class T>
  void operator()(const char* name, T&& out) {
    st.read(name, std::forward<T>(out));
  }
};

// BEGIN IMMEDIATE … COMMIT; rolled back when left by an exception. IMMEDIATE
// takes the write lock up front, so a writer waits (busy timeout) at BEGIN
// rather than failing half-way.
class Transaction {
 public:
  Transaction(Impl& s, const char* begin = "BEGIN IMMEDIATE") : s_(s) { s_.exec(begin); }
  ~Transaction() {
    if (!done_) sqlite3_exec(s_.db, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit() {
    s_.exec("COMMIT");
    done_ = true;
  }

 private:
  Impl& s_;
  bool done_ = false;
};

std::int64_t pragmaInt(Impl& s, const char* name) {
  Statement st(s, std::string("PRAGMA ") + name);
  if (!st.step()) s.fail(std::string("cannot read PRAGMA ") + name);
  return st.int64At(0);
}

std::string notCampaign(const std::string& path, std::string_view why) {
  return path + ": not a campaign database (" + std::string(why) +
         "); expected a file written by ftsim campaign, or a new path";
}

// Reads the identity pragmas; creates the schema in an empty, writable
// database; refuses anything that is not a campaign database of a schema
// this build reads.
void checkIdentity(Impl& s, bool writable) {
  std::int64_t app = 0;
  try {
    app = pragmaInt(s, "application_id");
  } catch (const InputError&) {
    // SQLITE_NOTADB: a text file or other non-SQLite bytes.
    throw InputError(notCampaign(s.path, sqlite3_errmsg(s.db)));
  }
  if (app == 0 && writable) {
    // Nothing is changed (not even the journal mode) before the file is
    // known to be empty: another program's database is left as it was.
    Transaction t(s);
    // Another process may have created it while we waited for the lock.
    if (pragmaInt(s, "application_id") == 0) {
      Statement count(s, "SELECT count(*) FROM sqlite_master");
      count.step();
      if (count.int64At(0) != 0)
        throw InputError(notCampaign(s.path, "an SQLite database with other tables"));
      s.exec(kSchema);
      s.exec(("PRAGMA application_id = " + std::to_string(kApplicationId)).c_str());
      s.exec(("PRAGMA user_version = " + std::to_string(Store::kSchemaVersion)).c_str());
    }
    t.commit();
    app = pragmaInt(s, "application_id");
  }
  if (app != kApplicationId)
    throw InputError(notCampaign(s.path, app == 0 ? "an empty or foreign SQLite database"
                                                  : "an SQLite database of another program"));
  const std::int64_t version = pragmaInt(s, "user_version");
  if (version > Store::kSchemaVersion)
    throw InputError(s.path + ": campaign database schema version " + std::to_string(version) +
                     " is newer than this ftsim reads (" + std::to_string(Store::kSchemaVersion) +
                     "); use the ftsim that wrote it");
  if (version != Store::kSchemaVersion)
    throw InputError(s.path + ": campaign database schema version " + std::to_string(version) +
                     " is unknown; expected " + std::to_string(Store::kSchemaVersion));
}

}  // namespace

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;
Store::~Store() = default;

const std::string& Store::path() const { return impl_->path; }

Store Store::open(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw ConfigError(path + ": directory " + dir.string() +
                      " does not exist; create it or give a database path in an existing one");
  if (fs::is_directory(p, ec))
    throw InputError(path + ": is a directory; expected a campaign database file");
  sqlite3* db = nullptr;
  const int rc =
      sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  auto impl = std::make_unique<Impl>(path, db);
  if (rc != SQLITE_OK) impl->fail("cannot open database");
  sqlite3_busy_timeout(db, kBusyTimeoutMs);
  checkIdentity(*impl, /*writable=*/true);
  impl->exec("PRAGMA journal_mode = WAL");
  // NORMAL in WAL mode: a commit is in the WAL (the OS's page cache) when
  // insert() returns, so a killed campaign (kill -9, a crash, OOM) loses
  // nothing committed; power loss may lose the last commits, never corrupt
  // the file, and a resumed campaign re-runs what was lost. FULL syncs the
  // WAL at every commit: measured (Store.SurvivesKill9AtRandomInstants
  // prints it) ~250 trials/s with FULL against ~3300 with NORMAL on the
  // development VM's ext4 — one fsync, ~4 ms, per trial, which would cap
  // job-level campaigns (milliseconds per trial) below their target rate.
  impl->exec("PRAGMA synchronous = NORMAL");
  impl->exec("PRAGMA foreign_keys = ON");
  return Store(std::move(impl));
}

Store Store::openReadOnly(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path + ": no campaign database there; expected the --db of a campaign");
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  auto impl = std::make_unique<Impl>(path, db);
  if (rc != SQLITE_OK) impl->fail("cannot open database");
  sqlite3_busy_timeout(db, kBusyTimeoutMs);
  checkIdentity(*impl, /*writable=*/false);
  return Store(std::move(impl));
}

void Store::begin(const CampaignRow& c, const std::vector<ArchitectureProgress>& plan) {
  Impl& s = *impl_;
  Transaction t(s);
  if (const auto stored = campaign()) {
    if (stored->config_digest != c.config_digest)
      throw InputError(s.path + " holds campaign " + stored->name +
                       " with another configuration (digest " + stored->config_digest +
                       ", this one " + c.config_digest + "); use another --db or the same config");
    t.commit();
    return;
  }
  {
    Statement st(s,
                 "INSERT INTO campaign (id, name, config_text, config_digest, seed, version, "
                 "planned) VALUES (1, ?, ?, ?, ?, ?, ?)");
    st.bind(c.name);
    st.bind(c.config_text);
    st.bind(c.config_digest);
    st.bind(seedText(c.seed));
    st.bind(c.version);
    st.bind(c.planned);
    st.step();
  }
  for (const ArchitectureProgress& a : plan) {
    Statement st(s, "INSERT INTO plan (architecture, level, planned) VALUES (?, ?, ?)");
    st.bind(a.architecture);
    st.bind(std::string(levelName(a.level)));
    st.bind(a.planned);
    st.step();
    FTSIM_CHECK(!st.hitPrimaryKey(), "an (architecture, level) twice in a campaign plan");
  }
  t.commit();
}

std::optional<CampaignRow> Store::campaign() const {
  Statement st(*impl_,
               "SELECT name, config_text, config_digest, version, seed, planned FROM campaign "
               "WHERE id = 1");
  if (!st.step()) return std::nullopt;
  CampaignRow c;
  st.read("name", c.name);
  st.read("config_text", c.config_text);
  st.read("config_digest", c.config_digest);
  st.read("version", c.version);
  st.read("seed", seedText(c.seed));
  st.read("planned", c.planned);
  return c;
}

namespace {
template <class V, class G>
void visitGoldenColumns(V& v, G& g) {
  v("architecture", g.architecture);
  v("scenario", g.scenario);
  v("seed", seedText(g.seed));
  v("records_digest", g.records_digest);
  v("cycles", g.cycles);
  v("traverse_end", g.end);
  v("mission_s", g.mission_s);
  v("metres", g.metres);
  v("compute_s", g.compute_s);
  v("live_upsets_per_cycle", g.live_upsets_per_cycle);
  v("upsets_per_hour", g.upsets_per_hour);
}

std::vector<std::string> goldenColumns() {
  ColumnNames c;
  GoldenRow g;
  visitGoldenColumns(c, g);
  return c.names;
}
}  // namespace

void Store::putGolden(const GoldenRow& g) {
  Impl& s = *impl_;
  Transaction t(s);
  std::optional<GoldenRow> stored;
  {
    Statement st(s, "SELECT " + joined(goldenColumns()) +
                        " FROM golden WHERE architecture = ? AND scenario = ?");
    st.bind(g.architecture);
    st.bind(g.scenario);
    if (st.step()) {
      stored.emplace();
      Reader rd{st};
      visitGoldenColumns(rd, *stored);
    }
  }
  if (!stored) {
    Statement st(s, insertSql("golden", goldenColumns()));
    Binder b{st};
    visitGoldenColumns(b, g);
    st.step();
    t.commit();
    return;
  }
  if (*stored == g) {
    t.commit();
    return;
  }
  std::string diffs;
  auto differ = [&](const char* name, const std::string& was, const std::string& now) {
    if (was != now)
      diffs += (diffs.empty() ? "" : "; ") + std::string(name) + " stored " + was + ", now " + now;
  };
  differ("seed", std::to_string(stored->seed), std::to_string(g.seed));
  differ("records_digest", stored->records_digest, g.records_digest);
  differ("cycles", std::to_string(stored->cycles), std::to_string(g.cycles));
  differ("end", stored->end, g.end);
  differ("mission_s", detail::formatDouble(stored->mission_s), detail::formatDouble(g.mission_s));
  differ("metres", detail::formatDouble(stored->metres), detail::formatDouble(g.metres));
  throw InputError(s.path + ": golden run of " + g.architecture + " on " + g.scenario +
                   " differs from the stored one (" + diffs +
                   "); the build, the scenario or the config changed since the campaign began");
}

std::vector<GoldenRow> Store::goldens() const {
  Statement st(
      *impl_, "SELECT " + joined(goldenColumns()) + " FROM golden ORDER BY architecture, scenario");
  std::vector<GoldenRow> out;
  while (st.step()) {
    GoldenRow g;
    Reader rd{st};
    visitGoldenColumns(rd, g);
    out.push_back(std::move(g));
  }
  return out;
}

void Store::insert(const TrialResult& r) {
  FTSIM_CHECK(r.level != TrialLevel::kJob || r.faults.size() == 1,
              "a job-level trial has exactly one fault");
  Impl& s = *impl_;
  Transaction t(s);
  {
    Statement st(s, insertSql("trial", trialColumns()));
    const std::size_t n = r.faults.size();
    Binder b{st};
    visitTrialColumns(b, r, n);
    st.step();
    FTSIM_CHECK(!st.hitPrimaryKey(), "a trial index stored twice");
  }
  Statement st(s, insertSql("fault", faultColumns()));
  for (std::size_t i = 0; i < r.faults.size(); ++i) {
    st.reset();
    st.bind(r.index);
    st.bind(static_cast<std::uint64_t>(i));
    Binder b{st};
    visitFaultColumns(b, r.faults[i]);
    st.step();
    FTSIM_CHECK(!st.hitPrimaryKey(), "a fault row stored twice");
  }
  t.commit();
}

std::vector<std::uint64_t> Store::doneIndices() const {
  Statement st(*impl_, "SELECT idx FROM trial ORDER BY idx");
  std::vector<std::uint64_t> out;
  while (st.step()) out.push_back(static_cast<std::uint64_t>(st.int64At(0)));
  return out;
}

std::vector<TrialResult> Store::trials() const {
  Impl& s = *impl_;
  // One read transaction: both queries see the same snapshot even while
  // another process keeps inserting.
  Transaction t(s, "BEGIN");
  std::vector<TrialResult> out;
  std::vector<std::size_t> counts;
  {
    Statement st(s, "SELECT " + joined(trialColumns()) + " FROM trial ORDER BY idx");
    while (st.step()) {
      TrialResult r;
      std::size_t n = 0;
      Reader rd{st};
      visitTrialColumns(rd, r, n);
      out.push_back(std::move(r));
      counts.push_back(n);
    }
  }
  Statement st(s, "SELECT " + joined(faultColumns()) + " FROM fault ORDER BY trial, ordinal");
  std::size_t at = 0;
  while (st.step()) {
    const auto trial = static_cast<std::uint64_t>(st.int64At(0));
    const auto ordinal = static_cast<std::uint64_t>(st.int64At(1));
    while (at < out.size() && out[at].index < trial) ++at;
    if (at == out.size() || out[at].index != trial || ordinal != out[at].faults.size())
      throw InputError(s.path + ": fault row (trial " + std::to_string(trial) + ", ordinal " +
                       std::to_string(ordinal) +
                       ") has no place in the trial table: the database is damaged");
    FaultRow f;
    st.skip(2);
    Reader rd{st};
    visitFaultColumns(rd, f);
    out[at].faults.push_back(std::move(f));
  }
  for (std::size_t i = 0; i < out.size(); ++i)
    if (out[i].faults.size() != counts[i])
      throw InputError(s.path + ": trial " + std::to_string(out[i].index) + " has " +
                       std::to_string(out[i].faults.size()) + " fault rows, expected " +
                       std::to_string(counts[i]) + ": the database is damaged");
  t.commit();
  return out;
}

std::vector<ArchitectureProgress> Store::progress() const {
  std::map<std::pair<std::string, TrialLevel>, ArchitectureProgress> by;
  auto entry = [&](const std::string& arch, TrialLevel level) -> ArchitectureProgress& {
    auto& e = by[{arch, level}];
    e.architecture = arch;
    e.level = level;
    return e;
  };
  Transaction t(*impl_, "BEGIN");
  {
    Statement st(*impl_, "SELECT architecture, level, planned FROM plan");
    while (st.step()) {
      std::string arch;
      TrialLevel level{};
      std::uint64_t planned = 0;
      st.read("architecture", arch);
      st.read("level", levelText(level));
      st.read("planned", planned);
      entry(arch, level).planned = planned;
    }
  }
  {
    Statement st(*impl_, "SELECT architecture, level, count(*) FROM trial GROUP BY 1, 2");
    while (st.step()) {
      std::string arch;
      TrialLevel level{};
      std::uint64_t done = 0;
      st.read("architecture", arch);
      st.read("level", levelText(level));
      st.read("done", done);
      entry(arch, level).done = done;
    }
  }
  t.commit();
  std::vector<ArchitectureProgress> out;
  for (auto& [key, e] : by) out.push_back(std::move(e));
  return out;
}

std::string Store::resultsText() const {
  std::string out;
  for (const GoldenRow& g : goldens()) {
    out += "golden architecture=";
    detail::appendEscaped(out, g.architecture);
    out += " scenario=";
    detail::appendEscaped(out, g.scenario);
    out += " seed=" + std::to_string(g.seed) + " records-digest=";
    detail::appendEscaped(out, g.records_digest);
    out += " cycles=" + std::to_string(g.cycles) + " end=";
    detail::appendEscaped(out, g.end);
    out += " mission-s=" + detail::formatDouble(g.mission_s) +
           " metres=" + detail::formatDouble(g.metres) +
           " compute-s=" + detail::formatDouble(g.compute_s) +
           " live-upsets-per-cycle=" + detail::formatDouble(g.live_upsets_per_cycle) +
           " upsets-per-hour=" + detail::formatDouble(g.upsets_per_hour) + "\n";
  }
  for (const TrialResult& r : trials()) out += resultsLines(r);
  return out;
}

}  // namespace ftsim::campaign
