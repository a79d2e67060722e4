// `ftsim calibrate --table3`: fit the table processors' costs to the seed's
// Tables 2–3 and show paper vs model.
#include <cmath>
#include <filesystem>
#include <sstream>

#include "ftsim/app/cli.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"
#include "ftsim/base/json.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/experiments/calibration_scene.h"
#include "ftsim/timing/calibration.h"

namespace ftsim::app {

using namespace rh_proc;      // NOLINT: the flight software this layer drives
using namespace timing;       // NOLINT: modelled time
using namespace experiments;  // NOLINT
namespace {

struct TableProcessor {
  const char* name;
  const char* description;
  double clock_mhz;
  bool rad_hard;
  double digest_ns_per_byte;
};

// The processors the seed timed (§5) and what their files say about them.
constexpr TableProcessor kTableProcessors[] = {
    {"rad6000-20", "BAE RAD6000, 20 MHz (MER flight processor class)", 20, true, 250},
    {"sparc-300", "Sun Ultra 10, Sparc 300 MHz (seed Table 3)", 300, false, 16.7},
    {"pentium3-500", "Intel Pentium III, 500 MHz, Linux (seed Table 3)", 500, false, 10},
    {"r3000-12", "MIPS R3000, 12 MHz (Athena SDM rover, seed Table 2)", 12, false, 420},
};

std::string processorFile(const TableProcessor& p, const FittedProcessor& f) {
  ProcessorSpec s;
  s.name = p.name;
  s.description = p.description;
  s.clock_mhz = p.clock_mhz;
  s.rad_hard = p.rad_hard;
  std::string borrowed;
  for (const Row r : f.borrowed)
    borrowed += (borrowed.empty() ? "" : ", ") + std::string(rowKey(r));
  s.calibration = std::string(std::string(p.name) == "r3000-12" ? "Table 2" : "Table 3") +
                  " fit by `ftsim calibrate --table3 --write`" +
                  (borrowed.empty() ? "" : "; borrowed (untimed) rows: " + borrowed);
  s.costs = f.costs;
  s.digest_ns_per_byte = p.digest_ns_per_byte;
  std::ostringstream o;
  o << "# " << p.description << ".\n"
    << "# Written by `ftsim calibrate --table3 --write` from the seed's timing tables;\n"
    << "# costs are [s per call, s per unit, s per second unit] of each timing row.\n# Digest"
    << " cost is an estimate (~5 cycles per byte at the core clock).\n"
    << dumpParams(s);
  return o.str();
}

int runCalibrate(const CommandContext& ctx) {
  if (!ctx.vm["table3"].as<bool>())
    throw UsageError("nothing to calibrate: give --table3 (fit to the seed's Tables 2-3)");
  const auto work = referenceWork(ctx.config.world, ctx.config.gestalt);
  const auto fits = fitTables(work);
  const auto rows = compareWithTables(fits, work);
  if (ctx.json) {
    for (const auto& r : rows)
      ctx.out << JsonLine()
                     .add("record", "comparison")
                     .add("processor", r.processor)
                     .add("grid_cm", r.grid_cm)
                     .add("stage", r.stage)
                     .add("paper_s", r.paper_s)
                     .add("model_s", r.model_s)
                     .add("err_pct", r.err_pct)
              << "\n";
    for (const auto& f : fits)
      for (const Row row : allRows())
        ctx.out << JsonLine()
                       .add("record", "coefficient")
                       .add("processor", f.name)
                       .add("row", rowKey(row))
                       .add("per_call_s", f.costs[row][0])
                       .add("per_unit_s", f.costs[row][1])
                       .add("per_unit2_s", f.costs[row][2])
                       .add("borrowed", std::find(f.borrowed.begin(), f.borrowed.end(), row) !=
                                            f.borrowed.end())
                << "\n";
  } else {
    char buf[256];
    std::string last;
    for (const auto& r : rows) {
      if (r.processor != last) {
        ctx.out << "\n"
                << r.processor << "\n  grid  stage             paper [s]    model [s]    error\n";
        last = r.processor;
      }
      // A stage the paper did not time (0 s) has no relative error.
      if (std::isfinite(r.err_pct))
        std::snprintf(buf, sizeof buf, "  %2d cm %-16s %10.4g  %11.4g  %+7.1f %%\n", r.grid_cm,
                      r.stage.c_str(), r.paper_s, r.model_s, r.err_pct);
      else
        std::snprintf(buf, sizeof buf, "  %2d cm %-16s %10.4g  %11.4g  (untimed)\n", r.grid_cm,
                      r.stage.c_str(), r.paper_s, r.model_s);
      ctx.out << buf;
    }
    ctx.out << "\nfitted coefficients [s per call, s per unit, s per unit2] (* = borrowed from "
               "another processor)\n";
    for (const auto& f : fits) {
      ctx.out << "  " << f.name << "\n";
      for (const Row row : allRows()) {
        const bool b = std::find(f.borrowed.begin(), f.borrowed.end(), row) != f.borrowed.end();
        std::snprintf(buf, sizeof buf, "    %-15s %12.5g %12.5g%s\n",
                      std::string(rowKey(row)).c_str(), f.costs[row][0], f.costs[row][1],
                      b ? " *" : "");
        ctx.out << buf;
      }
    }
    ctx.out << "\nreference work per grid (units of each row)\n";
    for (const auto& w : work) {
      ctx.out << "  " << w.grid_cm << " cm:";
      for (const Row row : allRows()) {
        const auto& n = w.work[row];
        std::snprintf(buf, sizeof buf, n[2] > 0 ? " %s=%.0f+%.0f" : " %s=%.0f",
                      std::string(rowKey(row)).c_str(), n[1], n[2]);
        ctx.out << buf;
      }
      ctx.out << "\n";
    }
  }
  if (ctx.vm.count("write")) {
    const std::string dir = ctx.vm["write"].as<std::string>();
    if (!std::filesystem::is_directory(dir))
      throw InputError("--write " + dir + ": not a directory");
    for (const auto& p : kTableProcessors)
      for (const auto& f : fits)
        if (f.name == p.name)
          writeFileAtomically(dir + "/" + p.name + ".yaml", processorFile(p, f));
    if (!ctx.json) ctx.out << "wrote the fitted processor files to " << dir << "\n";
  }
  return kExitOk;
}

}  // namespace

std::vector<CommandSpec> calibrateCommands() {
  return {
      {"calibrate", "fit processor costs to the seed's Table 3 (and Table 2); print paper vs model",
       "--table3 [--write DIR] [--json]",
       [](po::options_description& d) {
         d.add_options()("table3", po::bool_switch(), "fit to Tables 2-3 of the seed (required)")(
             "write", po::value<std::string>()->value_name("DIR"),
             "also write the fitted processor files there, e.g. configs/processors (default: "
             "none)");
       },
       runCalibrate, true, true},
  };
}

}  // namespace ftsim::app

// Declared with the fit (timing/calibration.h); written here beside the
// command that writes the files, which owns their layout.
namespace ftsim::timing {
std::string calibratedProcessorFile(const std::string& name, const FittedProcessor& fit) {
  for (const auto& p : app::kTableProcessors)
    if (name == p.name) return app::processorFile(p, fit);
  return {};
}
}  // namespace ftsim::timing
