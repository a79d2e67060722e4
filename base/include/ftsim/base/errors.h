// The error types that cross module boundaries.
//
// ftsim has three kinds of failure (gem5's panic vs fatal):
//   * a bug — FTSIM_CHECK aborts (check.h);
//   * bad input from the user (a config, a CLI value, an image, a camera model
//     file, a frame on the wire from an untrusted peer) — one of the exceptions
//     below, caught by the CLI, which prints its message once and exits with 2;
//   * a modelled fault (SEU, timeout, vote mismatch) — data: an enum or status
//     that is counted and reported, never thrown.
#pragma once

#include <stdexcept>
#include <string>

namespace ftsim {

/// Bad user input: the message names what was wrong and what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A bad configuration (file or --set override): the message names the source,
/// the key path, the bad value and what was expected.
class ConfigError : public InputError {
 public:
  using InputError::InputError;
};

}  // namespace ftsim
