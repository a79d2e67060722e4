// Internal: the pieces of the canonical text forms (wire lines, results
// text) shared by trial_result.cpp and store.cpp. Pure; thread-safe.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace ftsim::campaign::detail {

/// Appends `s` with the token separator and line breaks escaped, so that a
/// value never splits a token or a line: \\ \s \n \r \t.
inline void appendEscaped(std::string& out, std::string_view s) {
  for (char c : s) {
    switch (c) {
      case '\\':
        out += "\\\\";
        break;
      case ' ':
        out += "\\s";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        out += c;
    }
  }
}

/// %.17g: enough digits that strtod/from_chars give back the same double.
inline std::string formatDouble(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace ftsim::campaign::detail
