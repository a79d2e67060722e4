// Invariant checks. A failed check is a bug in ftsim (gem5's `panic`): it
// prints where and why, then aborts, in every build type. Bad user input is
// never a check failure — it is rejected with a message and exit code 2 — and
// modelled faults are data, never checks.
//
// Thread-safe: a failing check writes one line to stderr and aborts.
#pragma once

#include <unistd.h>

#include <cerrno>  // program_invocation_short_name (glibc)
#include <cstdio>
#include <cstdlib>

namespace ftsim::detail {
[[noreturn]] inline void checkFailed(const char* expr, const char* msg, const char* file,
                                     int line) {
  // Named by program and pid: a worker hit by an injected fault may fail a
  // check (a modelled crash), which must not read as the master's bug.
  std::fprintf(stderr, "%s[%d]: internal error (bug): %s:%d: check '%s' failed%s%s\n",
               program_invocation_short_name, static_cast<int>(::getpid()), file, line, expr,
               msg[0] ? ": " : "", msg);
  std::abort();
}
}  // namespace ftsim::detail

/// Aborts with a message when `cond` is false; `msg` is a string literal.
#define FTSIM_CHECK(cond, msg)                                                 \
  do {                                                                         \
    if (!(cond)) ::ftsim::detail::checkFailed(#cond, msg, __FILE__, __LINE__); \
  } while (0)
