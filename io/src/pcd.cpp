// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/io/lzf.hpp>
#include <manhole/io/pcd.hpp>

#include <manhole/geometry/pose.hpp>

#include "detail.hpp"
#include "frame_support.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

namespace manhole::io {
namespace {

using detail::quote;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr std::uint64_t kMaxDimension = static_cast<std::uint64_t>(std::numeric_limits<int>::max());

enum class Known { x, y, z, range, intensity, ring, other };

Known known_field(std::string_view name) {
  if (name == "x") return Known::x;
  if (name == "y") return Known::y;
  if (name == "z") return Known::z;
  if (name == "range") return Known::range;
  if (name == "intensity") return Known::intensity;
  if (name == "ring") return Known::ring;
  return Known::other;
}

struct Field {
  std::string_view name;
  unsigned size = 0;         // bytes per value
  char type = 0;             // 'F', 'I' or 'U'
  std::uint64_t count = 1;   // values per point
  std::uint64_t offset = 0;  // byte offset in a point record (binary) / of its block / points (compressed)
  std::uint64_t token = 0;   // index of its first value on a data line (ascii)
};

enum class Encoding { ascii, binary, binary_compressed };

struct Header {
  std::vector<Field> fields;
  std::array<int, 6> known{-1, -1, -1, -1, -1, -1};  // index into fields, by Known (not other)
  std::uint64_t width = 0;
  std::uint64_t height = 0;
  std::uint64_t points = 0;
  std::uint64_t point_bytes = 0;   // sum(SIZE * COUNT)
  std::uint64_t point_values = 0;  // sum(COUNT)
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::int64_t timestamp_ns = 0;
  Encoding encoding = Encoding::ascii;
  std::size_t data_offset = 0;
  [[nodiscard]] const Field* get(Known k) const {
    const int i = known[static_cast<std::size_t>(k)];
    return i < 0 ? nullptr : &fields[static_cast<std::size_t>(i)];
  }
};

std::string at_line(std::size_t line) { return "pcd: line " + std::to_string(line) + ": "; }

/// A non-negative decimal integer header value, with messages that say what is wrong with it.
Result<std::uint64_t> parse_count(std::string_view token, std::string_view what, std::size_t line) {
  if (const auto v = detail::parse_number<std::uint64_t>(token)) return succeed(*v);
  const std::string prefix = at_line(line) + std::string(what) + " " + quote(token);
  if (!token.empty() && token.front() == '-') {
    return fail<std::uint64_t>(Status::invalid_field, prefix + " is negative");
  }
  bool digits = !token.empty();
  for (const char c : token) digits = digits && c >= '0' && c <= '9';
  if (digits) return fail<std::uint64_t>(Status::too_large, prefix + " does not fit in 64 bits");
  return fail<std::uint64_t>(Status::invalid_field, prefix + " is not a non-negative integer");
}

/// One value of a field, as stored.
struct Value {
  enum class Kind { f32, f64, i64, u64 } kind = Kind::f32;
  float f = 0.0f;
  double d = 0.0;
  std::int64_t i = 0;
  std::uint64_t u = 0;

