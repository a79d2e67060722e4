#include <malloc.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <boost/program_options.hpp>
#include <cstdlib>
#include <iostream>
#include <map>
#include <opencv2/core/utility.hpp>
#include <optional>

#include "ftsim/base/file_io.h"
#include "ftsim/base/params.h"
#include "ftsim/coproc/fork_server.h"
#include "ftsim/coproc/worker_main.h"

namespace ftsim::coproc {
namespace {

namespace po = boost::program_options;

[[noreturn]] void usage(const std::string& program, const std::string& msg) {
  std::cerr << program << ": " << msg << " (see " << program << " --help)\n";
  std::_Exit(kWorkerExitUsage);
}

void setLimit(const std::string& program, int resource, std::uint64_t value, const char* what) {
  const rlimit lim{value, value};
  if (::setrlimit(resource, &lim) != 0)
    usage(program, std::string("cannot set ") + what + " limit");
}

struct CommandLine {
  WorkerOptions options;
  int fork_server_fd = -1;  ///< --fork-server FD; -1 = a worker
};

// The parsed command line; nullopt after --help. A bad one exits with
// kWorkerExitUsage. Sets up logging and the process limits.
std::optional<CommandLine> parseCommandLine(int argc, char** argv, const WorkerProgram& program) {
  const std::string& name = program.name;
  po::options_description desc("Usage: " + name +
                               " (--connect unix:PATH | --listen tcp://HOST:PORT --token-file F) "
                               "[options]\n" +
                               program.summary + "\n\nOptions");
  desc.add_options()(
      "connect", po::value<std::string>()->value_name("unix:PATH"),
      "connect to the master's Unix-domain socket (how the master spawns workers; default: none)")(
      "listen", po::value<std::string>()->value_name("tcp://HOST:PORT"),
      "listen for a master on TCP, e.g. tcp://127.0.0.1:7400 (port 0 picks one; default: none)")(
      "token-file", po::value<std::string>()->value_name("FILE"),
      "with --listen: file holding the token a master must present (required with --listen)")(
      "processor", po::value<std::string>()->default_value("host"),
      "processor model this worker stands for (reported in its hello)")(
      "max-address-space", po::value<std::uint64_t>()->value_name("MIB"),
      "limit the process address space [MiB] (default: no limit)")(
      "max-cpu", po::value<std::uint64_t>()->value_name("SECONDS"),
      "limit the process CPU time [s] (default: no limit)")(
      "max-payload", po::value<std::uint32_t>()->default_value(kDefaultMaxPayload),
      "largest frame payload accepted [bytes]")(
      "threads", po::value<int>()->default_value(1)->value_name("N"),
      "OpenCV threads per job, 0 = one per core (a co-processor is one processor)")(
      "once", po::bool_switch(), "with --listen: exit after the first master leaves")(
      "report-job-start", po::bool_switch(),
      "send a job-started message (job thread id, start instant) when a job begins; only for "
      "masters that expect it (default: off)")("log-level",
                                               po::value<std::string>()->default_value("info"),
                                               "trace, debug, info, warn, error or off (stderr)")(
      "fork-server", po::value<int>()->value_name("FD"),
      "serve as a master's fork server on socket FD (fork_server.h): warm up, then fork "
      "workers on request; only for a master that spawns it so")("help,h", po::bool_switch(),
                                                                 "show this help");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const po::unknown_option& e) {
    std::vector<std::string> names;
    for (const auto& o : desc.options()) names.push_back("--" + o->long_name());
    const std::string near = nearestSpelling(e.get_option_name(), names);
    usage(name, "unknown option '" + e.get_option_name() + "'" +
                    (near.empty() ? "" : "; did you mean '" + near + "'?"));
  } catch (const po::error& e) {
    usage(name, e.what());
  }
  if (vm["help"].as<bool>()) {
    std::cout << desc << "\n";
    return std::nullopt;
  }
  // A forked worker parses its own command line in the zygote's image,
  // where the logger already exists.
  spdlog::drop(name);
  auto logger = spdlog::stderr_color_mt(name);
  logger->set_pattern(name + "[%P]: [%l] %v");
  spdlog::set_default_logger(logger);
  static const std::map<std::string, spdlog::level::level_enum> kLevels = {
      {"trace", spdlog::level::trace}, {"debug", spdlog::level::debug},
      {"info", spdlog::level::info},   {"warn", spdlog::level::warn},
      {"error", spdlog::level::err},   {"off", spdlog::level::off}};
  const auto lvl = kLevels.find(vm["log-level"].as<std::string>());
  if (lvl == kLevels.end())
    usage(name, "--log-level: expected trace, debug, info, warn, error or off");
  spdlog::set_level(lvl->second);

