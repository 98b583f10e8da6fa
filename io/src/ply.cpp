// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/io/ply.hpp>

#include "detail.hpp"
#include "frame_support.hpp"

#include <array>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

namespace manhole::io {
namespace {

using detail::quote;

enum class Type { i8, u8, i16, u16, i32, u32, f32, f64 };

std::optional<Type> type_of(std::string_view name) {
  static constexpr std::array<std::pair<std::string_view, Type>, 16> kNames{{
      {"char", Type::i8},     {"int8", Type::i8},     {"uchar", Type::u8},    {"uint8", Type::u8},
      {"short", Type::i16},   {"int16", Type::i16},   {"ushort", Type::u16},  {"uint16", Type::u16},
      {"int", Type::i32},     {"int32", Type::i32},   {"uint", Type::u32},    {"uint32", Type::u32},
      {"float", Type::f32},   {"float32", Type::f32}, {"double", Type::f64},  {"float64", Type::f64},
  }};
  for (const auto& [n, t] : kNames) {
    if (n == name) return t;
  }
  return std::nullopt;
}

unsigned size_of(Type t) {
  switch (t) {
    case Type::i8:
    case Type::u8: return 1;
    case Type::i16:
    case Type::u16: return 2;
    case Type::i32:
    case Type::u32:
    case Type::f32: return 4;
    case Type::f64: return 8;
  }
  return 1;
}
bool is_float(Type t) { return t == Type::f32 || t == Type::f64; }
bool is_signed(Type t) { return t == Type::i8 || t == Type::i16 || t == Type::i32; }

struct Property {
  std::string_view name;
  Type type = Type::f32;        // of the value, or of the list items
  bool is_list = false;
  Type count_type = Type::u8;   // of a list's length
};

struct Element {
  std::string_view name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  bool binary = false;
  std::vector<Element> elements;
  std::size_t data_offset = 0;
};

std::string at_line(std::size_t line) { return "ply: line " + std::to_string(line) + ": "; }

Result<Header> parse_header(std::string_view bytes) {
  detail::LineReader lines(bytes);
  const auto first = lines.next();
  detail::Tokens magic(first.value_or(""));
  if (magic.next() != std::optional<std::string_view>("ply") || magic.next()) {
    return fail<Header>(Status::parse_error, "ply: the file does not start with \"ply\"");
  }
  Header h;
  bool seen_format = false;
  bool seen_end = false;
  while (auto line = lines.next()) {
    const std::size_t ln = lines.line_number();
    detail::Tokens tokens(*line);
    const auto keyword = tokens.next();
    if (!keyword) continue;
    if (*keyword == "comment" || *keyword == "obj_info") continue;
    if (*keyword == "format") {
      if (seen_format) return fail<Header>(Status::invalid_field, at_line(ln) + "second format line");
      seen_format = true;
      const auto f = tokens.next();
      const auto v = tokens.next();
      if (!v || *v != "1.0" || tokens.next()) {
        return fail<Header>(Status::unsupported, at_line(ln) + "format version " + quote(v.value_or("")) +
                                                      ": only 1.0 is read");
      }
      if (*f == "ascii") {
        h.binary = false;
      } else if (*f == "binary_little_endian") {
        h.binary = true;
      } else if (*f == "binary_big_endian") {
        return fail<Header>(Status::unsupported, at_line(ln) + "binary_big_endian is not read (ascii and "
                                                                "binary_little_endian are)");
      } else {
        return fail<Header>(Status::parse_error, at_line(ln) + "unknown format " + quote(*f));
      }
    } else if (*keyword == "element") {
      const auto name = tokens.next();
      const auto count = tokens.next();
      if (!name || !count || tokens.next()) {
        return fail<Header>(Status::parse_error, at_line(ln) + "element needs a name and a count");
      }
      for (const Element& e : h.elements) {
        if (e.name == *name) return fail<Header>(Status::invalid_field, at_line(ln) + "second element " + quote(*name));
      }
      const auto n = detail::parse_number<std::uint64_t>(*count);
      if (!n) {
        const bool negative = count->front() == '-';
        return fail<Header>(negative ? Status::invalid_field : Status::parse_error,
                            at_line(ln) + "element " + quote(*name) + " count " + quote(*count) +
                                (negative ? " is negative" : " is not a non-negative integer"));
      }
      h.elements.push_back(Element{*name, *n, {}});
    } else if (*keyword == "property") {
      if (h.elements.empty()) return fail<Header>(Status::parse_error, at_line(ln) + "property before any element");
      Property p;
      const auto t = tokens.next();
      if (!t) return fail<Header>(Status::parse_error, at_line(ln) + "property needs a type and a name");
      if (*t == "list") {
        p.is_list = true;
        const auto ct = tokens.next();
        const auto it = tokens.next();
        const auto count_type = ct ? type_of(*ct) : std::nullopt;
        const auto item_type = it ? type_of(*it) : std::nullopt;
        if (!count_type || !item_type) {
          return fail<Header>(Status::invalid_field, at_line(ln) + "property list needs two known types (e.g. "
                                                                    "\"list uchar int\")");
        }
        if (is_float(*count_type)) {
          return fail<Header>(Status::invalid_field, at_line(ln) + "a list length cannot be " + quote(*ct));
        }
        p.count_type = *count_type;
        p.type = *item_type;
      } else {
        const auto type = type_of(*t);
        if (!type) return fail<Header>(Status::invalid_field, at_line(ln) + "unknown property type " + quote(*t));
        p.type = *type;
      }
      const auto name = tokens.next();
      if (!name || tokens.next()) return fail<Header>(Status::parse_error, at_line(ln) + "property needs one name");
      p.name = *name;
      for (const Property& q : h.elements.back().properties) {
        if (q.name == p.name) {
          return fail<Header>(Status::invalid_field, at_line(ln) + "second property " + quote(p.name) +
                                                          " in element " + quote(h.elements.back().name));
        }
      }
      h.elements.back().properties.push_back(p);
    } else if (*keyword == "end_header") {
      seen_end = true;
      h.data_offset = lines.pos();
      break;
    } else {
      return fail<Header>(Status::parse_error, at_line(ln) + "unknown header keyword " + quote(*keyword));
    }
  }
  if (!seen_format) return fail<Header>(Status::missing_field, "ply: no format line");
  if (!seen_end) return fail<Header>(Status::missing_field, "ply: no end_header line");
  return succeed(std::move(h));
}

/// Reads values from the data section, ascii tokens or little-endian binary, always within bounds.
class Reader {
 public:
  Reader(std::string_view data, bool binary) : data_(data), binary_(binary), tokens_(data) {}

