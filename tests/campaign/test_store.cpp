#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "ftsim/base/errors.h"
#include "ftsim/campaign/store.h"
#include "ftsim/campaign/trial_result.h"

namespace ftsim::campaign {
namespace {

// A scratch folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    static int n = 0;
    dir_ = std::filesystem::temp_directory_path() /
           ("ftsim_store_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    std::filesystem::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  std::filesystem::path dir_;
};

// A double with all 53 bits of mantissa in use, so that any rounding on the
// way through text or SQLite shows.
double fullDouble(std::mt19937_64& rng, double scale) {
  return std::ldexp(static_cast<double>(rng() >> 11), -53) * scale;
}

// Trial `i` of a made-up campaign: deterministic in i, both levels, 0–4
// faults on traverse trials, strings with every escaped character.
TrialResult makeTrial(std::uint64_t i) {
  std::mt19937_64 rng(i * 7919 + 1);
  TrialResult r;
  r.index = i;
  r.level = i % 3 == 2 ? TrialLevel::kTraverse : TrialLevel::kJob;
  r.architecture = i % 2 ? "dmr-temporal-g4" : "simplex g4";
  r.scenario = "yard\\a";
  r.seed = rng();
  r.runner = static_cast<int>(i % 4);
  r.host_ms = fullDouble(rng, 5000);
  const int nfaults = r.level == TrialLevel::kJob ? 1 : static_cast<int>(i % 5);
  if (r.level == TrialLevel::kJob) {
    r.job_outcome = i % 7 == 0 ? "sdc" : "corrected";
    r.job = i % 2 ? "gestalt" : "stereo";
    r.cycle = static_cast<int>(rng() % 40);
    r.arc_as_golden = i % 7 != 0;
    r.recovery_s = fullDouble(rng, 3);
    r.decisions = "agree=1 retry=" + std::to_string(i % 3);
  } else {
    r.cycles = 40;
    r.golden_cycles = 41;
    r.arcs_differing = static_cast<int>(i % 6);
    r.first_arc_difference = r.arcs_differing ? 3 : -1;
    r.state_cycles_differing = static_cast<int>(i % 4);
    r.reconverged_at = i % 4 ? 9 : -1;
    r.hazards = static_cast<unsigned>(i % 2);
    r.end = i % 5 ? "goal" : "collision";
    r.golden_end = "goal";
    r.final_distance = fullDouble(rng, 2);
    r.golden_final_distance = fullDouble(rng, 2);
    r.max_path_deviation = fullDouble(rng, 0.5);
    r.time_lost_s = fullDouble(rng, 100);
    r.mission_s = 1280 + fullDouble(rng, 10);
    r.golden_mission_s = 1280;
    r.metres = fullDouble(rng, 12);
  }
  for (int k = 0; k < nfaults; ++k) {
    FaultRow f;
    f.text = "cycle=" + std::to_string(k) + ",job=stereo,target=data,bit=" + std::to_string(rng());
    f.target = k % 2 ? "code" : "data";
    f.device = k % 3;
    f.cycle = k * 5;
    f.job = k == 3 ? "" : "stereo";
    f.job_index = k % 2;
    f.replica = k;
    f.time_s = r.level == TrialLevel::kJob ? 0 : fullDouble(rng, 1200);
    f.status = "applied";
    f.detail = k == 1 ? "line one\nline\ttwo \\ back\r" : "";
    f.outcome = "masked";
    f.replica_outcome = k == 2 ? "" : "sdc";
    f.job_outcome = "corrected";
    r.faults.push_back(f);
  }
  return r;
}

TrialResult withoutBookkeeping(TrialResult r) {
  r.runner = 0;
  r.host_ms = 0;
  return r;
}

CampaignRow campaignRow() {
  CampaignRow c;
  c.name = "seu-yard";
  c.config_text = "campaign:\n  trials: 400\n";
  c.config_digest = "d1fb573aa";
  c.version = "ftsim 0.1.0 (test)";
  c.seed = std::numeric_limits<std::uint64_t>::max() - 5;  // beyond int64
  c.planned = 400;
  return c;
}

GoldenRow goldenRow(const std::string& arch) {
  GoldenRow g;
  g.architecture = arch;
  g.scenario = "yard\\a";
  g.seed = 42;
  g.records_digest = "0123456789abcdef0123456789abcdef";
  g.cycles = 41;
  g.end = "goal";
  g.mission_s = 1280.125;
  g.metres = 11.75;
  return g;
}

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// Raw SQL on the file, as a user with the sqlite3 shell would see it.
std::int64_t sqlCount(const std::string& path, const char* sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  std::int64_t n = -1;
  if (sqlite3_step(st) == SQLITE_ROW) n = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(db);
  return n;
}

void sqlExec(const std::string& path, const char* sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(db);
}

// ---------------------------------------------------------------- wire form

TEST(TrialWire, RoundTrips) {
  for (std::uint64_t i = 0; i < 60; ++i) {
    const TrialResult r = makeTrial(i);
    const std::string line = encode(r);
    EXPECT_EQ(line.find('\n'), std::string::npos) << line;
    EXPECT_EQ(decodeTrialResult(line), r) << line;
  }
}

TEST(TrialWire, ExtremeValuesRoundTripExactly) {
  TrialResult r = makeTrial(2);
  r.index = std::numeric_limits<std::uint64_t>::max();
  r.seed = std::numeric_limits<std::uint64_t>::max();
  r.cycle = std::numeric_limits<int>::min();
  r.hazards = std::numeric_limits<unsigned>::max();
  r.recovery_s = std::numeric_limits<double>::denorm_min();
  r.final_distance = -0.0;
  r.time_lost_s = std::numeric_limits<double>::infinity();
  r.metres = -std::numeric_limits<double>::max();
  r.mission_s = 0.1;
  r.architecture = "";
  r.decisions = " leading and trailing ";
  r.faults.at(0).detail = "\\s is not a space; \\\\ is two";
  const TrialResult back = decodeTrialResult(encode(r));
  EXPECT_EQ(back, r);
  EXPECT_TRUE(std::signbit(back.final_distance));
  EXPECT_EQ(back.recovery_s, std::numeric_limits<double>::denorm_min());

  r.max_path_deviation = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(decodeTrialResult(encode(r)).max_path_deviation));
}

TEST(TrialWire, MalformedLinesAreRefusedNamingTheField) {
  const std::string good = encode(makeTrial(4));  // job-level: one fault
  ASSERT_NO_THROW(decodeTrialResult(good));
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  struct Case {
    std::string line, expect;
  };
  const std::vector<Case> cases = {
      {"", "'format'"},
      {"ftsim-trial/2" + good.substr(good.find(' ')), "'format'"},
      {replaced(" seed=", " sed="), "'seed'"},
      {replaced(" cycle=", " cycle=x"), "'cycle'"},
      {replaced(" level=job", " level=jab"), "job or traverse"},
      {replaced(" arc-as-golden=", " arc-as-golden=2"), "'arc-as-golden'"},
      {replaced(" recovery-s=", " recovery-s=1.5.5"), "'recovery-s'"},
      {replaced(" f.detail=", " f.detail=\\q"), "'f.detail'"},
      {replaced(" f.detail=", " f.detail=a\nb"), "raw line break"},
      {replaced(" faults=1", " faults=2"), "line ends"},
      {replaced(" faults=1", " faults=0"), "nothing after the last fault"},
      {good + " extra=1", "nothing after the last fault"},
      {good.substr(0, good.find(" runner=")), "'runner'"},
      {replaced(" idx=4", " idx=-4"), "'idx'"},
  };
  for (const Case& c : cases) {
    const std::string m = messageOf([&] { decodeTrialResult(c.line); });
    EXPECT_NE(m.find(c.expect), std::string::npos) << "line: " << c.line << "\nmessage: " << m;
    EXPECT_NE(m.find("trial result line"), std::string::npos) << m;
  }
}

TEST(TrialWire, ResultsLinesLeaveBookkeepingOut) {
  TrialResult a = makeTrial(7);
  TrialResult b = a;
  b.runner = 99;
  b.host_ms = 1e9;
  EXPECT_EQ(resultsLines(a), resultsLines(b));
  EXPECT_NE(encode(a), encode(b));
  b.faults.at(0).outcome = "sdc";
  EXPECT_NE(resultsLines(a), resultsLines(b));
  // One trial line and a line per fault.
  const TrialResult t = makeTrial(14);  // traverse, 4 faults
  ASSERT_EQ(t.faults.size(), 4u);
  const std::string text = resultsLines(t);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 5);
  EXPECT_EQ(text.rfind("trial ", 0), 0u);
}