  [[nodiscard]] float as_float() const {
    switch (kind) {
      case Kind::f32: return f;
      case Kind::f64: return detail::to_float(d);
      case Kind::i64: return static_cast<float>(i);
      case Kind::u64: return static_cast<float>(u);
    }
    return kNaN;
  }
  [[nodiscard]] double as_double() const {
    switch (kind) {
      case Kind::f32: return static_cast<double>(f);
      case Kind::f64: return d;
      case Kind::i64: return static_cast<double>(i);
      case Kind::u64: return static_cast<double>(u);
    }
    return std::numeric_limits<double>::quiet_NaN();
  }
  [[nodiscard]] bool is_integer_type() const { return kind == Kind::i64 || kind == Kind::u64; }
};

Value load_binary(const unsigned char* p, const Field& f) {
  const std::uint64_t raw = detail::load_le(p, f.size);
  Value v;
  if (f.type == 'F') {
    if (f.size == 4) {
      v.kind = Value::Kind::f32;
      v.f = std::bit_cast<float>(static_cast<std::uint32_t>(raw));
    } else {
      v.kind = Value::Kind::f64;
      v.d = std::bit_cast<double>(raw);
    }
  } else if (f.type == 'U') {
    v.kind = Value::Kind::u64;
    v.u = raw;
  } else {
    v.kind = Value::Kind::i64;
    std::uint64_t s = raw;
    if (f.size < 8 && (raw >> (8 * f.size - 1)) != 0) s |= ~((std::uint64_t{1} << (8 * f.size)) - 1);  // sign extend
    v.i = std::bit_cast<std::int64_t>(s);
  }
  return v;
}

std::optional<Value> parse_ascii(std::string_view token, const Field& f) {
  Value v;
  if (f.type == 'F') {
    if (f.size == 4) {
      const auto x = detail::parse_number<float>(token);
      if (!x) return std::nullopt;
      v.kind = Value::Kind::f32;
      v.f = *x;
    } else {
      const auto x = detail::parse_number<double>(token);
      if (!x) return std::nullopt;
      v.kind = Value::Kind::f64;
      v.d = *x;
    }
    return v;
  }
  const unsigned bits = 8 * f.size;
  if (f.type == 'U') {
    const auto x = detail::parse_number<std::uint64_t>(token);
    if (!x || (bits < 64 && *x >> bits != 0)) return std::nullopt;
    v.kind = Value::Kind::u64;
    v.u = *x;
    return v;
  }
  const auto x = detail::parse_number<std::int64_t>(token);
  if (!x) return std::nullopt;
  if (bits < 64) {
    const std::int64_t hi = (std::int64_t{1} << (bits - 1)) - 1;
    if (*x > hi || *x < -hi - 1) return std::nullopt;
  }
  v.kind = Value::Kind::i64;
  v.i = *x;
  return v;
}

std::string type_name(const Field& f) { return std::string(1, f.type) + std::to_string(f.size); }

// ---- header ----

Result<Header> parse_header(std::string_view bytes) {
  if (bytes.empty()) return fail<Header>(Status::parse_error, "pcd: empty input");
  Header h;
  detail::LineReader lines(bytes);
  std::vector<std::string_view> names, sizes, types, counts;
  bool seen_fields = false, seen_size = false, seen_type = false, seen_count = false, seen_width = false,
       seen_height = false, seen_points = false, seen_viewpoint = false, seen_version = false, seen_data = false;
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};
  std::optional<std::array<double, 12>> pose_comment;