  CommandLine cl;
  WorkerOptions& opt = cl.options;
  opt.processor = vm["processor"].as<std::string>();
  opt.max_payload = vm["max-payload"].as<std::uint32_t>();
  opt.serve_forever = !vm["once"].as<bool>();
  opt.report_job_start = vm["report-job-start"].as<bool>();
  const bool connect = vm.count("connect"), listen = vm.count("listen");
  if (vm.count("fork-server")) {
    if (connect || listen) usage(name, "--fork-server takes neither --connect nor --listen");
    cl.fork_server_fd = vm["fork-server"].as<int>();
    if (cl.fork_server_fd < 3) usage(name, "--fork-server: expected a socket fd >= 3");
  } else if (connect == listen)
    usage(name, "give exactly one of --connect unix:PATH or --listen tcp://HOST:PORT");
  if (connect) {
    const std::string c = vm["connect"].as<std::string>();
    if (c.rfind("unix:", 0) != 0 || c.size() <= 5)
      usage(name, "--connect '" + c + "': expected unix:PATH");
    opt.mode = WorkerOptions::Mode::kConnectUnix;
    opt.unix_path = c.substr(5);
  } else if (listen) {
    const std::string l = vm["listen"].as<std::string>();
    const auto ep = parseTcpEndpoint(l);
    if (!ep) usage(name, "--listen '" + l + "': expected tcp://HOST:PORT with PORT 0..65535");
    opt.mode = WorkerOptions::Mode::kListenTcp;
    opt.tcp_host = ep->host;
    opt.tcp_port = ep->port;
    if (!vm.count("token-file")) usage(name, "--listen needs --token-file FILE");
    try {
      opt.token = readTokenFile(vm["token-file"].as<std::string>());
    } catch (const InputError& e) {
      usage(name, std::string("--token-file: ") + e.what());
    }
  }
  opt.threads = vm["threads"].as<int>();
  if (opt.threads < 0 || opt.threads > 1024) usage(name, "--threads: expected 0..1024");
  if (vm.count("max-address-space"))
    setLimit(name, RLIMIT_AS, vm["max-address-space"].as<std::uint64_t>() << 20, "address-space");
  if (vm.count("max-cpu"))
    setLimit(name, RLIMIT_CPU, vm["max-cpu"].as<std::uint64_t>(), "CPU-time");

  return cl;
}

// Runs a worker from its options; ends the process.
[[noreturn]] void runAndExit(WorkerOptions opt, const WorkerProgram& program) {
  if (program.customise) program.customise(opt);
  const int code = runWorker(opt);
  spdlog::shutdown();
  std::fflush(stdout);
  // _Exit: a job abandoned mid-run may still hold its thread.
  std::_Exit(code);
}

}  // namespace

int workerMain(int argc, char** argv, const WorkerProgram& program) {
  // Keep freed job memory in the process. A job allocates and frees a few MB
  // of images, maps and frames on the job thread; glibc's default trimming
  // hands those pages back to the kernel after every job, so the next job
  // page-faults them in again (~1200 faults and ~2 ms of kernel time per
  // navigation cycle). Allocations up to 32 MiB stay on the heap and free
  // space is trimmed only beyond 64 MiB. Performance only: results, protocol
  // and limits (the address-space rlimit still applies) are unchanged. Not
  // persistent state either: freed memory is handed out again uninitialised
  // and every user writes it before reading (persistent_state.h).
  ::mallopt(M_MMAP_THRESHOLD, 32 << 20);
  ::mallopt(M_TRIM_THRESHOLD, 64 << 20);
  const std::optional<CommandLine> cl = parseCommandLine(argc, argv, program);
  if (!cl) return 0;
  if (cl->fork_server_fd < 0) runAndExit(cl->options, program);
  // The zygote: single-threaded (OpenCV runs its loops inline), its warm-up
  // jobs through the probes a worker of this program has.
  cv::setNumThreads(1);
  WorkerOptions zygote = cl->options;
  if (program.customise) program.customise(zygote);
  const int code = runForkServer(
      cl->fork_server_fd, zygote.probes, [&program](const std::vector<std::string>& args) {
        std::vector<char*> v;
        std::vector<std::string> copy = args;
        for (auto& a : copy) v.push_back(a.data());
        v.push_back(nullptr);
        const std::optional<CommandLine> forked =
            parseCommandLine(static_cast<int>(copy.size()), v.data(), program);
        if (!forked || forked->fork_server_fd >= 0) return kWorkerExitUsage;
        runAndExit(forked->options, program);
      });
  spdlog::shutdown();
  std::_Exit(code);
}

}  // namespace ftsim::coproc