  /// One value as a double (ascii: the token must be a number of that type). nullopt at the end of the
  /// data or for a bad token; `error()` says which.
  std::optional<double> value(Type t) {
    if (binary_) {
      const unsigned size = size_of(t);
      if (data_.size() - pos_ < size) return end_of_data();
      const std::uint64_t raw = detail::load_le(detail::bytes_of(data_, pos_), size);
      pos_ += size;
      switch (t) {
        case Type::i8: return static_cast<double>(static_cast<std::int8_t>(raw));
        case Type::u8: return static_cast<double>(raw);
        case Type::i16: return static_cast<double>(static_cast<std::int16_t>(raw));
        case Type::u16: return static_cast<double>(raw);
        case Type::i32: return static_cast<double>(static_cast<std::int32_t>(raw));
        case Type::u32: return static_cast<double>(raw);
        case Type::f32: return static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(raw)));
        case Type::f64: return std::bit_cast<double>(raw);
      }
      return std::nullopt;
    }
    const auto token = tokens_.next();
    if (!token) return end_of_data();
    std::optional<double> v;
    if (t == Type::f32) {
      // Straight to float: decimal -> double -> float could round twice.
      const auto f = detail::parse_number<float>(*token);
      if (f) v = static_cast<double>(*f);
    } else if (t == Type::f64) {
      v = detail::parse_number<double>(*token);
    } else if (is_signed(t)) {
      const auto i = detail::parse_number<std::int64_t>(*token);
      if (i) v = static_cast<double>(*i);
    } else {
      const auto u = detail::parse_number<std::uint64_t>(*token);
      if (u) v = static_cast<double>(*u);
    }
    if (!v) {
      error_ = Status::parse_error;
      message_ = quote(*token) + " is not a number";
    }
    return v;
  }

  /// Skips one value; false at the end of the data.
  bool skip(Type t) {
    if (binary_) {
      const unsigned size = size_of(t);
      if (data_.size() - pos_ < size) return end_of_data().has_value();
      pos_ += size;
      return true;
    }
    if (!tokens_.next()) return end_of_data().has_value();
    return true;
  }

  /// Skips `n` values of type t without looping over n in binary.
  bool skip_n(Type t, std::uint64_t n) {
    if (binary_) {
      const auto bytes = detail::mul(n, size_of(t));
      if (!bytes || data_.size() - pos_ < *bytes) return end_of_data().has_value();
      pos_ += static_cast<std::size_t>(*bytes);
      return true;
    }
    for (std::uint64_t k = 0; k < n; ++k) {
      if (!tokens_.next()) return end_of_data().has_value();  // ends the loop: each token is >= 1 byte
    }
    return true;
  }

