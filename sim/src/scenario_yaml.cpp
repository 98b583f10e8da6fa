// SPDX-License-Identifier: GPL-3.0-or-later
// Scenario YAML → Scenario (docs/scenario-format.md). yaml-cpp throws; every call that can is inside
// one try block here, and conversions use YAML::convert<T>::decode, which reports instead of throwing.
// Whatever else is thrown (std::bad_alloc, a std::exception from yaml-cpp) becomes internal_error (guarded).
#include <manhole/sim/scenario.hpp>

#include <manhole/sensor/file.hpp>

#include "builtin_scenarios.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <exception>
#include <initializer_list>
#include <new>
#include <set>
#include <sstream>
#include <string>

namespace manhole::sim {
namespace {

struct ParseError {
  Status status;
  std::string message;
};

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(Status status, const YAML::Node& node, const std::string& what) const {
    std::ostringstream os;
    os << source_;
    if (node.IsDefined() && node.Mark().line >= 0) os << ":" << node.Mark().line + 1;
    os << ": " << what;
    throw ParseError{status, os.str()};
  }

  void require_map(const YAML::Node& node, const std::string& path) const {
    if (!node.IsMap()) fail(Status::invalid_field, node, path + " must be a mapping");
  }

  void check_keys(const YAML::Node& map, std::initializer_list<const char*> allowed, const std::string& path) const {
    for (const auto& kv : map) {
      std::string key;
      if (!kv.first.IsScalar()) fail(Status::invalid_field, kv.first, path + ": keys must be plain names");
      key = kv.first.Scalar();
      bool known = false;
      for (const char* a : allowed) known = known || key == a;
      if (!known) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(Status::unknown_key, kv.first, (path.empty() ? "" : path + ": ") + "unknown key '" + key +
                                                "' (known: " + list + ")");
      }
    }
  }

  YAML::Node required(const YAML::Node& map, const char* key, const std::string& path) const {
    YAML::Node n = map[key];
    if (!n.IsDefined() || n.IsNull()) fail(Status::missing_field, map, join(path, key) + " is missing");
    return n;
  }