  while (auto line = lines.next()) {
    const std::size_t ln = lines.line_number();
    detail::Tokens tokens(*line);
    const auto keyword = tokens.next();
    if (!keyword) continue;
    if (keyword->front() == '#') {
      // Our own comments; every other comment is ignored.
      if (*keyword != "#" || tokens.next() != std::optional<std::string_view>("manhole")) continue;
      const auto what = tokens.next();
      std::vector<std::string_view> args;
      while (auto t = tokens.next()) args.push_back(*t);
      if (what == std::optional<std::string_view>("timestamp_ns")) {
        const auto ts = args.size() == 1 ? detail::parse_number<std::int64_t>(args[0]) : std::nullopt;
        if (!ts) return fail<Header>(Status::parse_error, at_line(ln) + "# manhole timestamp_ns needs one integer [ns]");
        h.timestamp_ns = *ts;
      } else if (what == std::optional<std::string_view>("pose")) {
        std::array<double, 12> m{};
        bool good = args.size() == 12;
        for (std::size_t k = 0; good && k < 12; ++k) {
          const auto v = detail::parse_number<double>(args[k]);
          good = v.has_value() && std::isfinite(*v);
          if (good) m[k] = *v;
        }
        if (!good) {
          return fail<Header>(Status::parse_error, at_line(ln) + "# manhole pose needs 12 finite numbers (3 x 4 row-major)");
        }
        pose_comment = m;
      }
      continue;
    }
    const auto once = [&](bool& seen) {
      if (seen) return false;
      seen = true;
      return true;
    };
    const std::string kw(*keyword);
    const auto duplicate = [&]() { return fail<Header>(Status::invalid_field, at_line(ln) + "second " + kw + " line"); };
    if (kw == "VERSION") {
      if (!once(seen_version)) return duplicate();
      const auto v = tokens.next();
      // v0.5 and v0.6 headers are v0.7's less VIEWPOINT (and COUNT in v0.5), both optional here too.
      const bool known = v && (*v == "0.7" || *v == ".7" || *v == "0.6" || *v == ".6" || *v == "0.5" || *v == ".5");
      if (!known || tokens.next()) {
        return fail<Header>(Status::unsupported,
                            at_line(ln) + "VERSION " + quote(v.value_or("")) + ": PCD v0.5, v0.6 and v0.7 are read");
      }
    } else if (kw == "FIELDS" || kw == "SIZE" || kw == "TYPE" || kw == "COUNT") {
      bool& seen = kw == "FIELDS" ? seen_fields : kw == "SIZE" ? seen_size : kw == "TYPE" ? seen_type : seen_count;
      auto& list = kw == "FIELDS" ? names : kw == "SIZE" ? sizes : kw == "TYPE" ? types : counts;
      if (!once(seen)) return duplicate();
      while (auto t = tokens.next()) list.push_back(*t);
      if (list.empty()) return fail<Header>(Status::invalid_field, at_line(ln) + kw + " line has no entries");
    } else if (kw == "WIDTH" || kw == "HEIGHT" || kw == "POINTS") {
      bool& seen = kw == "WIDTH" ? seen_width : kw == "HEIGHT" ? seen_height : seen_points;
      std::uint64_t& value = kw == "WIDTH" ? h.width : kw == "HEIGHT" ? h.height : h.points;
      if (!once(seen)) return duplicate();
      const auto t = tokens.next();
      if (!t || tokens.next()) return fail<Header>(Status::invalid_field, at_line(ln) + kw + " needs exactly one value");
      auto v = parse_count(*t, kw, ln);
      if (!v) return detail::forward_failure<Header>(v);
      value = v.value();
    } else if (kw == "VIEWPOINT") {
      if (!once(seen_viewpoint)) return duplicate();
      std::size_t k = 0;
      while (auto t = tokens.next()) {
        if (k == 7) {
          k = 8;  // one too many
          break;
        }
        const auto v = detail::parse_number<double>(*t);
        if (!v) return fail<Header>(Status::parse_error, at_line(ln) + "VIEWPOINT value " + quote(*t) + " is not a number");
        if (!std::isfinite(*v)) {
          return fail<Header>(Status::invalid_value, at_line(ln) + "VIEWPOINT value " + std::to_string(k + 1) +
                                                          " is " + quote(*t) + ": the pose must be finite");
        }
        viewpoint[k++] = *v;
      }
      if (k != 7) {
        return fail<Header>(Status::size_mismatch, at_line(ln) + "VIEWPOINT needs 7 values (tx ty tz qw qx qy qz)");
      }
    } else if (kw == "DATA") {
      const auto t = tokens.next();
      const std::string_view d = t.value_or("");
      if (d == "ascii") {
        h.encoding = Encoding::ascii;
      } else if (d == "binary") {
        h.encoding = Encoding::binary;
      } else if (d == "binary_compressed") {
        h.encoding = Encoding::binary_compressed;
      } else {
        return fail<Header>(Status::unsupported,
                            at_line(ln) + "DATA " + quote(d) + ": expected ascii, binary or binary_compressed");
      }
      seen_data = true;
      h.data_offset = lines.pos();
      break;
    } else {
      return fail<Header>(Status::parse_error, at_line(ln) + "unknown header keyword " + quote(*keyword) +
                                                    (ln == 1 ? " (is this a PCD file?)" : ""));
    }
  }
  if (!seen_data) return fail<Header>(Status::missing_field, "pcd: no DATA line (the header must end with DATA ...)");
  for (const auto& [seen, name] : {std::pair{seen_fields, "FIELDS"}, std::pair{seen_size, "SIZE"},
                                   std::pair{seen_type, "TYPE"}, std::pair{seen_width, "WIDTH"},
                                   std::pair{seen_height, "HEIGHT"}}) {
    if (!seen) return fail<Header>(Status::missing_field, std::string("pcd: no ") + name + " line");
  }
  const auto entries = [&](const std::vector<std::string_view>& list, const char* name) -> std::optional<Result<Header>> {
    if (list.size() == names.size()) return std::nullopt;
    return fail<Header>(Status::size_mismatch, "pcd: " + std::string(name) + " has " + std::to_string(list.size()) +
                                                   " entries for " + std::to_string(names.size()) + " FIELDS");
  };
  if (auto e = entries(sizes, "SIZE")) return *e;
  if (auto e = entries(types, "TYPE")) return *e;
  if (seen_count) {
    if (auto e = entries(counts, "COUNT")) return *e;
  }

