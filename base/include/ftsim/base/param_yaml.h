// YAML binding of the modules' parameter structs (see ftsim/base/params.h).
//
// `YamlReader` is a visitor that fills a struct from a YAML mapping: every key
// must name a field (unknown keys are rejected with the nearest spelling), each
// value must have the field's type, and fields that are absent keep their
// documented defaults. `YamlWriter` prints a struct back as YAML with each
// field's unit and doc as a comment, so `ftsim config show` documents itself.
//
// Errors are ftsim::ConfigError with one message naming the source (file and
// line, or the --set override), the key path, the bad value and what was
// expected. Not thread-safe; use one reader per load.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <concepts>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "ftsim/base/errors.h"
#include "ftsim/base/json.h"
#include "ftsim/base/params.h"

namespace ftsim {

/// Where a YAML node came from, for error messages.
struct NodeOrigin {
  std::string source;  ///< file path, or "--set key=value"
  int line = 0;        ///< 1-based line in the file; 0 when not from a file
};

/// The origins of the nodes of one loaded document, by full key path.
class OriginMap {
 public:
  explicit OriginMap(std::string file) : file_(std::move(file)) {}
  void markOverride(const std::string& path, const std::string& text) { overrides_[path] = text; }
  NodeOrigin origin(const std::string& path, const YAML::Node& node) const;

 private:
  std::string file_;
  std::map<std::string, std::string> overrides_;
};

namespace detail {

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};
template <class T>
struct IsArray : std::false_type {};
template <class T, std::size_t N>
struct IsArray<std::array<T, N>> : std::true_type {};

/// A parameter struct (has visit() and validate()), possibly inside a list.
template <class T>
concept ParamStruct = std::is_class_v<T> && requires(const T& t) {
  { t.validate() } -> std::same_as<ParamCheck>;
};

template <class E>
concept ConfigEnum = std::is_enum_v<E> && requires(E e) {
  enumNames(e);
};

template <class E>
std::string enumChoices() {
  std::string s;
  for (const auto& n : enumNames(E{})) s += (s.empty() ? "" : ", ") + std::string(n.name);
  return s;
}

template <class E>
std::string_view enumName(E v) {
  for (const auto& n : enumNames(E{}))
    if (n.value == v) return n.name;
  return "?";
}

}  // namespace detail

/// Fills a parameter struct from a YAML mapping node.
class YamlReader {
 public:
  YamlReader(const OriginMap& origins, std::string prefix, YAML::Node node)
      : origins_(origins), prefix_(std::move(prefix)), node_(std::move(node)) {}

  /// Reads `params` (which has a visit() method) from the node, rejecting
  /// unknown keys.
  template <class T>
  void read(T& params) {
    if (node_ && !node_.IsNull() && !node_.IsMap())
      fail(prefix_, node_, "a mapping of keys to values");
    params.visit(*this);
    rejectUnknownKeys();
  }

  template <class T>
  void operator()(const char* key, T& field, const char* /*unit*/, const char* /*doc*/) {
    known_.push_back(key);
    if (!node_ || !node_.IsMap()) return;
    const YAML::Node child = node_[key];
    if (!child) return;
    convert(path(key), child, field);
  }

  template <class T>
  void section(const char* key, T& sub, const char* /*doc*/) {
    known_.push_back(key);
    YAML::Node child = (node_ && node_.IsMap()) ? node_[key] : YAML::Node();
    YamlReader(origins_, path(key), child).read(sub);
  }

 private:
  std::string path(const char* key) const { return prefix_.empty() ? key : prefix_ + "." + key; }

  [[noreturn]] void fail(const std::string& key_path, const YAML::Node& n,
                         const std::string& expected) const {
    std::string value = "?";
    if (n.IsScalar())
      value = n.Scalar();
    else if (n.IsSequence())
      value = "a list";
    else if (n.IsMap())
      value = "a mapping";
    else if (n.IsNull())
      value = "nothing";
    throw ConfigError(where(key_path, n) + key_path + " = '" + value + "': expected " + expected);
  }

