// `ftsim report`: the report a reviewer reads (see report_build.h).
#include <spdlog/spdlog.h>

#include "ftsim/app/cli.h"
#include "ftsim/base/json.h"
#include "report_build.h"

namespace ftsim::app {
namespace {

int runReport(const CommandContext& ctx) {
  ReportOptions o;
  if (ctx.vm.count("db")) o.db = ctx.vm["db"].as<std::string>();
  if (ctx.vm.count("throughput")) o.throughput_dir = ctx.vm["throughput"].as<std::string>();
  if (o.db.empty() && o.throughput_dir.empty())
    throw UsageError(
        "ftsim report needs --db FILE (a campaign database) and/or --throughput DIR (the "
        "--out-dir of ftsim throughput)");
  o.out_dir = ctx.vm["out-dir"].as<std::string>();
  o.worst = ctx.vm["worst"].as<int>();
  const ReportResult r = buildReport(o);
  if (ctx.json) {
    for (const ReportPart& p : r.parts)
      ctx.out << JsonLine()
                     .add("record", "part")
                     .add("part", p.number)
                     .add("id", p.id)
                     .add("title", p.title)
                     .add("available", p.available)
                     .add("figures", p.figures.empty() ? "" : p.figures.front())
                     .add("reading", p.reading)
              << "\n";
    ctx.out << JsonLine()
                   .add("record", "report")
                   .add("out_dir", r.out_dir)
                   .add("index", r.index)
                   .add("markdown", r.markdown)
            << "\n";
  } else {
    for (const ReportPart& p : r.parts)
      ctx.out << p.title << (p.available ? "" : " (needs --db)") << "\n";
    ctx.out << "wrote " << r.index << " and " << r.markdown << "\n";
  }
  return kExitOk;
}

}  // namespace

std::vector<CommandSpec> reportCommands() {
  return {
      {"report",
       "the report a reviewer reads: index.html and report.md with figures (throughput, the "
       "speed vs navigation-error trade, outcome classes, rates vs SEU rate, Table 3, the worst "
       "trials, the configuration) from a campaign database and/or a throughput run",
       "(--db FILE | --throughput DIR | both) [--out-dir DIR] [--worst N] [--json]",
       [](po::options_description& d) {
         d.add_options()("db", po::value<std::string>()->value_name("FILE"),
                         "campaign database (SQLite) of ftsim campaign (default: none)")(
             "throughput", po::value<std::string>()->value_name("DIR"),
             "the --out-dir of ftsim throughput (its throughput.csv) for part 1 instead of the "
             "campaign's golden runs (default: none)")(
             "out-dir", po::value<std::string>()->default_value("out/report")->value_name("DIR"),
             "where index.html, report.md, figures/ and data/ go; replaced whole (a new or empty "
             "directory, or an earlier report)")(
             "worst", po::value<int>()->default_value(3)->value_name("N"),
             "traverse maps of the N worst traverse-level trials, 1..6");
       },
       runReport, false, true},
  };
}

}  // namespace ftsim::app
