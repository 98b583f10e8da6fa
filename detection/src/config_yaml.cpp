// SPDX-License-Identifier: GPL-3.0-or-later
// yaml-cpp throws; everything that can throw is inside one try block and becomes a status.

#include <manhole/detection/config_yaml.hpp>
#include <manhole/detection/config_members.hpp>
#include <manhole/sensor/file.hpp>

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <limits>
#include <locale>
#include <sstream>
#include <string_view>
#include <system_error>

namespace manhole::detection {
namespace {

using R = Result<DetectorConfig>;

constexpr std::size_t kMaxConfigBytes = std::size_t{1} << 20;  // 1 MiB: a full config is ~1 KiB

struct Failure {
  Status status;
  std::string message;
};

std::string where(const YAML::Node& node) {
  const auto m = node.Mark();
  if (m.line < 0) return "";
  return " (line " + std::to_string(m.line + 1) + ", column " + std::to_string(m.column + 1) + ")";
}

double number(const YAML::Node& node, const std::string& key) {
  double v = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, v) || !std::isfinite(v))
    throw Failure{Status::parse_error, key + ": not a finite number" + where(node)};
  return v;
}

std::int64_t integer(const YAML::Node& node, const std::string& key, std::int64_t lo, std::int64_t hi) {
  const double v = number(node, key);
  if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi))
    throw Failure{Status::invalid_config, key + ": must be an integer in [" + std::to_string(lo) + ", " +
                                              std::to_string(hi) + "]" + where(node)};
  return static_cast<std::int64_t>(v);
}

/// Every std::uint64_t, exactly: decimal digits (an optional '+') or 0x hex are read as an integer, not
/// through double, which holds every integer only up to 2^53 (2^53 + 1 read back as 2^53). Other YAML
/// spellings of a number ("1e3", "42.0") are accepted where double holds them exactly: up to 2^53.
std::uint64_t unsigned_integer(const YAML::Node& node, const std::string& key) {
  const auto refuse = [&]() {
    return Failure{Status::invalid_config, key + ": must be an integer in [0, " +
                                               std::to_string(std::numeric_limits<std::uint64_t>::max()) +
                                               "] (beyond 2^53 in decimal digits or 0x hex)" + where(node)};
  };
  if (!node.IsScalar()) throw Failure{Status::parse_error, key + ": not a finite number" + where(node)};
  std::string_view text = node.Scalar();
  if (text.size() > 1 && text.front() == '+') text.remove_prefix(1);
  int base = 10;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    text.remove_prefix(2);
    base = 16;
  }
  const bool digits = !text.empty() && text.find_first_not_of(base == 16 ? "0123456789abcdefABCDEF" : "0123456789") ==
                                           std::string_view::npos;
  if (digits) {
    std::uint64_t v = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v, base);
    if (r.ec != std::errc{} || r.ptr != text.data() + text.size()) throw refuse();  // beyond 2^64 - 1
    return v;
  }
  if (base == 16) throw refuse();
  const double v = number(node, key);
  if (v != std::floor(v) || v < 0.0 || v > 0x1p53) throw refuse();
  return static_cast<std::uint64_t>(v);
}

bool boolean(const YAML::Node& node, const std::string& key) {
  bool v = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, v))
    throw Failure{Status::parse_error, key + ": not true or false" + where(node)};
  return v;
}

std::size_t max_flow_depth(std::string_view text) {
  std::size_t depth = 0, deepest = 0;
  for (char ch : text) {
    if (ch == '[' || ch == '{') deepest = std::max(deepest, ++depth);
    else if ((ch == ']' || ch == '}') && depth > 0) --depth;
  }
  return deepest;
}