  std::string where(const std::string& key_path, const YAML::Node& n) const {
    const NodeOrigin o = origins_.origin(key_path, n);
    return o.source + (o.line > 0 ? ":" + std::to_string(o.line) : std::string()) + ": ";
  }

  void rejectUnknownKeys() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (std::find(known_.begin(), known_.end(), k) != known_.end()) continue;
      const std::string near = nearestSpelling(k, known_);
      const std::string full = path(k.c_str());
      std::string msg = where(full, kv.first) + "unknown key '" + full + "'";
      if (!near.empty())
        msg += "; did you mean '" + path(near.c_str()) + "'?";
      else
        msg += "; known keys here: " + joined(known_);
      throw ConfigError(msg);
    }
  }

  static std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  }

  static bool parseDouble(const std::string& s, double* out) {
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
    return ec == std::errc() && p == s.data() + s.size();
  }

  template <class T>
  void convert(const std::string& key_path, const YAML::Node& n, T& field) {
    if constexpr (std::is_same_v<T, bool>) {
      if (!n.IsScalar() || (n.Scalar() != "true" && n.Scalar() != "false"))
        fail(key_path, n, "true or false");
      field = n.Scalar() == "true";
    } else if constexpr (std::is_integral_v<T>) {
      long long v = 0;
      const std::string s = n.IsScalar() ? n.Scalar() : std::string();
      const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (!n.IsScalar() || ec != std::errc() || p != s.data() + s.size() ||
          v < static_cast<long long>(std::numeric_limits<T>::min()) ||
          static_cast<unsigned long long>(v) > std::numeric_limits<T>::max())
        fail(key_path, n, "an integer");
      field = static_cast<T>(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      double v = 0;
      if (!n.IsScalar() || !parseDouble(n.Scalar(), &v) || !std::isfinite(v))
        fail(key_path, n, "a finite number");
      field = static_cast<T>(v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!n.IsScalar()) fail(key_path, n, "a string");
      field = n.Scalar();
    } else if constexpr (detail::ConfigEnum<T>) {
      if (n.IsScalar())
        for (const auto& e : enumNames(T{}))
          if (n.Scalar() == e.name) {
            field = e.value;
            return;
          }
      std::vector<std::string> names;
      for (const auto& e : enumNames(T{})) names.emplace_back(e.name);
      const std::string near = n.IsScalar() ? nearestSpelling(n.Scalar(), names) : "";
      fail(key_path, n,
           "one of: " + detail::enumChoices<T>() +
               (near.empty() ? "" : " (did you mean '" + near + "'?)"));
    } else if constexpr (detail::ParamStruct<T>) {
      if (!n.IsMap()) fail(key_path, n, "a mapping of keys to values");
      YamlReader(origins_, key_path, n).read(field);
    } else if constexpr (detail::IsVector<T>::value) {
      using E = typename T::value_type;
      T out;
      if (n.IsSequence()) {
        for (std::size_t i = 0; i < n.size(); ++i) {
          E e{};
          convert(key_path + "[" + std::to_string(i) + "]", n[i], e);
          out.push_back(e);
        }
      } else if constexpr (std::is_same_v<E, std::string> || detail::ConfigEnum<E>) {
        // A comma-separated scalar, as the seed writes `step,rough,border`.
        if (!n.IsScalar()) fail(key_path, n, "a list");
        std::stringstream ss(n.Scalar());
        std::string item;
        while (std::getline(ss, item, ',')) {
          item.erase(0, item.find_first_not_of(' '));
          item.erase(item.find_last_not_of(' ') + 1);
          if (item.empty()) continue;
          E e{};
          convert(key_path, YAML::Node(item), e);
          out.push_back(e);
        }
      } else {
        fail(key_path, n, "a list of numbers");
      }
      field = std::move(out);
    } else if constexpr (detail::IsArray<T>::value) {
      if (!n.IsSequence() || n.size() != field.size())
        fail(key_path, n, "a list of " + std::to_string(field.size()) + " values");
      for (std::size_t i = 0; i < field.size(); ++i)
        convert(key_path + "[" + std::to_string(i) + "]", n[i], field[i]);
    } else {
      static_assert(sizeof(T) == 0, "unsupported parameter field type");
    }
  }

  const OriginMap& origins_;
  std::string prefix_;
  YAML::Node node_;
  std::vector<std::string> known_;
};