// -------------------------------------------------------------------- store

TEST(Store, RoundTrip) {
  TempDir tmp;
  const std::string path = tmp.path("c.db");
  std::vector<TrialResult> expected;
  {
    Store s = Store::open(path);
    EXPECT_EQ(s.campaign(), std::nullopt);
    s.begin(campaignRow(), {{"dmr-temporal-g4", TrialLevel::kJob, 14},
                            {"simplex g4", TrialLevel::kJob, 14},
                            {"simplex g4", TrialLevel::kTraverse, 12}});
    s.putGolden(goldenRow("simplex g4"));
    s.putGolden(goldenRow("dmr-temporal-g4"));
    // Out of order, as runners finish.
    for (std::uint64_t i : {5, 3, 17, 0, 1, 2, 4, 16, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15})
      s.insert(makeTrial(i));
  }
  for (std::uint64_t i = 0; i < 18; ++i) expected.push_back(makeTrial(i));

  for (bool read_only : {false, true}) {
    Store s = read_only ? Store::openReadOnly(path) : Store::open(path);
    EXPECT_EQ(s.path(), path);
    EXPECT_EQ(s.campaign(), campaignRow());
    EXPECT_EQ(s.goldens(),
              (std::vector<GoldenRow>{goldenRow("dmr-temporal-g4"), goldenRow("simplex g4")}));
    EXPECT_EQ(s.trials(), expected);
    std::vector<std::uint64_t> idx(18);
    std::iota(idx.begin(), idx.end(), 0);
    EXPECT_EQ(s.doneIndices(), idx);
    // Trials 0..17: level traverse when i % 3 == 2 (all of 2, 5, …, 17; odd ones are dmr).
    EXPECT_EQ(s.progress(),
              (std::vector<ArchitectureProgress>{{"dmr-temporal-g4", TrialLevel::kJob, 14, 6},
                                                 {"dmr-temporal-g4", TrialLevel::kTraverse, 0, 3},
                                                 {"simplex g4", TrialLevel::kJob, 14, 6},
                                                 {"simplex g4", TrialLevel::kTraverse, 12, 3}}));
    std::string text;
    for (const TrialResult& r : expected) text += resultsLines(r);
    const std::string rt = s.resultsText();
    EXPECT_EQ(rt.substr(rt.size() - text.size()), text);
    EXPECT_EQ(rt.rfind("golden architecture=dmr-temporal-g4 scenario=yard\\\\a seed=42 ", 0), 0u)
        << rt.substr(0, 200);
  }
  // Whole by SQL alone (the check store.h documents), seeds as decimal text.
  EXPECT_EQ(sqlCount(path,
                     "SELECT count(*) FROM trial WHERE fault_count != "
                     "(SELECT count(*) FROM fault WHERE fault.trial = trial.idx)"),
            0);
  // 12 job-level trials with one fault; traverse trials 2, 5, 8, 11, 14, 17 with i % 5.
  EXPECT_EQ(sqlCount(path, "SELECT count(*) FROM fault"), 12 + 2 + 0 + 3 + 1 + 4 + 2);
  EXPECT_EQ(sqlCount(path, "SELECT count(*) FROM campaign WHERE seed = '18446744073709551610'"), 1);
  EXPECT_EQ(sqlCount(path, "PRAGMA user_version"), Store::kSchemaVersion);
}

