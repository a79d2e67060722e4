// Test support: a real `ftsim-coproc --listen tcp://127.0.0.1:0` child
// process (a co-processor "on another host", here on loopback), its token
// file, and the port it printed once it listened. Killed and reaped, its
// directory removed, on destruction.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "ftsim/base/file_io.h"

extern char** environ;

namespace ftsim::test {

class ListeningWorker {
 public:
  /// Starts the worker for `processor`, expecting `token`; waits (up to 30 s,
  /// for loaded hosts) for its port line. Throws std::runtime_error, leaving
  /// nothing behind, when it does not come up.
  ListeningWorker(const std::string& coproc, const std::string& processor, const std::string& token,
                  std::vector<std::string> extra_args = {})
      : token_(token) {
    static int instance = 0;
    dir_ = std::filesystem::temp_directory_path() /
           ("ftsim_tcpw_" + std::to_string(::getpid()) + "_" + std::to_string(instance++));
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "token") << token << "\n";
    const std::string out = (dir_ / "out").string(), err = (dir_ / "err").string();
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    std::vector<std::string> args = {coproc,         "--listen",  "tcp://127.0.0.1:0",
                                     "--token-file", tokenFile(), "--processor",
                                     processor};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
      pid_ = 0;
      cleanUp();
      throw std::runtime_error("cannot spawn " + coproc);
    }
    const std::string prefix = "listening on tcp://127.0.0.1:";
    for (int i = 0; i < 3000 && port_ == 0; ++i) {
      const std::string text = readFile(out);
      const auto at = text.find(prefix);
      if (at != std::string::npos && text.find('\n', at) != std::string::npos)
        port_ = static_cast<std::uint16_t>(std::stoi(text.substr(at + prefix.size())));
      else
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (port_ == 0) {
      cleanUp();
      throw std::runtime_error("the listening worker printed no port");
    }
  }
  ~ListeningWorker() { cleanUp(); }
  ListeningWorker(const ListeningWorker&) = delete;
  ListeningWorker& operator=(const ListeningWorker&) = delete;

  pid_t pid() const { return pid_; }
  std::uint16_t port() const { return port_; }
  std::string endpoint() const { return "tcp://127.0.0.1:" + std::to_string(port_); }
  const std::string& token() const { return token_; }
  std::string tokenFile() const { return (dir_ / "token").string(); }
  const std::filesystem::path& dir() const { return dir_; }
  /// What the worker logged so far.
  std::string stderrText() const { return readFile((dir_ / "err").string()); }

 private:
  void cleanUp() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      pid_ = 0;
    }
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  std::string token_;
  std::filesystem::path dir_;
  pid_t pid_ = 0;
  std::uint16_t port_ = 0;
};

}  // namespace ftsim::test