/// Prints a parameter struct as commented YAML.
class YamlWriter {
 public:
  explicit YamlWriter(std::ostream& os, int indent = 0) : os_(os), indent_(indent) {}

  template <class T>
  void operator()(const char* key, const T& field, const char* unit, const char* doc) {
    if constexpr (isStructList<T>()) {
      // A list of structs: one indented mapping per element.
      os_ << std::string(indent_, ' ') << key << ":  # " << doc << "\n";
      for (auto element : field) {
        os_ << std::string(indent_ + 2, ' ') << "-\n";
        YamlWriter w(os_, indent_ + 4);
        element.visit(w);
      }
    } else {
      os_ << std::string(indent_, ' ') << key << ": " << text(field);
      os_ << "  # " << doc;
      if (unit[0]) os_ << " [" << unit << "]";
      os_ << "\n";
    }
  }

  template <class T>
  void section(const char* key, T& sub, const char* doc) {
    os_ << std::string(indent_, ' ') << key << ":  # " << doc << "\n";
    YamlWriter w(os_, indent_ + 2);
    sub.visit(w);
  }

 private:
  template <class T>
  static constexpr bool isStructList() {
    if constexpr (detail::IsVector<T>::value) return detail::ParamStruct<typename T::value_type>;
    return false;
  }

  template <class T>
  static std::string text(const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      return v ? "true" : "false";
    } else if constexpr (std::is_integral_v<T>) {
      return std::to_string(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      return jsonNumber(v);  // shortest text that reads back identically
    } else if constexpr (std::is_same_v<T, std::string>) {
      return YAML::Dump(YAML::Node(v));
    } else if constexpr (detail::ConfigEnum<T>) {
      return std::string(detail::enumName(v));
    } else {
      std::string s = "[";
      for (const auto& e : v) s += (s.size() > 1 ? ", " : "") + text(e);
      return s + "]";
    }
  }

  std::ostream& os_;
  int indent_;
};

/// One YAML input: a file (or nothing) with `section.key=value` overrides
/// applied on top, and where each node came from.
class YamlDocument {
 public:
  /// Reads and parses `path` (if given), then applies the overrides in order.
  /// Throws ConfigError naming the file or override on failure.
  YamlDocument(const std::optional<std::string>& path, const std::vector<std::string>& overrides);
  const YAML::Node& root() const { return root_; }
  const OriginMap& origins() const { return origins_; }
  /// Throws ConfigError for a violated constraint, naming where the key was set.
  [[noreturn]] void rejectInvalid(const ParamError& err) const;

 private:
  YAML::Node root_;
  OriginMap origins_;
};

/// Loads a parameter struct T (with visit() and validate()) from a YAML file
/// plus overrides; absent keys keep T's defaults. Throws ConfigError.
template <class T>
T loadParams(const std::optional<std::string>& path,
             const std::vector<std::string>& overrides = {}) {
  const YamlDocument doc(path, overrides);
  T params;
  YamlReader(doc.origins(), "", doc.root()).read(params);
  if (const auto err = params.validate()) doc.rejectInvalid(*err);
  return params;
}

/// A parameter struct as commented YAML (a valid input to loadParams).
template <class T>
std::string dumpParams(T params) {
  std::ostringstream s;
  YamlWriter w(s);
  params.visit(w);
  return s.str();
}

}  // namespace ftsim