TEST(Store, NaNIsKeptAsNull) {
  TempDir tmp;
  const std::string path = tmp.path("nan.db");
  TrialResult r = makeTrial(2);
  r.max_path_deviation = std::numeric_limits<double>::quiet_NaN();
  {
    Store s = Store::open(path);
    s.insert(r);
  }
  EXPECT_EQ(sqlCount(path, "SELECT count(*) FROM trial WHERE max_path_deviation IS NULL"), 1);
  const auto back = Store::openReadOnly(path).trials();
  ASSERT_EQ(back.size(), 1u);
  EXPECT_TRUE(std::isnan(back[0].max_path_deviation));
}

TEST(Store, BeginWithAnotherConfigIsRefused) {
  TempDir tmp;
  const std::string path = tmp.path("c.db");
  Store::open(path).begin(campaignRow());
  CampaignRow same = campaignRow();
  same.version = "ftsim 0.2.0";  // a resumed run with a newer build: same campaign
  Store s = Store::open(path);
  EXPECT_NO_THROW(s.begin(same));
  EXPECT_EQ(s.campaign()->version, campaignRow().version) << "the first run's row is kept";
  CampaignRow other = campaignRow();
  other.config_digest = "ffff0000";
  const std::string m = messageOf([&] { s.begin(other); });
  EXPECT_NE(m.find(path + " holds campaign seu-yard with another configuration"), std::string::npos)
      << m;
  EXPECT_NE(m.find("d1fb573aa"), std::string::npos) << m;
  EXPECT_NE(m.find("use another --db or the same config"), std::string::npos) << m;
  EXPECT_EQ(s.campaign(), campaignRow());
}