  double number(const YAML::Node& node, const std::string& what) const {
    double v = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, v))
      fail(Status::invalid_field, node, what + " must be a number");
    if (!std::isfinite(v)) fail(Status::invalid_field, node, what + " must be finite, not " + node.Scalar());
    return v;
  }

  std::string text(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) fail(Status::invalid_field, node, what + " must be a string");
    return node.Scalar();
  }

  Eigen::Vector3d vec3(const YAML::Node& node, const std::string& what) const {
    if (!node.IsSequence() || node.size() != 3)
      fail(Status::invalid_field, node, what + " must be a list of 3 numbers [x, y, z]");
    Eigen::Vector3d v;
    for (std::size_t i = 0; i < 3; ++i) v[static_cast<Eigen::Index>(i)] = number(node[i], what + "[" + std::to_string(i) + "]");
    return v;
  }

  double optional_number(const YAML::Node& map, const char* key, const std::string& path, double fallback) const {
    YAML::Node n = map[key];
    if (!n.IsDefined() || n.IsNull()) return fallback;
    return number(n, join(path, key));
  }

  static std::string join(const std::string& path, const char* key) {
    return path.empty() ? std::string(key) : path + "." + key;
  }

  /// "manholes[2] (m3)" once the id is known.
  static std::string entry(const char* list, std::size_t i, const std::string& id) {
    std::string s = std::string(list) + "[" + std::to_string(i) + "]";
    if (!id.empty()) s += " (" + id + ")";
    return s;
  }

  std::string id_of(const YAML::Node& map, const std::string& path, bool required_id) const {
    YAML::Node n = map["id"];
    if (!n.IsDefined() || n.IsNull()) {
      if (required_id) fail(Status::missing_field, map, path + ".id is missing");
      return {};
    }
    return text(n, path + ".id");
  }

  YAML::Node list(const YAML::Node& root, const char* key) const {
    YAML::Node n = root[key];
    if (n.IsDefined() && !n.IsNull() && !n.IsSequence()) fail(Status::invalid_field, n, std::string(key) + " must be a list");
    return n;
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

Scenario read(const YAML::Node& root, const Reader& r) {
  if (!root.IsDefined() || root.IsNull()) r.fail(Status::missing_field, root, "the document is empty");
  r.require_map(root, "the document");
  r.check_keys(root, {"version", "name", "plate_thickness_m", "compartments", "manholes", "obstacles", "recesses", "start"}, "");
  Scenario s;
  s.source = r.source();
  {
    const YAML::Node v = r.required(root, "version", "");
    int version = 0;
    if (!v.IsScalar() || !YAML::convert<int>::decode(v, version)) r.fail(Status::invalid_field, v, "version must be an integer");
    if (version != 1) r.fail(Status::invalid_field, v, "version " + v.Scalar() + " is not supported (only 1)");
    s.version = version;
  }
  if (root["name"].IsDefined() && !root["name"].IsNull()) s.name = r.text(root["name"], "name");
  s.plate_thickness_m = r.optional_number(root, "plate_thickness_m", "", s.plate_thickness_m);

  const YAML::Node comps = r.list(root, "compartments");
  if (!comps.IsDefined() || comps.IsNull()) r.fail(Status::missing_field, root, "compartments is missing");
  for (std::size_t i = 0; i < comps.size(); ++i) {
    const YAML::Node c = comps[i];
    std::string path = Reader::entry("compartments", i, "");
    r.require_map(c, path);
    CompartmentSpec spec;
    spec.id = r.id_of(c, path, true);
    path = Reader::entry("compartments", i, spec.id);
    r.check_keys(c, {"id", "min", "max"}, path);
    spec.min_m = r.vec3(r.required(c, "min", path), path + ".min");
    spec.max_m = r.vec3(r.required(c, "max", path), path + ".max");
    s.compartments.push_back(spec);
  }

  const YAML::Node mans = r.list(root, "manholes");
  for (std::size_t i = 0; mans.IsDefined() && i < mans.size(); ++i) {
    const YAML::Node m = mans[i];
    std::string path = Reader::entry("manholes", i, "");
    r.require_map(m, path);
    ManholeSpec spec;
    spec.id = r.id_of(m, path, false);
    path = Reader::entry("manholes", i, spec.id);
    if (spec.id.empty()) spec.id = path;
    r.check_keys(m, {"id", "between", "center", "width_m", "height_m", "corner_radius_m", "rotation_deg"}, path);
    const YAML::Node between = r.required(m, "between", path);
    if (!between.IsSequence() || between.size() != 2)
      r.fail(Status::invalid_field, between, path + ".between must be a list of 2 compartment ids");
    spec.between = {r.text(between[0], path + ".between[0]"), r.text(between[1], path + ".between[1]")};
    spec.center_m = r.vec3(r.required(m, "center", path), path + ".center");
    spec.width_m = r.number(r.required(m, "width_m", path), path + ".width_m");
    spec.height_m = r.number(r.required(m, "height_m", path), path + ".height_m");
    spec.corner_radius_m = r.optional_number(m, "corner_radius_m", path, 0.0);
    spec.rotation_deg = r.optional_number(m, "rotation_deg", path, 0.0);
    s.manholes.push_back(spec);
  }

  const YAML::Node obs = r.list(root, "obstacles");
  for (std::size_t i = 0; obs.IsDefined() && i < obs.size(); ++i) {
    const YAML::Node o = obs[i];
    std::string path = Reader::entry("obstacles", i, "");
    r.require_map(o, path);
    ObstacleSpec spec;
    spec.id = r.id_of(o, path, false);
    path = Reader::entry("obstacles", i, spec.id);
    if (spec.id.empty()) spec.id = path;
    r.check_keys(o, {"id", "min", "max"}, path);
    spec.min_m = r.vec3(r.required(o, "min", path), path + ".min");
    spec.max_m = r.vec3(r.required(o, "max", path), path + ".max");
    s.obstacles.push_back(spec);
  }

  const YAML::Node recs = r.list(root, "recesses");
  for (std::size_t i = 0; recs.IsDefined() && i < recs.size(); ++i) {
    const YAML::Node x = recs[i];
    std::string path = Reader::entry("recesses", i, "");
    r.require_map(x, path);
    RecessSpec spec;
    spec.id = r.id_of(x, path, false);
    path = Reader::entry("recesses", i, spec.id);
    if (spec.id.empty()) spec.id = path;
    r.check_keys(x, {"id", "compartment", "center", "normal", "width_m", "height_m", "depth_m", "corner_radius_m",
                     "rotation_deg"}, path);
    spec.compartment = r.text(r.required(x, "compartment", path), path + ".compartment");
    spec.center_m = r.vec3(r.required(x, "center", path), path + ".center");
    spec.normal = r.vec3(r.required(x, "normal", path), path + ".normal");
    spec.width_m = r.number(r.required(x, "width_m", path), path + ".width_m");
    spec.height_m = r.number(r.required(x, "height_m", path), path + ".height_m");
    spec.depth_m = r.number(r.required(x, "depth_m", path), path + ".depth_m");
    spec.corner_radius_m = r.optional_number(x, "corner_radius_m", path, 0.0);
    spec.rotation_deg = r.optional_number(x, "rotation_deg", path, 0.0);
    s.recesses.push_back(spec);
  }

  s.start_m = r.vec3(r.required(root, "start", ""), "start");
  return s;
}

/// Runs `body` and turns any exception that is not the reader's own into a value: std::bad_alloc (a file
/// that needs more memory than there is) and any other std::exception yaml-cpp or the standard library
/// throws are internal_error naming `source`, never an exception out of the library. Building the
/// message can itself run out of memory; then the status alone is returned.
template <class F>
Result<Scenario> guarded(const std::string& source, F&& body) noexcept {
  const auto fail_quietly = [](Status status, const std::string& head, const char* what) noexcept {
    try {
      return fail<Scenario>(status, head + ": " + what);
    } catch (...) {
      return Result<Scenario>::failure(status, {});
    }
  };
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return fail_quietly(Status::internal_error, source, "out of memory reading the scenario");
  } catch (const std::exception& e) {
    return fail_quietly(Status::internal_error, source, e.what());
  } catch (...) {
    return fail_quietly(Status::internal_error, source, "unknown exception reading the scenario");
  }
}