  h.fields.resize(names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    Field& f = h.fields[k];
    f.name = names[k];
    const std::string where = "pcd: field " + quote(f.name) + ": ";
    const auto size = detail::parse_number<unsigned>(sizes[k]);
    if (!size || (*size != 1 && *size != 2 && *size != 4 && *size != 8)) {
      return fail<Header>(Status::invalid_field, where + "SIZE " + quote(sizes[k]) + " (must be 1, 2, 4 or 8)");
    }
    f.size = *size;
    if (types[k].size() != 1 || (types[k][0] != 'F' && types[k][0] != 'I' && types[k][0] != 'U')) {
      return fail<Header>(Status::invalid_field, where + "TYPE " + quote(types[k]) + " (must be F, I or U)");
    }
    f.type = types[k][0];
    if (f.type == 'F' && f.size != 4 && f.size != 8) {
      return fail<Header>(Status::invalid_field, where + "TYPE F needs SIZE 4 or 8, not " + std::to_string(f.size));
    }
    if (seen_count) {
      auto c = parse_count(counts[k], "COUNT", 0);
      if (!c) return fail<Header>(c.status, where + "COUNT " + quote(counts[k]) + " is not a non-negative integer");
      if (c.value() == 0) return fail<Header>(Status::invalid_field, where + "COUNT 0");
      f.count = c.value();
    }
    const Known kind = known_field(f.name);
    if (kind != Known::other) {
      int& slot = h.known[static_cast<std::size_t>(kind)];
      if (slot >= 0) return fail<Header>(Status::invalid_field, where + "appears twice in FIELDS");
      if (f.count != 1) {
        return fail<Header>(Status::invalid_field,
                            where + "COUNT " + std::to_string(f.count) + ", but x y z range intensity ring need COUNT 1");
      }
      slot = static_cast<int>(k);
    }
    const auto bytes_of_field = detail::mul(f.size, f.count);
    const auto offset = bytes_of_field ? detail::add(h.point_bytes, *bytes_of_field) : std::nullopt;
    const auto values = detail::add(h.point_values, f.count);
    if (!offset || !values) return fail<Header>(Status::too_large, where + "the point record size overflows");
    f.offset = h.point_bytes;
    f.token = h.point_values;
    h.point_bytes = *offset;
    h.point_values = *values;
  }
  for (const auto& [kind, name] : {std::pair{Known::x, "x"}, std::pair{Known::y, "y"}, std::pair{Known::z, "z"}}) {
    if (h.get(kind) == nullptr) {
      std::string list;
      for (const auto n : names) list += " " + std::string(n);
      return fail<Header>(Status::missing_field, std::string("pcd: no field ") + name + " (FIELDS" + list + ")");
    }
  }

  const std::string dims = "WIDTH " + std::to_string(h.width) + " x HEIGHT " + std::to_string(h.height);
  if (h.width > kMaxDimension || h.height > kMaxDimension) {
    return fail<Header>(Status::too_large, "pcd: " + dims + ": each must be at most " + std::to_string(kMaxDimension));
  }
  const std::uint64_t n = h.width * h.height;  // < 2^62
  if (seen_points && h.points != n) {
    return fail<Header>(Status::size_mismatch,
                        "pcd: POINTS " + std::to_string(h.points) + " but " + dims + " = " + std::to_string(n));
  }
  h.points = n;
  if (n == 0) return fail<Header>(Status::empty, "pcd: " + dims + ": the cloud has no points");
  if (n > max_points) {
    return fail<Header>(Status::too_large, "pcd: " + dims + " = " + std::to_string(n) + " points, more than the limit " +
                                               std::to_string(max_points));
  }

  // The pose: VIEWPOINT, or our exact matrix when VIEWPOINT is what we write for it.
  auto vp_pose = detail::pose_from_viewpoint(viewpoint);
  if (!vp_pose) return fail<Header>(vp_pose.status, "pcd: VIEWPOINT: " + vp_pose.message);
  h.pose = vp_pose.value();
  if (pose_comment) {
    if (const auto exact = detail::pose_from_matrix_comment(*pose_comment, viewpoint)) h.pose = *exact;
  }
  return succeed(std::move(h));
}

// ---- data ----

struct Columns {
  std::vector<Eigen::Vector3f> xyz;
  std::vector<float> range;
  std::vector<float> intensity;
  std::vector<std::uint16_t> ring;
};

/// Stores the known fields of point i; ring must be an integer 0..65535.
class Sink {
 public:
  Sink(const Header& h, Columns& c) : h_(h), c_(c) {
    const auto n = static_cast<std::size_t>(h.points);
    c.xyz.resize(n);
    if (h.get(Known::range) != nullptr) c.range.resize(n);
    if (h.get(Known::intensity) != nullptr) c.intensity.resize(n);
    if (h.get(Known::ring) != nullptr) c.ring.resize(n);
  }
  /// Empty on success, else the message.
  std::string put(std::size_t i, Known k, const Value& v) {
    switch (k) {
      case Known::x: c_.xyz[i].x() = v.as_float(); break;
      case Known::y: c_.xyz[i].y() = v.as_float(); break;
      case Known::z: c_.xyz[i].z() = v.as_float(); break;
      case Known::range:
        // Integer ranges are millimetres (the Ouster driver's uint32 range).
        c_.range[i] = v.is_integer_type() ? detail::to_float(v.as_double() / 1000.0) : v.as_float();
        break;
      case Known::intensity: c_.intensity[i] = v.as_float(); break;
      case Known::ring: {
        const double r = v.as_double();
        if (!(r >= 0.0 && r <= 65535.0 && std::floor(r) == r)) {
          return "point " + std::to_string(i) + ": ring " + std::to_string(r) + " is not a beam index 0..65535";
        }
        c_.ring[i] = static_cast<std::uint16_t>(r);
        break;
      }
      case Known::other: break;
    }
    return {};
  }
  [[nodiscard]] const Header& header() const { return h_; }