TEST(Store, GoldenThatDiffersIsRefused) {
  TempDir tmp;
  const std::string path = tmp.path("g.db");
  Store s = Store::open(path);
  s.putGolden(goldenRow("simplex g4"));
  EXPECT_NO_THROW(s.putGolden(goldenRow("simplex g4")));
  GoldenRow changed = goldenRow("simplex g4");
  changed.records_digest = "ffffffffffffffffffffffffffffffff";
  changed.mission_s = 1281;
  const std::string m = messageOf([&] { s.putGolden(changed); });
  EXPECT_NE(m.find(path), std::string::npos) << m;
  EXPECT_NE(m.find("golden run of simplex g4"), std::string::npos) << m;
  EXPECT_NE(m.find("records_digest"), std::string::npos) << m;
  EXPECT_NE(m.find("mission_s"), std::string::npos) << m;
  EXPECT_EQ(m.find("metres"), std::string::npos) << "only what differs: " << m;
  EXPECT_EQ(s.goldens(), std::vector<GoldenRow>{goldenRow("simplex g4")});
}

TEST(Store, BadFilesAreRefusedNamingThePath) {
  TempDir tmp;
  const std::string text = tmp.path("notes.txt");
  std::ofstream(text) << "this is a text file, not a database\n" << std::string(4096, 'x') << "\n";
  std::string m = messageOf([&] { Store::open(text); });
  EXPECT_NE(m.find(text + ": not a campaign database"), std::string::npos) << m;
  m = messageOf([&] { Store::openReadOnly(text); });
  EXPECT_NE(m.find(text + ": not a campaign database"), std::string::npos) << m;

  const std::string missing_dir = tmp.path("no/such/dir/c.db");
  EXPECT_THROW(Store::open(missing_dir), ConfigError);
  m = messageOf([&] { Store::open(missing_dir); });
  EXPECT_NE(m.find(missing_dir), std::string::npos) << m;
  EXPECT_NE(m.find("does not exist"), std::string::npos) << m;
  EXPECT_FALSE(std::filesystem::exists(tmp.path("no")));

  const std::string absent = tmp.path("absent.db");
  m = messageOf([&] { Store::openReadOnly(absent); });
  EXPECT_NE(m.find(absent + ": no campaign database there"), std::string::npos) << m;
  EXPECT_FALSE(std::filesystem::exists(absent)) << "read-only open must not create it";

  m = messageOf([&] { Store::open(tmp.path("")); });
  EXPECT_NE(m.find("is a directory"), std::string::npos) << m;

  // Another program's SQLite database.
  const std::string foreign = tmp.path("foreign.db");
  sqlExec(foreign, "CREATE TABLE t (x); INSERT INTO t VALUES (1);");
  m = messageOf([&] { Store::open(foreign); });
  EXPECT_NE(m.find(foreign + ": not a campaign database"), std::string::npos) << m;
  EXPECT_EQ(sqlCount(foreign, "SELECT count(*) FROM sqlite_master"), 1) << "left untouched";

  // A campaign database from a newer ftsim.
  const std::string newer = tmp.path("newer.db");
  Store::open(newer);
  sqlExec(newer, "PRAGMA user_version = 2");
  m = messageOf([&] { Store::open(newer); });
  EXPECT_NE(m.find(newer + ": campaign database schema version 2 is newer"), std::string::npos)
      << m;
}

TEST(StoreDeathTest, StoringAnIndexTwiceIsABug) {
  TempDir tmp;
  const std::string path = tmp.path("d.db");
  Store::open(path).insert(makeTrial(3));
  // A fresh connection inside the death test's child: connections do not
  // survive fork.
  EXPECT_DEATH(Store::open(path).insert(makeTrial(3)), "a trial index stored twice");
  TrialResult two = makeTrial(4);
  two.faults.push_back(two.faults.at(0));
  EXPECT_DEATH(Store::open(path).insert(two), "exactly one fault");
  EXPECT_EQ(Store::open(path).doneIndices(), std::vector<std::uint64_t>{3});
}

// --------------------------------------------------------------- kill -9

constexpr std::uint64_t kKillTrials = 5000;

// The order a runner would insert the plan in: shuffled, seeded.
std::vector<std::uint64_t> planOrder() {
  std::vector<std::uint64_t> order(kKillTrials);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(1309);
  for (std::size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng() % (i + 1)]);
  return order;
}

