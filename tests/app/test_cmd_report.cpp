// `ftsim report` on the command line: bad input exits 2 naming what was
// wrong and leaves nothing behind; a report from a throughput run alone;
// the Markdown and HTML writers. (The report of a real campaign and its
// browser check are CTest tests in tests/report/.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "cli_run.h"
#include "ftsim/app/report_document.h"
#include "ftsim/campaign/store.h"

namespace ftsim::app {
namespace {

namespace fs = std::filesystem;
using test::run;

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("ftsim_cmd_report_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove_all(p);
  return p;
}

// Nothing beside `out` but what was there: no staging directory left.
bool noLeftovers(const fs::path& out) {
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    if (e.path().filename().string().starts_with("." + out.filename().string())) return false;
  return true;
}

TEST(CmdReport, BadInputExitsTwoNamingWhatWasWrongAndWritesNothing) {
  const fs::path out = scratch("out");
  auto r = run({"report", "--out-dir", out.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--db"), std::string::npos) << r.err;

  r = run({"report", "--db", scratch("absent.sqlite").string(), "--out-dir", out.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("absent.sqlite"), std::string::npos) << r.err;

  const fs::path text = scratch("notes.sqlite");
  std::ofstream(text) << "not a database\n";
  r = run({"report", "--db", text.string(), "--out-dir", out.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("notes.sqlite"), std::string::npos) << r.err;

  const fs::path empty = scratch("empty.sqlite");
  { campaign::Store::open(empty.string()); }
  r = run({"report", "--db", empty.string(), "--out-dir", out.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("holds no campaign"), std::string::npos) << r.err;

  r = run({"report", "--throughput", scratch("no-run").string(), "--out-dir", out.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("throughput.csv"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(noLeftovers(out));

  // A file, and a folder of someone else's files, are not output directories.
  const fs::path file = scratch("a-file");
  std::ofstream(file) << "x\n";
  r = run({"report", "--db", empty.string(), "--out-dir", file.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not a directory"), std::string::npos) << r.err;
  const fs::path theirs = scratch("theirs");
  fs::create_directories(theirs);
  std::ofstream(theirs / "keep.txt") << "mine\n";
  r = run({"report", "--db", empty.string(), "--out-dir", theirs.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not an ftsim report"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(theirs / "keep.txt"));

  r = run({"report", "--db", empty.string(), "--out-dir", out.string(), "--worst", "0"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--worst"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(noLeftovers(out));
}

TEST(CmdReport, FromAThroughputRunAloneReplacingAnEarlierReport) {
  const fs::path run_dir = scratch("throughput"), out = scratch("report");
  fs::create_directories(run_dir);
  std::ofstream(run_dir / "throughput.csv")
      << "architecture,policy,compute_s,compute_only_s,overhead_s,cycle_s,metres_per_hour,"
         "baseline,speedup_vs_baseline,master_only\n"
         "master-only-rad750-133,master-only,8.5,8.5,0,39.3,31.2,master-only-rad750-133,1,true\n"
         "tmr-3xg4,tmr,1.1,0.85,0.25,31.8,38.4,master-only-rad750-133,7.7,false\n";
  for (int pass = 0; pass < 2; ++pass) {
    const auto r =
        run({"report", "--throughput", run_dir.string(), "--out-dir", out.string(), "--json"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("\"record\":\"report\""), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\"id\":\"trade\",\"title\":\"2. The trade: speed-up against navigation "
                         "errors\",\"available\":false"),
              std::string::npos)
        << r.out;
    for (const char* f : {"index.html", "report.md", "figures/throughput.png", "figures/table3.png",
                          "data/throughput.csv", "data/table3.csv"})
      EXPECT_TRUE(fs::exists(out / f)) << f;
    EXPECT_TRUE(noLeftovers(out));
  }
  // The reading is the data's: tmr-3xg4's overhead share of 0.25 / 1.1.
  std::ifstream md(out / "report.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(text.find("tmr-3xg4 is the fastest at 7.70x"), std::string::npos) << text;
  EXPECT_NE(text.find("22.7 %"), std::string::npos) << text;
}

TEST(ReportDocument, MarkdownAndHtmlEscapeTextAndKeepTablesWhole) {
  ReportDocument d;
  d.title = "a <b> & c";
  d.lead = "x_y *z* [w]";
  ReportSection s;
  s.id = "one";
  s.title = "1. One";
  s.paragraph("p | q").table({{"name", "n"}, {{"a|b", "1"}}, {false, true}});
  s.figure({"figures/f.png", "alt \"text\"", "caption"}).preformatted("a: 1\n", "config");
  s.links("Data:", {{"f.csv", "data/f.csv"}});
  d.sections.push_back(s);
  const std::string md = reportMarkdown(d), html = reportHtml(d);
  EXPECT_NE(md.find("# a &lt;b> &amp; c"), std::string::npos) << md;
  EXPECT_NE(md.find("x\\_y \\*z\\* \\[w\\]"), std::string::npos) << md;
  EXPECT_NE(md.find("| a\\|b | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("|---|---:|"), std::string::npos) << md;
  EXPECT_NE(md.find("```\na: 1\n```"), std::string::npos) << md;
  EXPECT_NE(html.find("<h1>a &lt;b&gt; &amp; c</h1>"), std::string::npos) << html;
  EXPECT_NE(html.find("<a href=\"#one\">1. One</a>"), std::string::npos) << html;
  EXPECT_NE(html.find("<section id=\"one\">"), std::string::npos) << html;
  EXPECT_NE(html.find("alt=\"alt &quot;text&quot;\""), std::string::npos) << html;
  EXPECT_NE(html.find("<td class=\"n\">1</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<details><summary>config</summary>"), std::string::npos) << html;
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(referencedFiles(d), (std::vector<std::string>{"figures/f.png", "data/f.csv"}));
}

}  // namespace
}  // namespace ftsim::app