void apply(const YAML::Node& root, DetectorConfig& c) {
  if (root.IsNull()) return;  // an empty file: the defaults
  if (!root.IsMap()) throw Failure{Status::parse_error, "the file must be a mapping of key: value" + where(root)};
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw Failure{Status::parse_error, "a key must be a plain name" + where(kv.first)};
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    const ConfigMember* m = nullptr;
    for (const auto& candidate : kConfigMembers) {
      if (candidate.name == key) m = &candidate;
    }
    if (m == nullptr) throw Failure{Status::unknown_key, key + ": unknown key" + where(kv.first)};
    switch (m->kind) {
      case MemberKind::real: c.*m->real = number(v, key); break;
      case MemberKind::integer: c.*m->integer = static_cast<int>(integer(v, key, m->read_lo, m->read_hi)); break;
      case MemberKind::boolean: c.*m->boolean = boolean(v, key); break;
      case MemberKind::seed: c.seed = unsigned_integer(v, key); break;
      case MemberKind::wrap: {
        const std::string s = v.IsScalar() ? v.as<std::string>() : std::string();
        if (s == "automatic") c.wrap = WrapMode::automatic;
        else if (s == "wrap") c.wrap = WrapMode::wrap;
        else if (s == "no_wrap") c.wrap = WrapMode::no_wrap;
        else throw Failure{Status::invalid_config, "wrap: must be automatic, wrap or no_wrap" + where(v)};
        break;
      }
      case MemberKind::sizes: {
        if (!v.IsSequence()) throw Failure{Status::parse_error, "sizes: must be a list of [width_m, height_m]" + where(v)};
        std::vector<ManholeSize> sizes;
        std::size_t i = 0;
        for (const auto& e : v) {
          const std::string k = "sizes[" + std::to_string(i++) + "]";
          ManholeSize sz;
          if (e.IsSequence() && e.size() == 2) {
            sz.width_m = number(e[0], k + "[0]");
            sz.height_m = number(e[1], k + "[1]");
          } else if (e.IsMap()) {
            bool w = false, h = false;
            for (const auto& f : e) {
              const std::string fk = f.first.IsScalar() ? f.first.as<std::string>() : std::string("?");
              if (fk == "width_m") { sz.width_m = number(f.second, k + ".width_m"); w = true; }
              else if (fk == "height_m") { sz.height_m = number(f.second, k + ".height_m"); h = true; }
              else throw Failure{Status::unknown_key, k + "." + fk + ": unknown key (width_m, height_m)" + where(f.first)};
            }
            if (!w || !h) throw Failure{Status::parse_error, k + ": needs width_m and height_m" + where(e)};
          } else {
            throw Failure{Status::parse_error, k + ": must be [width_m, height_m]" + where(e)};
          }
          sizes.push_back(sz);
        }
        c.sizes = std::move(sizes);
        break;
      }
    }
  }
}

/// Shortest text that reads back as the same double (0.3, not 0.29999999999999999).
std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

std::string_view to_string(WrapMode mode) noexcept {
  switch (mode) {
    case WrapMode::automatic: return "automatic";
    case WrapMode::wrap: return "wrap";
    case WrapMode::no_wrap: return "no_wrap";
  }
  return "unknown";
}

Result<DetectorConfig> parse_detector_config(std::string_view yaml_text, const std::string& source,
                                             const DetectorConfig& base) {
  if (yaml_text.size() > kMaxConfigBytes) return R::failure(Status::parse_error, source + ": larger than 1 MiB");
  if (max_flow_depth(yaml_text) > 64) return R::failure(Status::parse_error, source + ": nested deeper than 64 levels");
  DetectorConfig c = base;
  try {
    const YAML::Node root = YAML::Load(std::string(yaml_text));
    apply(root, c);
  } catch (const Failure& f) {
    return R::failure(f.status, source + ": " + f.message);
  } catch (const YAML::Exception& e) {
    return R::failure(Status::parse_error, source + ": " + e.what());
  } catch (const std::exception& e) {
    return R::failure(Status::parse_error, source + ": " + e.what());
  }
  if (auto why = c.validate(); !why.empty()) return R::failure(Status::invalid_config, source + ": " + why);
  return R::success(std::move(c));
}

Result<DetectorConfig> load_detector_config(const std::string& path, const DetectorConfig& base) {
  auto text = sensor::read_file(path, kMaxConfigBytes);
  if (text.status == sensor::FileStatus::too_large) return R::failure(Status::parse_error, path + ": larger than 1 MiB");
  if (!text) return R::failure(Status::io_error, text.message);
  return parse_detector_config(text.value(), path, base);
}

std::string to_yaml(const DetectorConfig& c) {
  std::ostringstream os;
  os.imbue(std::locale::classic());  // integers (the uint64 seed) as plain digits whatever the global locale
  for (const auto& m : kConfigMembers) {  // the one table of members, in its order
    os << m.name << ":";
    switch (m.kind) {
      case MemberKind::real: os << " " << shortest(c.*m.real); break;
      case MemberKind::integer: os << " " << c.*m.integer; break;
      case MemberKind::boolean: os << " " << (c.*m.boolean ? "true" : "false"); break;
      case MemberKind::seed: os << " " << c.seed; break;
      case MemberKind::wrap: os << " " << to_string(c.wrap); break;
      case MemberKind::sizes:
        for (const auto& sz : c.sizes) os << "\n  - [" << shortest(sz.width_m) << ", " << shortest(sz.height_m) << "]";
        break;
    }
    os << "\n";
  }
  return os.str();
}

}  // namespace manhole::detection