Result<Scenario> parse_unguarded(std::string_view yaml_text, const std::string& source) {
  Scenario s;
  try {
    const YAML::Node root = YAML::Load(std::string(yaml_text));
    s = read(root, Reader(source));
  } catch (const ParseError& e) {
    return fail<Scenario>(e.status, e.message);
  } catch (const YAML::ParserException& e) {
    return fail<Scenario>(Status::parse_error, source + ":" + std::to_string(e.mark.line + 1) + ":" +
                                                           std::to_string(e.mark.column + 1) + ": not YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    return fail<Scenario>(Status::parse_error, source + ": " + e.what());
  }
  if (auto why = validate_scenario(s); !why.empty())
    return fail<Scenario>(Status::invalid_scenario, source + ": " + why);
  return succeed(std::move(s));
}

}  // namespace

Result<Scenario> parse_scenario(std::string_view yaml_text, const std::string& source) {
  return guarded(source, [&] { return parse_unguarded(yaml_text, source); });
}

Result<Scenario> load_scenario_file(const std::string& path) {
  return guarded(path, [&]() -> Result<Scenario> {
    constexpr std::size_t max_bytes = std::size_t{16} << 20;  // scenario files are a few KiB
    auto text = sensor::read_file(path, max_bytes);
    switch (text.status) {
      case sensor::FileStatus::ok: return parse_unguarded(text.value(), path);
      case sensor::FileStatus::too_large: return fail<Scenario>(Status::io_error, path + ": larger than 16 MiB");
      case sensor::FileStatus::out_of_memory:
        return fail<Scenario>(Status::internal_error, path + ": out of memory reading the scenario");
      default: return fail<Scenario>(Status::io_error, text.message);
    }
  });
}

Result<Scenario> load_scenario(const std::string& spec) {
  return guarded(spec, [&]() -> Result<Scenario> {
    constexpr std::string_view prefix = "builtin:";
    if (spec.rfind(prefix, 0) == 0) {
      const std::string name = spec.substr(prefix.size());
      const std::string_view yaml = builtin_scenario_yaml(name);
      if (yaml.empty()) {
        std::string names;
        for (const auto& n : builtin_scenario_names()) names += (names.empty() ? "" : ", ") + n;
        return fail<Scenario>(Status::invalid_argument,
                                      "unknown built-in scenario '" + name + "' (built-in: " + names + ")");
      }
      return parse_scenario(yaml, spec);
    }
    return load_scenario_file(spec);
  });
}

std::vector<std::string> builtin_scenario_names() {
  std::vector<std::string> names;
  for (const auto& b : detail::builtin_scenarios()) names.emplace_back(b.name);
  return names;
}

std::string_view builtin_scenario_yaml(std::string_view name) {
  for (const auto& b : detail::builtin_scenarios())
    if (b.name == name) return b.yaml;
  return {};
}

}  // namespace manhole::sim