  /// True when nothing but (ascii) whitespace is left.
  bool at_end() {
    if (binary_) return pos_ == data_.size();
    detail::Tokens probe = tokens_;
    return !probe.next().has_value();
  }
  [[nodiscard]] std::size_t remaining_bytes() const { return binary_ ? data_.size() - pos_ : data_.size() - tokens_.pos(); }
  [[nodiscard]] Status error() const { return error_; }
  [[nodiscard]] const std::string& message() const { return message_; }

 private:
  std::optional<double> end_of_data() {
    error_ = Status::truncated;
    message_ = "the data ends early";
    return std::nullopt;
  }

  std::string_view data_;
  bool binary_ = false;
  std::size_t pos_ = 0;
  detail::Tokens tokens_;
  Status error_ = Status::ok;
  std::string message_;
};

std::string where(const Element& e, std::uint64_t i) {
  return "ply: element " + quote(e.name) + " " + std::to_string(i) + ": ";
}

/// Reads (and for the vertex element keeps x, y, z of) every instance of an element.
Result<bool> read_element(Reader& in, const Element& e, std::vector<Eigen::Vector3f>* xyz, const std::array<int, 3>& axis) {
  if (e.properties.empty()) return succeed(true);  // instances without properties take no bytes
  for (std::uint64_t i = 0; i < e.count; ++i) {
    for (std::size_t k = 0; k < e.properties.size(); ++k) {
      const Property& p = e.properties[k];
      const auto failed = [&](const std::string& what) {
        const Status s = in.error() == Status::ok ? Status::parse_error : in.error();
        return fail<bool>(s, where(e, i) + "property " + quote(p.name) + ": " + what);
      };
      if (p.is_list) {
        const auto n = in.value(p.count_type);
        if (!n) return failed(in.message());
        if (*n < 0.0) {
          return fail<bool>(Status::invalid_value,
                            where(e, i) + "list " + quote(p.name) + " has length " + std::to_string(*n));
        }
        if (*n > static_cast<double>(in.remaining_bytes())) {  // each item takes at least a byte
          return fail<bool>(Status::truncated, where(e, i) + "list " + quote(p.name) + " of length " +
                                                   std::to_string(*n) + " is longer than the rest of the data");
        }
        if (!in.skip_n(p.type, static_cast<std::uint64_t>(*n))) return failed(in.message());
        continue;
      }
      const int a = xyz == nullptr ? -1 : (static_cast<int>(k) == axis[0] ? 0 : static_cast<int>(k) == axis[1] ? 1
                                                                           : static_cast<int>(k) == axis[2] ? 2 : -1);
      if (a < 0) {
        if (!in.skip(p.type)) return failed(in.message());
        continue;
      }
      const auto v = in.value(p.type);
      if (!v) return failed(in.message());
      const float f = detail::to_float(*v);
      if (!std::isfinite(f)) {
        return fail<bool>(Status::invalid_value, where(e, i) + "coordinate " + quote(p.name) + " is " +
                                                     std::to_string(*v) + " (PLY vertices must be finite floats)");
      }
      (*xyz)[static_cast<std::size_t>(i)][a] = f;
    }
  }
  return succeed(true);
}

