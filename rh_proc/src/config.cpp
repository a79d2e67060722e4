#include "ftsim/rh_proc/config.h"

#include <yaml-cpp/yaml.h>

#include <sstream>

#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"
#include "ftsim/rh_proc/param_yaml.h"

namespace ftsim::rh_proc {

NodeOrigin OriginMap::origin(const std::string& path, const YAML::Node& node) const {
  // An override of this key or of an enclosing section wins.
  for (std::string p = path;;) {
    if (const auto it = overrides_.find(p); it != overrides_.end())
      return {"--set " + it->second, 0};
    const auto dot = p.rfind('.');
    if (dot == std::string::npos) break;
    p.resize(dot);
  }
  const int line = node && node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  return {file_, line};
}

ParamCheck CameraCheckParams::validate() const {
  return firstError({
      checkThat(!model.empty(), "model", model, "a camera model file path"),
      checkPositive("grid-step", grid_step),
      checkPositive("max-roundtrip", max_roundtrip),
      checkPositive("max-jacobian-rel", max_jacobian_rel),
      checkPositive("probe-ahead", probe_ahead),
  });
}

namespace {
// Validates each section of the Config with its own validate(), prefixing the
// section key, so adding a section to Config::visit is all a module needs.
struct SectionValidator {
  ParamCheck first;
  template <class T>
  void operator()(const char*, T&, const char*, const char*) {}
  template <class T>
  void section(const char* key, T& sub, const char*) {
    if (!first)
      if (auto e = sub.validate()) first = e->within(key);
  }
};
}  // namespace

ParamCheck Config::validate() const {
  Config copy = *this;
  SectionValidator v;
  copy.visit(v);
  return v.first;
}

namespace {

// Applies `section.key=value` to the document, creating maps as needed.
void applyOverride(YAML::Node& root, const std::string& text, OriginMap& origins) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set " + text + ": expected section.key=value");
  const std::string path = text.substr(0, eq);
  const std::string value_text = text.substr(eq + 1);
  YAML::Node value;
  try {
    value = YAML::Load(value_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set " + text + ": value is not valid YAML: " + e.msg);
  }
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw ConfigError("--set " + text + ": empty key component in '" + path + "'");
    parts.push_back(p);
  }
  // Walk down with explicit node copies: yaml-cpp nodes are handles.
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node cur = chain.back();
    if (!cur.IsMap() && !cur.IsNull())
      throw ConfigError("--set " + text + ": '" + parts[i] + "' is not a section");
    if (!cur[parts[i]]) cur[parts[i]] = YAML::Node(YAML::NodeType::Map);
    chain.push_back(cur[parts[i]]);
  }
  chain.back()[parts.back()] = value;
  origins.markOverride(path, text);
}

}  // namespace

Config loadConfig(const std::optional<std::string>& path,
                  const std::vector<std::string>& overrides) {
  YAML::Node root(YAML::NodeType::Map);
  OriginMap origins(path.value_or("(defaults)"));
  if (path) {
    std::string text;
    try {
      text = readFile(*path);
    } catch (const InputError& e) {
      throw ConfigError(e.what());
    }
    try {
      root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
      throw ConfigError(*path + ":" + std::to_string(e.mark.line + 1) +
                        ": not valid YAML: " + e.msg);
    }
    if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    if (!root.IsMap())
      throw ConfigError(*path + ": expected a mapping of sections at the top level");
  }
  for (const auto& o : overrides) applyOverride(root, o, origins);

  Config config;
  YamlReader(origins, "", root).read(config);
  if (const auto err = config.validate()) {
    // Point at the line of the offending key when it came from the file.
    const std::string& key = err->key;
    // Node::reset rebinds the handle; operator= would overwrite the tree.
    YAML::Node n;
    n.reset(root);
    std::stringstream ss(key);
    for (std::string p; n && std::getline(ss, p, '.');) {
      YAML::Node child;
      if (n.IsMap()) child.reset(n[p]);
      n.reset(child);
    }
    const NodeOrigin o = origins.origin(key, n ? n : YAML::Node());
    const bool from_input = n && n.IsDefined();
    const std::string src = from_input ? o.source + (o.line > 0 ? ":" + std::to_string(o.line) : "")
                                       : o.source + " (default value)";
    throw ConfigError(src + ": " + key + " = '" + err->value + "': expected " + err->expected);
  }
  return config;
}

std::string dumpConfig(const Config& config) {
  std::ostringstream s;
  Config copy = config;
  YamlWriter w(s);
  copy.visit(w);
  return s.str();
}

}  // namespace ftsim::rh_proc
