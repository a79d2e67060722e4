#include "ftsim/base/param_yaml.h"

#include <optional>
#include <sstream>

#include "ftsim/base/file_io.h"

namespace ftsim {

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

YamlDocument::YamlDocument(const std::optional<std::string>& path,
                           const std::vector<std::string>& overrides)
    : root_(YAML::NodeType::Map), origins_(path.value_or("(defaults)")) {
  if (path) {
    std::string text;
    try {
      text = readFile(*path);
    } catch (const InputError& e) {
      throw ConfigError(e.what());
    }
    try {
      root_ = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
      throw ConfigError(*path + ":" + std::to_string(e.mark.line + 1) +
                        ": not valid YAML: " + e.msg);
    }
    if (root_.IsNull()) root_ = YAML::Node(YAML::NodeType::Map);
    if (!root_.IsMap())
      throw ConfigError(*path + ": expected a mapping of sections at the top level");
  }
  for (const auto& o : overrides) applyOverride(root_, o, origins_);
}

void YamlDocument::rejectInvalid(const ParamError& err) const {
  // Point at the line of the offending key when it came from the input.
  const std::string& key = err.key;
  // Node::reset rebinds the handle; operator= would overwrite the tree.
  YAML::Node n;
  n.reset(root_);
  std::stringstream ss(key);
  for (std::string p; n && std::getline(ss, p, '.');) {
    // A list element is written name[i] (e.g. architectures[1]).
    std::optional<std::size_t> index;
    if (const auto open = p.find('['); open != std::string::npos && p.back() == ']') {
      const std::string digits = p.substr(open + 1, p.size() - open - 2);
      if (!digits.empty() && digits.find_first_not_of("0123456789") == std::string::npos)
        index = std::stoul(digits);
      p.resize(open);
    }
    YAML::Node child;
    if (n.IsMap()) child.reset(n[p]);
    if (index) {
      YAML::Node element;
      if (child && child.IsSequence() && *index < child.size()) element.reset(child[*index]);
      child.reset(element);
    }
    n.reset(child);
  }
  const NodeOrigin o = origins_.origin(key, n ? n : YAML::Node());
  const bool from_input = n && n.IsDefined();
  const std::string src = from_input ? o.source + (o.line > 0 ? ":" + std::to_string(o.line) : "")
                                     : o.source + " (default value)";
  throw ConfigError(src + ": " + key + " = '" + err.value + "': expected " + err.expected);
}

}  // namespace ftsim