Result<sensor::Frame> parse(std::string_view bytes) {
  auto h = parse_header(bytes);
  if (!h) return detail::forward_failure<sensor::Frame>(h);
  const Header& header = h.value();
  const Element* vertex = nullptr;
  for (const Element& e : header.elements) {
    if (e.name == "vertex") vertex = &e;
  }
  if (vertex == nullptr) return fail<sensor::Frame>(Status::missing_field, "ply: no element vertex");
  std::array<int, 3> axis{-1, -1, -1};
  std::uint64_t min_bytes = 0;  // of one vertex
  for (std::size_t k = 0; k < vertex->properties.size(); ++k) {
    const Property& p = vertex->properties[k];
    const int a = p.name == "x" ? 0 : p.name == "y" ? 1 : p.name == "z" ? 2 : -1;
    min_bytes += header.binary ? size_of(p.is_list ? p.count_type : p.type) : 2;
    if (a < 0) continue;
    if (p.is_list) return fail<sensor::Frame>(Status::invalid_field, "ply: vertex " + std::string(p.name) + " is a list");
    if (!is_float(p.type)) {
      return fail<sensor::Frame>(Status::unsupported, "ply: vertex " + std::string(p.name) +
                                                          " is an integer; x y z must be float or double");
    }
    axis[static_cast<std::size_t>(a)] = static_cast<int>(k);
  }
  for (std::size_t a = 0; a < 3; ++a) {
    if (axis[a] < 0) {
      return fail<sensor::Frame>(Status::missing_field, std::string("ply: element vertex has no property ") + "xyz"[a]);
    }
  }
  if (vertex->count == 0) return fail<sensor::Frame>(Status::empty, "ply: element vertex 0: no points");
  if (vertex->count > max_points) {
    return fail<sensor::Frame>(Status::too_large, "ply: element vertex " + std::to_string(vertex->count) +
                                                      ", more than the limit " + std::to_string(max_points));
  }
  const std::string_view data = bytes.substr(header.data_offset);
  const auto need = detail::mul(vertex->count, min_bytes);
  if (!need || *need > data.size() + (header.binary ? 0 : 1)) {
    return fail<sensor::Frame>(Status::truncated, "ply: " + std::to_string(data.size()) + " data bytes cannot hold " +
                                                      std::to_string(vertex->count) + " vertices");
  }
  std::vector<Eigen::Vector3f> xyz(static_cast<std::size_t>(vertex->count), Eigen::Vector3f::Zero());
  Reader in(data, header.binary);
  for (const Element& e : header.elements) {
    auto r = read_element(in, e, &e == vertex ? &xyz : nullptr, axis);
    if (!r) return detail::forward_failure<sensor::Frame>(r);
  }
  if (!in.at_end()) {
    return fail<sensor::Frame>(Status::size_mismatch, "ply: " + std::to_string(in.remaining_bytes()) +
                                                          " bytes of data after the last element");
  }
  auto f = sensor::frame_from_organized_points(1, static_cast<int>(vertex->count), std::move(xyz));
  if (!f) return fail<sensor::Frame>(Status::invalid_value, "ply: " + f.message);
  return succeed(std::move(f).value());
}

}  // namespace

Result<sensor::Frame> parse_ply(std::string_view bytes) {
  return detail::guarded<sensor::Frame>("ply", [&]() { return parse(bytes); });
}

Result<sensor::Frame> load_ply(const std::string& path) {
  auto bytes = sensor::read_file(path);
  if (!bytes) return detail::file_failure<sensor::Frame>(bytes);
  auto r = parse_ply(bytes.value());
  if (!r) r.message = path + ": " + r.message;
  return r;
}

Result<std::string> encode_ply(const sensor::Frame& frame, const PlyWriteOptions& options) {
  return detail::guarded<std::string>("ply", [&]() -> Result<std::string> {
    if (auto why = detail::check_frame_arrays(frame); !why.empty()) {
      return fail<std::string>(Status::invalid_argument, "ply: " + why);
    }
    std::size_t n = 0;
    for (const auto v : frame.valid) n += v != 0 ? 1 : 0;
    if (n == 0) return fail<std::string>(Status::empty, "ply: no pixel of the frame is valid");
    const bool binary = options.encoding == PlyEncoding::binary_little_endian;
    std::string out = "ply\nformat ";
    out += binary ? "binary_little_endian" : "ascii";
    out += " 1.0\ncomment manhole: the valid points of a " + std::to_string(frame.rows) + " x " +
           std::to_string(frame.cols) + " frame, sensor frame [m]\n";
    out += "element vertex " + std::to_string(n) + "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    out.reserve(out.size() + n * 12);
    for (std::size_t i = 0; i < frame.size(); ++i) {
      if (frame.valid[i] == 0) continue;
      const Eigen::Vector3f& p = frame.xyz[i];
      if (!p.allFinite()) {
        return fail<std::string>(Status::invalid_argument, "ply: pixel " + std::to_string(i) + " is valid but not finite");
      }
      if (binary) {
        for (int a = 0; a < 3; ++a) detail::append_f32(out, p[a]);
      } else {
        for (int a = 0; a < 3; ++a) {
          if (a > 0) out += ' ';
          detail::append_number(out, p[a]);
        }
        out += '\n';
      }
    }
    return succeed(std::move(out));
  });
}

Result<std::size_t> save_ply(const std::string& path, const sensor::Frame& frame, const PlyWriteOptions& options) {
  auto bytes = encode_ply(frame, options);
  if (!bytes) return detail::forward_failure<std::size_t>(bytes, path + ": ");
  return detail::write_file(path, bytes.value());
}

}  // namespace manhole::io
