// A minimal writer for one JSON object per line (JSON Lines), the format every
// `--json` report prints. Keys are written in insertion order.
//
//   std::cout << JsonLine().add("case", "render_pair_512").add("ms", 41.2) << "\n";
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ostream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace ftsim {

/// `s` as a JSON string literal, quotes included.
inline std::string jsonQuote(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

/// A number as JSON: the shortest text that reads back identically
/// (std::to_chars); non-finite values become null.
inline std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

class JsonLine {
 public:
  JsonLine& add(std::string_view key, std::string_view v) { return raw(key, jsonQuote(v)); }
  JsonLine& add(std::string_view key, const char* v) { return raw(key, jsonQuote(v)); }
  JsonLine& add(std::string_view key, const std::string& v) { return raw(key, jsonQuote(v)); }
  JsonLine& add(std::string_view key, bool v) { return raw(key, v ? "true" : "false"); }
  template <class T>
  requires std::is_arithmetic_v<T> JsonLine& add(std::string_view key, T v) {
    if constexpr (std::is_integral_v<T>) return raw(key, std::to_string(v));
    return raw(key, jsonNumber(static_cast<double>(v)));
  }
  template <class T>
  requires std::is_arithmetic_v<T> JsonLine& add(std::string_view key, const std::vector<T>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) s += ",";
      if constexpr (std::is_integral_v<T>)
        s += std::to_string(v[i]);
      else
        s += jsonNumber(static_cast<double>(v[i]));
    }
    return raw(key, s + "]");
  }
  /// Adds an already-encoded JSON value (an object or array built elsewhere).
  JsonLine& raw(std::string_view key, std::string_view json) {
    body_ += body_.empty() ? "{" : ",";
    body_ += jsonQuote(key);
    body_ += ":";
    body_ += json;
    return *this;
  }
  std::string str() const { return body_.empty() ? "{}" : body_ + "}"; }

 private:
  std::string body_;
};

inline std::ostream& operator<<(std::ostream& os, const JsonLine& j) { return os << j.str(); }

}  // namespace ftsim
