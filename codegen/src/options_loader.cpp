// Reads models/<robot>/options.yaml; unknown keys are errors so that typos do not pass silently.
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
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

// Robot, frame, contact and contact-set names name generated code (namespaces, constants, functions).
void check_identifier(const std::string& name, const YAML::Node& at, const std::string& path, const std::string& what,
                      const std::string& hint = "") {
  const auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  if (!name.empty() && !std::isdigit(static_cast<unsigned char>(name[0])) && std::all_of(name.begin(), name.end(), word))
    return;
  throw ModelError(fmt::format("{}:{}: {} '{}' is not a C++ identifier (letters, digits and '_'), and it names "
                               "generated code{}", path, at.Mark().line + 1, what, name, hint));
}

void expect(bool ok, const YAML::Node& at, const std::string& path, const std::string& what) {
  if (!ok) throw ModelError(fmt::format("{}:{}: {}", path, at.Mark().line + 1, what));
}

// A frame entry is a link name, or {name, parent, translation} for a point fixed in a link.
FrameOption parse_frame(const YAML::Node& node, const std::string& path) {
  if (node.IsScalar()) {
    const auto link = node.as<std::string>();
    check_identifier(link, node, path, "frame",
                     fmt::format("; name the link's frame with {{name: <identifier>, parent: {}, translation: [0, 0, 0]}}",
                                 link));
    return {link, "", {0, 0, 0}};
  }
  expect(node.IsMap(), node, path, "a frame is a link name or {name, parent, translation}");
  check_keys(node, {"name", "parent", "translation"}, path, "a frame");
  const auto t = required<std::vector<double>>(node, "translation", path, "a frame");
  if (t.size() != 3)
    throw ModelError(fmt::format("{}:{}: 'translation' in a frame needs 3 values (m, in the parent link's axes)", path,
                                 node["translation"].Mark().line + 1));
  const auto name = required<std::string>(node, "name", path, "a frame");
  check_identifier(name, node, path, "frame");
  return {name, required<std::string>(node, "parent", path, "a frame"), {t[0], t[1], t[2]}};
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
  check_identifier(options.robot_name, root["robot"], path, "robot");
  const auto base = required<std::string>(root, "base", path, "the options");
  if (base != "free_flyer" && base != "fixed")
    throw ModelError(fmt::format("{}: base '{}' is neither 'free_flyer' nor 'fixed'", path, base));
  options.free_flyer = base == "free_flyer";
  if (const YAML::Node locked = root["locked_joints"]) {
    expect(locked.IsMap(), locked, path, "locked_joints is a map of joint: position (rad or m)");
    for (const auto& kv : locked) {
      const auto joint = kv.first.as<std::string>();
      double position = 0;
      try {
        position = kv.second.as<double>();
      } catch (const YAML::Exception&) {
        position = std::nan("");
      }
      if (!std::isfinite(position))
        throw ModelError(fmt::format("{}:{}: locked joint '{}': the position must be a number (rad or m)", path,
                                     kv.second.Mark().line + 1, joint));
      options.locked_joints[joint] = position;
    }
  }
  if (const YAML::Node frames = root["frames"]) {
    expect(frames.IsSequence(), frames, path, "frames is a list");
    for (const auto& f : frames) options.frames.push_back(parse_frame(f, path));
  }
  if (const YAML::Node contacts = root["contacts"]) {
    expect(contacts.IsSequence(), contacts, path, "contacts is a list");
    for (const auto& c : contacts) {
      expect(c.IsMap(), c, path, "a contact is {name, frame, type}");
      check_keys(c, {"name", "frame", "type"}, path, "a contact");
      const auto name = required<std::string>(c, "name", path, "a contact");
      check_identifier(name, c, path, "contact");
      const auto frame = required<std::string>(c, "frame", path, "a contact");
      check_identifier(frame, c, path, fmt::format("contact '{}': frame", name),
                       "; declare a frame {name: <identifier>, parent: <link>, translation: [0, 0, 0]} and name it here");
      options.contacts.push_back({name, frame, parse_contact_type(c, path)});
    }
  }
  if (const YAML::Node sets = root["contact_sets"]) {
    expect(sets.IsSequence(), sets, path, "contact_sets is a list");
    std::set<std::string> names;
    for (const auto& s : sets) {
      expect(s.IsMap(), s, path, "a contact set is {name, contacts}");
      check_keys(s, {"name", "contacts"}, path, "a contact set");
      const auto name = required<std::string>(s, "name", path, "a contact set");
      check_identifier(name, s, path, "contact set");
      expect(names.insert(name).second, s, path, fmt::format("contact set '{}' is defined twice", name));
      options.contact_sets.push_back({name, required<std::vector<std::string>>(s, "contacts", path, "a contact set")});
    }
  }
  return options;
}

}  // namespace codegen