 private:
  const Header& h_;
  Columns& c_;
};

constexpr std::array<Known, 6> kKnown{Known::x, Known::y, Known::z, Known::range, Known::intensity, Known::ring};

bool all_zero(std::string_view bytes) {
  return std::all_of(bytes.begin(), bytes.end(), [](char b) { return b == 0; });
}

Result<Columns> read_binary(const Header& h, std::string_view data) {
  const auto need = detail::mul(h.points, h.point_bytes);
  if (!need || data.size() < *need) {
    return fail<Columns>(Status::truncated, "pcd: DATA binary: " + std::to_string(h.points) + " points of " +
                                                std::to_string(h.point_bytes) + " bytes need " +
                                                (need ? std::to_string(*need) : std::string("more than 2^64")) +
                                                " bytes, the file has " + std::to_string(data.size()));
  }
  // PCL's writers leave zero bytes after the data (its files are written through a memory map of a
  // rounded-up size): those are read as PCL reads them. Anything else after the data means the header
  // does not describe the file.
  if (data.size() > *need && !all_zero(data.substr(*need))) {
    return fail<Columns>(Status::size_mismatch, "pcd: DATA binary: " + std::to_string(data.size() - *need) +
                                                    " bytes after the last of " + std::to_string(h.points) +
                                                    " points, not all zero");
  }
  Columns c;
  Sink sink(h, c);
  const auto* base = detail::bytes_of(data);
  const auto stride = static_cast<std::size_t>(h.point_bytes);
  for (std::size_t i = 0; i < h.points; ++i) {
    const unsigned char* record = base + i * stride;
    for (const Known k : kKnown) {
      const Field* f = h.get(k);
      if (f == nullptr) continue;
      if (auto why = sink.put(i, k, load_binary(record + f->offset, *f)); !why.empty()) {
        return fail<Columns>(Status::invalid_value, "pcd: " + why);
      }
    }
  }
  return succeed(std::move(c));
}

Result<Columns> read_compressed(const Header& h, std::string_view data) {
  if (data.size() < 8) {
    return fail<Columns>(Status::truncated, "pcd: DATA binary_compressed: " + std::to_string(data.size()) +
                                                " bytes, fewer than the 8-byte block header");
  }
  const auto compressed = static_cast<std::size_t>(detail::load_le(detail::bytes_of(data), 4));
  const auto uncompressed = detail::load_le(detail::bytes_of(data, 4), 4);
  const std::size_t available = data.size() - 8;
  if (compressed > available) {
    return fail<Columns>(Status::truncated, "pcd: DATA binary_compressed: the block declares " +
                                                std::to_string(compressed) + " compressed bytes, " +
                                                std::to_string(available) + " follow");
  }
  if (compressed < available && !all_zero(data.substr(8 + compressed))) {  // PCL's zero padding is read (see read_binary)
    return fail<Columns>(Status::size_mismatch, "pcd: DATA binary_compressed: " +
                                                    std::to_string(available - compressed) +
                                                    " bytes after the compressed block, not all zero");
  }
  const auto expected = detail::mul(h.points, h.point_bytes);
  if (!expected || uncompressed != *expected) {
    return fail<Columns>(Status::size_mismatch,
                         "pcd: DATA binary_compressed: the block declares " + std::to_string(uncompressed) +
                             " uncompressed bytes, but " + std::to_string(h.points) + " points of " +
                             std::to_string(h.point_bytes) + " bytes are " +
                             (expected ? std::to_string(*expected) : std::string("more than 2^64")));
  }
  auto raw = lzf_decompress(data.substr(8, compressed), static_cast<std::size_t>(uncompressed));
  if (!raw) return detail::forward_failure<Columns>(raw, "pcd: DATA binary_compressed: ");
  Columns c;
  Sink sink(h, c);
  // Field-major, as PCL writes it: all values of field 0, then all of field 1, ...
  const auto* base = detail::bytes_of(raw.value());
  for (const Known k : kKnown) {
    const Field* f = h.get(k);
    if (f == nullptr) continue;
    const unsigned char* block = base + f->offset * h.points;
    for (std::size_t i = 0; i < h.points; ++i) {
      if (auto why = sink.put(i, k, load_binary(block + i * f->size, *f)); !why.empty()) {
        return fail<Columns>(Status::invalid_value, "pcd: " + why);
      }
    }
  }
  return succeed(std::move(c));
}

Result<Columns> read_ascii(const Header& h, std::string_view bytes) {
  const std::string_view data = bytes.substr(h.data_offset);
  // Every value takes a character and a separator: a cheap bound that stops absurd POINTS before allocating.
  const auto per_point = detail::mul(2, h.point_values);
  const auto min_bytes = per_point ? detail::mul(h.points, *per_point) : std::nullopt;
  if (!min_bytes || *min_bytes > data.size() + 1) {
    return fail<Columns>(Status::truncated, "pcd: DATA ascii: " + std::to_string(data.size()) +
                                                " bytes cannot hold " + std::to_string(h.points) + " points of " +
                                                std::to_string(h.point_values) + " values");
  }
  Columns c;
  Sink sink(h, c);
  std::array<std::pair<Known, std::uint64_t>, 6> wanted{};
  std::size_t n_wanted = 0;
  for (const Known k : kKnown) {
    if (const Field* f = h.get(k)) wanted[n_wanted++] = {k, f->token};
  }
  detail::LineReader lines(bytes, h.data_offset);
  std::vector<std::string_view> values;
  std::size_t i = 0;
  // Lines are numbered in the whole file for the messages.
  std::size_t header_lines = 0;
  for (detail::LineReader count(bytes.substr(0, h.data_offset)); count.next();) ++header_lines;
  while (auto line = lines.next()) {
    const std::size_t ln = header_lines + lines.line_number();
    detail::Tokens tokens(*line);
    values.clear();
    while (auto t = tokens.next()) {
      values.push_back(*t);
      if (values.size() > h.point_values) break;
    }
    if (values.empty()) continue;
    if (i == h.points) {
      return fail<Columns>(Status::size_mismatch, at_line(ln) + "data after the last of POINTS " +
                                                      std::to_string(h.points) + " points");
    }
    if (values.size() != h.point_values) {
      const bool more = values.size() > h.point_values;
      return fail<Columns>(Status::size_mismatch, at_line(ln) + "point " + std::to_string(i) + " has " +
                                                      (more ? "more than " + std::to_string(h.point_values)
                                                            : std::to_string(values.size())) +
                                                      " values, the fields need " + std::to_string(h.point_values));
    }
    for (std::size_t w = 0; w < n_wanted; ++w) {
      const auto [k, token] = wanted[w];
      const Field& f = *h.get(k);
      const std::string_view text = values[static_cast<std::size_t>(token)];
      const auto v = parse_ascii(text, f);
      if (!v) {
        const bool is_nan = text.find("nan") != std::string_view::npos || text.find("NaN") != std::string_view::npos;
        return fail<Columns>(f.type != 'F' && is_nan ? Status::invalid_value : Status::parse_error,
                             at_line(ln) + "point " + std::to_string(i) + ": field " + quote(f.name) + " " +
                                 quote(text) + " is not a " + type_name(f) + " value");
      }
      if (auto why = sink.put(i, k, *v); !why.empty()) return fail<Columns>(Status::invalid_value, at_line(ln) + why);
    }
    ++i;
  }
  if (i < h.points) {
    return fail<Columns>(Status::truncated, "pcd: DATA ascii: " + std::to_string(i) + " points, the header declares " +
                                                std::to_string(h.points));
  }
  return succeed(std::move(c));
}

bool is_return(float r) { return std::isfinite(r) && r > 0.0f; }
bool all_nan(const Eigen::Vector3f& p) { return std::isnan(p.x()) && std::isnan(p.y()) && std::isnan(p.z()); }

Result<PcdCloud> make_cloud(const Header& h, Columns c) {
  PcdCloud cloud;
  cloud.has_range = h.get(Known::range) != nullptr;
  const int rows = static_cast<int>(h.height);
  const int cols = static_cast<int>(h.width);
  if (c.range.empty()) {
    auto f = sensor::frame_from_organized_points(rows, cols, std::move(c.xyz), h.pose, h.timestamp_ns);
    if (!f) return fail<PcdCloud>(Status::invalid_value, "pcd: " + f.message);
    cloud.frame = std::move(f).value();
  } else {
    sensor::Frame& f = cloud.frame;
    f.rows = rows;
    f.cols = cols;
    f.pose = h.pose;
    f.timestamp_ns = h.timestamp_ns;
    f.valid.assign(c.xyz.size(), 0);
    for (std::size_t i = 0; i < c.xyz.size(); ++i) {
      Eigen::Vector3f& p = c.xyz[i];
      float& r = c.range[i];
      if (p.allFinite() && is_return(r)) {
        f.valid[i] = 1;
        continue;
      }
      // No return: keep what already says so (bit for bit), normalise the rest.
      if (!all_nan(p)) p = Eigen::Vector3f::Constant(kNaN);
      if (r != 0.0f && !std::isnan(r)) r = kNaN;
    }
    f.xyz = std::move(c.xyz);
    f.range_m = std::move(c.range);
  }
  cloud.intensity = std::move(c.intensity);
  cloud.ring = std::move(c.ring);
  return succeed(std::move(cloud));
}

// ---- writing ----

Result<std::string> encode(const sensor::Frame& frame, const PcdWriteOptions& options, std::span<const float> intensity,
                           std::span<const std::uint16_t> ring) {
  if (auto why = detail::check_frame_arrays(frame); !why.empty()) {
    return fail<std::string>(Status::invalid_argument, "pcd: " + why);
  }
  if (auto why = detail::check_pose(frame.pose); !why.empty()) return fail<std::string>(Status::invalid_argument, "pcd: " + why);
  if (options.encoding != PcdEncoding::ascii && options.encoding != PcdEncoding::binary &&
      options.encoding != PcdEncoding::binary_compressed) {
    return fail<std::string>(Status::invalid_argument,
                             "pcd: unknown encoding " + std::to_string(static_cast<int>(options.encoding)));
  }
  const std::size_t n = frame.size();
  if (!intensity.empty() && intensity.size() != n) {
    return fail<std::string>(Status::invalid_argument, "pcd: " + std::to_string(intensity.size()) +
                                                           " intensities for " + std::to_string(n) + " pixels");
  }
  if (!ring.empty() && ring.size() != n) {
    return fail<std::string>(Status::invalid_argument,
                             "pcd: " + std::to_string(ring.size()) + " ring entries for " + std::to_string(n) + " pixels");
  }
  std::vector<std::size_t> order;
  if (options.valid_only) {
    for (std::size_t i = 0; i < n; ++i) {
      if (frame.valid[i] != 0) order.push_back(i);
    }
    if (order.empty()) return fail<std::string>(Status::empty, "pcd: valid_only, but no pixel of the frame is valid");
  }
  const std::size_t count = options.valid_only ? order.size() : n;
  const auto index = [&](std::size_t k) { return options.valid_only ? order[k] : k; };
  const std::size_t width = options.valid_only ? count : static_cast<std::size_t>(frame.cols);
  const std::size_t height = options.valid_only ? 1 : static_cast<std::size_t>(frame.rows);

  struct Out {
    const char* name;
    unsigned size;
    char type;
  };
  std::vector<Out> fields{{"x", 4, 'F'}, {"y", 4, 'F'}, {"z", 4, 'F'}};
  if (options.write_range) fields.push_back({"range", 4, 'F'});
  if (!intensity.empty()) fields.push_back({"intensity", 4, 'F'});
  if (!ring.empty()) fields.push_back({"ring", 2, 'U'});

  std::string out = "# .PCD v0.7 - Point Cloud Data file format\n";
  out += "# manhole timestamp_ns " + std::to_string(frame.timestamp_ns) + "\n";
  out += "# manhole pose " + detail::pose_matrix_text(frame.pose) + "\n";
  out += "VERSION 0.7\nFIELDS";
  for (const auto& f : fields) out += std::string(" ") + f.name;
  out += "\nSIZE";
  for (const auto& f : fields) out += " " + std::to_string(f.size);
  out += "\nTYPE";
  for (const auto& f : fields) out += std::string(" ") + f.type;
  out += "\nCOUNT";
  for (std::size_t k = 0; k < fields.size(); ++k) out += " 1";
  out += "\nWIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height);
  out += "\nVIEWPOINT " + detail::viewpoint_text(frame.pose);
  out += "\nPOINTS " + std::to_string(count) + "\nDATA ";
  const auto values_of = [&](std::size_t i, auto&& emit_float, auto&& emit_u16) {
    const Eigen::Vector3f& p = frame.xyz[i];
    emit_float(p.x());
    emit_float(p.y());
    emit_float(p.z());
    if (options.write_range) emit_float(frame.range_m[i]);
    if (!intensity.empty()) emit_float(intensity[i]);
    if (!ring.empty()) emit_u16(ring[i]);
  };
  switch (options.encoding) {
    case PcdEncoding::ascii: {
      out += "ascii\n";
      for (std::size_t k = 0; k < count; ++k) {
        bool first = true;
        const auto sep = [&]() {
          if (!first) out += ' ';
          first = false;
        };
        values_of(
            index(k), [&](float v) { sep(); detail::append_number(out, v); },
            [&](std::uint16_t v) { sep(); out += std::to_string(v); });
        out += '\n';
      }
      break;
    }
    case PcdEncoding::binary: {
      out += "binary\n";
      out.reserve(out.size() + count * (fields.size() * 4));
      for (std::size_t k = 0; k < count; ++k) {
        values_of(
            index(k), [&](float v) { detail::append_f32(out, v); }, [&](std::uint16_t v) { detail::append_le(out, v, 2); });
      }
      break;
    }
    case PcdEncoding::binary_compressed: {
      out += "binary_compressed\n";
      std::string raw;
      // Field-major: one block per field.
      std::size_t field = 0;
      const auto add_field = [&](auto&& value_at) {
        for (std::size_t k = 0; k < count; ++k) value_at(index(k));
        ++field;
      };
      add_field([&](std::size_t i) { detail::append_f32(raw, frame.xyz[i].x()); });
      add_field([&](std::size_t i) { detail::append_f32(raw, frame.xyz[i].y()); });
      add_field([&](std::size_t i) { detail::append_f32(raw, frame.xyz[i].z()); });
      if (options.write_range) add_field([&](std::size_t i) { detail::append_f32(raw, frame.range_m[i]); });
      if (!intensity.empty()) add_field([&](std::size_t i) { detail::append_f32(raw, intensity[i]); });
      if (!ring.empty()) add_field([&](std::size_t i) { detail::append_le(raw, ring[i], 2); });
      (void)field;
      if (raw.size() > std::numeric_limits<std::uint32_t>::max()) {
        return fail<std::string>(Status::invalid_argument, "pcd: " + std::to_string(raw.size()) +
                                                               " bytes of points: too many for one binary_compressed block");
      }
      const std::string packed = lzf_compress(raw);
      if (packed.size() > std::numeric_limits<std::uint32_t>::max()) {
        return fail<std::string>(Status::invalid_argument, "pcd: compressed block larger than 4 GiB");
      }
      detail::append_le(out, packed.size(), 4);
      detail::append_le(out, raw.size(), 4);
      out += packed;
      break;
    }
  }
  return succeed(std::move(out));
}

}  // namespace

