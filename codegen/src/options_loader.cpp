// Reads models/<robot>/options.yaml; unknown keys are errors so that typos do not pass silently.
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>

#include "codegen/model_loader.hpp"

namespace codegen {
namespace {

void check_keys(const YAML::Node& node, const std::set<std::string>& allowed, const std::string& path,
                const std::string& where) {
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    if (!allowed.contains(key))
      throw ModelError(fmt::format("{}:{}: unknown key '{}' in {}", path, kv.first.Mark().line + 1, key, where));
  }
}

template <class T>
T required(const YAML::Node& node, const char* key, const std::string& path, const std::string& where) {
  if (!node[key]) throw ModelError(fmt::format("{}:{}: {} has no '{}'", path, node.Mark().line + 1, where, key));
  try {
    return node[key].as<T>();
  } catch (const YAML::Exception& e) {
    throw ModelError(fmt::format("{}:{}: '{}' in {}: {}", path, node[key].Mark().line + 1, key, where, e.msg));
  }
}

ContactType parse_contact_type(const YAML::Node& node, const std::string& path) {
  const auto type = required<std::string>(node, "type", path, "a contact");
  if (type == "6d") return ContactType::Surface6D;
  if (type == "3d") return ContactType::Point3D;
  throw ModelError(fmt::format("{}:{}: contact type '{}' is neither '6d' (surface) nor '3d' (point)", path,
                               node["type"].Mark().line + 1, type));
}

// A frame entry is a link name, or {name, parent, translation} for a point fixed in a link.
FrameOption parse_frame(const YAML::Node& node, const std::string& path) {
  if (node.IsScalar()) return {node.as<std::string>(), "", {0, 0, 0}};
  check_keys(node, {"name", "parent", "translation"}, path, "a frame");
  const auto t = required<std::vector<double>>(node, "translation", path, "a frame");
  if (t.size() != 3)
    throw ModelError(fmt::format("{}:{}: 'translation' in a frame needs 3 values (m, in the parent link's axes)", path,
                                 node["translation"].Mark().line + 1));
  return {required<std::string>(node, "name", path, "a frame"), required<std::string>(node, "parent", path, "a frame"),
          {t[0], t[1], t[2]}};
}

}  // namespace

ModelOptions load_options(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw ModelError(fmt::format("{}: options file not found", path));
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ModelError(fmt::format("{}:{}: malformed YAML: {}", path, e.mark.line + 1, e.msg));
  }
  if (!root.IsMap()) throw ModelError(fmt::format("{}: expected a mapping at the top level", path));
  check_keys(root, {"robot", "base", "locked_joints", "frames", "contacts", "contact_sets"}, path, "the options");

  ModelOptions options;
  options.robot_name = required<std::string>(root, "robot", path, "the options");
  const auto base = required<std::string>(root, "base", path, "the options");
  if (base != "free_flyer" && base != "fixed")
    throw ModelError(fmt::format("{}: base '{}' is neither 'free_flyer' nor 'fixed'", path, base));
  options.free_flyer = base == "free_flyer";
  if (root["locked_joints"])
    for (const auto& kv : root["locked_joints"])
      options.locked_joints[kv.first.as<std::string>()] = kv.second.as<double>();
  if (root["frames"])
    for (const auto& f : root["frames"]) options.frames.push_back(parse_frame(f, path));
  if (root["contacts"])
    for (const auto& c : root["contacts"]) {
      check_keys(c, {"name", "frame", "type"}, path, "a contact");
      options.contacts.push_back({required<std::string>(c, "name", path, "a contact"),
                                  required<std::string>(c, "frame", path, "a contact"), parse_contact_type(c, path)});
    }
  if (root["contact_sets"])
    for (const auto& s : root["contact_sets"]) {
      check_keys(s, {"name", "contacts"}, path, "a contact set");
      options.contact_sets.push_back({required<std::string>(s, "name", path, "a contact set"),
                                      required<std::vector<std::string>>(s, "contacts", path, "a contact set")});
    }
  return options;
}

}  // namespace codegen