// One writer run, as `ftsim campaign` resumes: begin, golden, the plan's
// missing trials in plan order. Reports every committed index on `ack`
// (8 bytes each) after insert() returned. Bookkeeping differs per attempt.
void writerRun(const std::string& path, int attempt, int ack) {
  Store s = Store::open(path);
  s.begin(campaignRow());
  s.putGolden(goldenRow("simplex g4"));
  const std::vector<std::uint64_t> done = s.doneIndices();
  for (std::uint64_t i : planOrder()) {
    if (std::binary_search(done.begin(), done.end(), i)) continue;
    TrialResult r = makeTrial(i);
    r.runner = attempt;
    r.host_ms = attempt * 1000.0 + static_cast<double>(i);
    s.insert(r);
    if (ack >= 0 && ::write(ack, &i, sizeof i) != sizeof i) _exit(4);
  }
}

TEST(Store, SurvivesKill9AtRandomInstants) {
  TempDir tmp;
  const std::string reference = tmp.path("reference.db");
  const std::string killed = tmp.path("killed.db");

  // The uninterrupted writer; its time gives the insert rate.
  const auto t0 = std::chrono::steady_clock::now();
  writerRun(reference, 0, -1);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "insert rate: " << static_cast<double>(kKillTrials) / secs
            << " trials/s (WAL, synchronous=NORMAL, " << kKillTrials << " trials, "
            << std::filesystem::temp_directory_path() << ")\n";

  std::mt19937_64 rng(20240613);
  std::vector<std::uint64_t> acknowledged;
  int kills_mid_run = 0;
  std::size_t stored_before = 0;
  for (int attempt = 1; attempt <= 8; ++attempt) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(fds[0]);
      try {
        writerRun(killed, attempt, fds[1]);
      } catch (...) {
        _exit(3);
      }
      _exit(0);
    }
    ::close(fds[1]);
    // Let it commit 1–30 trials, then kill it 0–3 ms later: inside a
    // transaction, a commit, a checkpoint or between trials.
    const int want = 1 + static_cast<int>(rng() % 30);
    for (int got = 0; got < want; ++got) {
      std::uint64_t i = 0;
      if (::read(fds[0], &i, sizeof i) != sizeof i) break;  // it finished
      acknowledged.push_back(i);
    }
    ::usleep(static_cast<useconds_t>(rng() % 3000));
    ::kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    // Acks written before the kill but not read yet are commits too.
    for (std::uint64_t i = 0; ::read(fds[0], &i, sizeof i) == sizeof i;) acknowledged.push_back(i);
    ::close(fds[0]);
    if (WIFSIGNALED(status)) {
      ASSERT_EQ(WTERMSIG(status), SIGKILL) << "the writer died by itself on attempt " << attempt;
      ++kills_mid_run;
    } else {
      ASSERT_EQ(WEXITSTATUS(status), 0) << "the writer failed on attempt " << attempt;
    }

    // Every stored trial whole and as written; none twice; nothing
    // acknowledged lost.
    Store s = Store::openReadOnly(killed);
    EXPECT_EQ(sqlCount(killed,
                       "SELECT count(*) FROM trial WHERE fault_count != "
                       "(SELECT count(*) FROM fault WHERE fault.trial = trial.idx)"),
              0);
    EXPECT_EQ(sqlCount(killed,
                       "SELECT count(*) FROM fault WHERE trial NOT IN "
                       "(SELECT idx FROM trial)"),
              0);
    const std::vector<TrialResult> trials = s.trials();  // throws if a trial is not whole
    for (const TrialResult& r : trials)
      EXPECT_EQ(withoutBookkeeping(r), withoutBookkeeping(makeTrial(r.index)));
    const std::vector<std::uint64_t> done = s.doneIndices();
    EXPECT_TRUE(std::adjacent_find(done.begin(), done.end()) == done.end());
    for (std::uint64_t i : acknowledged)
      EXPECT_TRUE(std::binary_search(done.begin(), done.end(), i)) << "lost trial " << i;
    EXPECT_GE(done.size(), stored_before + 1);
    std::cout << "attempt " << attempt << ": " << (WIFSIGNALED(status) ? "killed" : "finished")
              << " with " << done.size() << " trials stored\n";
    stored_before = done.size();
  }
  EXPECT_GE(kills_mid_run, 4) << "the kills must land while the writer is writing";
  EXPECT_LT(stored_before, kKillTrials) << "some trials must be left to resume";

  // Resume to the end: the same results as the uninterrupted writer's.
  writerRun(killed, 9, -1);
  const Store a = Store::openReadOnly(reference);
  const Store b = Store::openReadOnly(killed);
  EXPECT_EQ(b.doneIndices().size(), kKillTrials);
  EXPECT_EQ(a.resultsText(), b.resultsText());
  EXPECT_EQ(a.campaign(), b.campaign());
  EXPECT_NE(a.trials(), b.trials()) << "bookkeeping differs, resultsText ignores it";
}

}  // namespace
}  // namespace ftsim::campaign