Result<PcdCloud> parse_pcd(std::string_view bytes) {
  return detail::guarded<PcdCloud>("pcd", [&]() -> Result<PcdCloud> {
    auto h = parse_header(bytes);
    if (!h) return detail::forward_failure<PcdCloud>(h);
    const Header& header = h.value();
    auto c = [&]() -> Result<Columns> {
      switch (header.encoding) {
        case Encoding::ascii: return read_ascii(header, bytes);
        case Encoding::binary: return read_binary(header, bytes.substr(header.data_offset));
        case Encoding::binary_compressed: return read_compressed(header, bytes.substr(header.data_offset));
      }
      return fail<Columns>(Status::parse_error, "pcd: unknown DATA encoding");
    }();
    if (!c) return detail::forward_failure<PcdCloud>(c);
    return make_cloud(header, std::move(c).value());
  });
}

Result<PcdCloud> load_pcd(const std::string& path) {
  auto bytes = sensor::read_file(path);
  if (!bytes) return detail::file_failure<PcdCloud>(bytes);
  auto r = parse_pcd(bytes.value());
  if (!r) r.message = path + ": " + r.message;
  return r;
}

Result<std::string> encode_pcd(const sensor::Frame& frame, const PcdWriteOptions& options, std::span<const float> intensity,
                               std::span<const std::uint16_t> ring) {
  return detail::guarded<std::string>("pcd", [&]() { return encode(frame, options, intensity, ring); });
}

Result<std::string> encode_pcd(const PcdCloud& cloud, const PcdWriteOptions& options) {
  return encode_pcd(cloud.frame, options, cloud.intensity, cloud.ring);
}

Result<std::size_t> save_pcd(const std::string& path, const sensor::Frame& frame, const PcdWriteOptions& options) {
  auto bytes = encode_pcd(frame, options);
  if (!bytes) return detail::forward_failure<std::size_t>(bytes, path + ": ");
  return detail::write_file(path, bytes.value());
}

Result<std::size_t> save_pcd(const std::string& path, const PcdCloud& cloud, const PcdWriteOptions& options) {
  auto bytes = encode_pcd(cloud, options);
  if (!bytes) return detail::forward_failure<std::size_t>(bytes, path + ": ");
  return detail::write_file(path, bytes.value());
}

}  // namespace manhole::io
