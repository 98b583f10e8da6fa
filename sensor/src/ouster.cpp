// SPDX-License-Identifier: GPL-3.0-or-later
// Ouster metadata (both JSON layouts) and the XYZ lookup table it defines. The rules follow the Ouster
// SDK (ouster-lidar/ouster-sdk: ouster_client/src/xyzlut.cpp for the rays, lidar_scan_impl.h for
// destaggering, types.cpp / sensor_info.cpp for the layouts and the firmware-1.x defaults); every
// deviation is commented where it is made.
#include <manhole/sensor/ouster.hpp>

#include <manhole/sensor/file.hpp>

#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string_view>
#include <utility>

namespace manhole::sensor {
namespace {

using json = nlohmann::json;

constexpr int kMaxPixelsPerColumn = 256;                    // Ouster sensors have at most 128 beams.
constexpr std::size_t kMaxFileBytes = std::size_t{64} << 20;  // Real metadata files are ~10 KiB.
constexpr double kRigidTolerance = 1e-4;                    // Files print rotations with ~6 digits.

/// One problem found while reading or checking; status ok = none.
struct Problem {
  Status status = Status::ok;
  std::string message;
  [[nodiscard]] bool any() const noexcept { return status != Status::ok; }
};

bool valid_column_count(int columns) {
  return columns == 512 || columns == 1024 || columns == 2048 || columns == 4096;
}

std::string str(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

/// How check_metadata names each member: the struct's names for validate(), JSON paths for a file.
struct FieldNames {
  std::string altitudes = "beam_altitude_angles_deg";
  std::string azimuths = "beam_azimuth_angles_deg";
  std::string shifts = "pixel_shift_by_row";
  std::string pixels = "pixels_per_column";
  std::string columns = "columns_per_frame";
  std::string beam_offset = "lidar_origin_to_beam_origin_mm";
  std::string beam_to_lidar = "beam_to_lidar_transform";
  std::string lidar_to_sensor = "lidar_to_sensor_transform";
  std::string window = "column_window";
  std::string port = "udp_port_lidar";
};

Problem check_transform(const Eigen::Matrix4d& t, const std::string& name, bool must_be_rigid) {
  if (!t.allFinite()) return {Status::invalid_field, name + ": has a NaN or infinite entry"};
  if (t(3, 0) != 0.0 || t(3, 1) != 0.0 || t(3, 2) != 0.0 || t(3, 3) != 1.0) {
    return {Status::invalid_field, name + ": bottom row must be 0 0 0 1"};
  }
  if (must_be_rigid) {
    const Eigen::Matrix3d r = t.topLeftCorner<3, 3>();
    const double err = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
    if (err > kRigidTolerance || !(r.determinant() > 0.0)) {
      return {Status::invalid_field, name + ": rotation is not orthonormal with det +1 (|RᵀR − I| = " + str(err) +
                                         ", det = " + str(r.determinant()) + ")"};
    }
  }
  return {};
}

Problem check_metadata(const OusterMetadata& m, const FieldNames& f) {
  std::ostringstream msg;
  const auto bad = [&msg](Status s) { return Problem{s, msg.str()}; };
  if (m.pixels_per_column < 1 || m.pixels_per_column > kMaxPixelsPerColumn) {
    msg << f.pixels << " = " << m.pixels_per_column << ": must be in 1.." << kMaxPixelsPerColumn;
    return bad(Status::invalid_field);
  }
  if (!valid_column_count(m.columns_per_frame)) {
    msg << f.columns << " = " << m.columns_per_frame << ": must be 512, 1024, 2048 or 4096";
    return bad(Status::invalid_field);
  }
  const auto h = static_cast<std::size_t>(m.pixels_per_column);
  const auto count_differs = [&](const std::string& name, std::size_t n) {
    if (n == h) return false;
    msg << name << " has " << n << " entries but " << f.pixels << " is " << h;
    return true;
  };
  if (count_differs(f.altitudes, m.beam_altitude_angles_deg.size()) ||
      count_differs(f.azimuths, m.beam_azimuth_angles_deg.size()) ||
      count_differs(f.shifts, m.pixel_shift_by_row.size())) {
    return bad(Status::size_mismatch);
  }
  for (std::size_t i = 0; i < h; ++i) {
    const double a = m.beam_altitude_angles_deg[i];
    if (!std::isfinite(a) || std::abs(a) > 90.0) {
      msg << f.altitudes << "[" << i << "] = " << a << " deg: must be finite and within ±90";
      return bad(Status::invalid_field);
    }
    const double z = m.beam_azimuth_angles_deg[i];
    if (!std::isfinite(z) || std::abs(z) > 180.0) {
      msg << f.azimuths << "[" << i << "] = " << z << " deg: must be finite and within ±180";
      return bad(Status::invalid_field);
    }
  }
  // Row 0 must be the highest beam (the frame's contract); a reordering would break the link between
  // rows and packet channels, so an out-of-order table is refused rather than sorted.
  for (std::size_t i = 1; i < h; ++i) {
    if (m.beam_altitude_angles_deg[i] > m.beam_altitude_angles_deg[i - 1]) {
      msg << f.altitudes << "[" << i << "] = " << m.beam_altitude_angles_deg[i] << " deg is above [" << i - 1
          << "] = " << m.beam_altitude_angles_deg[i - 1] << " deg: rows must run from the highest beam (row 0) down";
      return bad(Status::invalid_field);
    }
  }
  if (h > 1 && m.beam_altitude_angles_deg.front() == m.beam_altitude_angles_deg.back()) {
    msg << f.altitudes << ": all " << h << " beams at " << m.beam_altitude_angles_deg.front()
        << " deg (an uncalibrated sensor)";
    return bad(Status::invalid_field);
  }
  for (std::size_t i = 0; i < h; ++i) {
    const int s = m.pixel_shift_by_row[i];
    if (s <= -m.columns_per_frame || s >= m.columns_per_frame) {
      msg << f.shifts << "[" << i << "] = " << s << ": |shift| must be < " << f.columns << " = " << m.columns_per_frame;
      return bad(Status::invalid_field);
    }
  }
  if (!std::isfinite(m.lidar_origin_to_beam_origin_mm)) {
    msg << f.beam_offset << " = " << m.lidar_origin_to_beam_origin_mm << ": must be finite";
    return bad(Status::invalid_field);
  }
  if (Problem p = check_transform(m.beam_to_lidar_transform, f.beam_to_lidar, false); p.any()) return p;
  if (Problem p = check_transform(m.lidar_to_sensor_transform, f.lidar_to_sensor, true); p.any()) return p;
  const auto in_frame = [&](int c) { return c >= 0 && c < m.columns_per_frame; };
  if (!in_frame(m.column_window_first) || !in_frame(m.column_window_last)) {
    msg << f.window << " = [" << m.column_window_first << ", " << m.column_window_last << "]: must lie in [0, "
        << m.columns_per_frame - 1 << "]";
    return bad(Status::invalid_field);
  }
  if (m.udp_port_lidar < 0 || m.udp_port_lidar > 65535) {
    msg << f.port << " = " << m.udp_port_lidar << ": must be in 0..65535";
    return bad(Status::invalid_field);
  }
  if (m.unused_beams.size() >= h) {
    msg << "unused_beams: " << m.unused_beams.size() << " of " << h << " rows (at least one beam must be real)";
    return bad(Status::invalid_field);
  }
  for (std::size_t i = 0; i < m.unused_beams.size(); ++i) {
    const int r = m.unused_beams[i];
    if (r < 0 || r >= m.pixels_per_column || (i > 0 && r <= m.unused_beams[i - 1])) {
      msg << "unused_beams[" << i << "] = " << r << ": rows must be ascending in 0.." << m.pixels_per_column - 1;
      return bad(Status::invalid_field);
    }
  }
  return {};
}

/// Ouster SDK default_data_format(): firmware < 1.14 wrote no data_format; the shifts repeat this
/// pattern (given for 1024 columns, scaled for 512, 2048 and 4096) over 64 beams.
std::vector<int> firmware1_shifts(int columns) {
  std::vector<int> shifts;
  shifts.reserve(64);
  for (int i = 0; i < 16; ++i) {
    for (int s : {18, 12, 6, 0}) shifts.push_back(s * columns / 1024);
  }
  return shifts;
}

/// K when every shift is round(azimuth_deg · W / 360) + K for one integer K: the rule the firmware's
/// tables follow (checked on every sample file: K = 0, 12, 32, 34 on different units), which
/// with_columns() then reproduces at the new W. nullopt for a table that does not (the firmware-1.x
/// defaults, hand-made tables).
std::optional<int> firmware_shift_offset(const OusterMetadata& m) {
  const double w = m.columns_per_frame;
  const auto nominal = [&](std::size_t r) { return std::llround(m.beam_azimuth_angles_deg[r] * w / 360.0); };
  const long long k = m.pixel_shift_by_row[0] - nominal(0);
  for (std::size_t r = 1; r < m.pixel_shift_by_row.size(); ++r) {
    if (m.pixel_shift_by_row[r] - nominal(r) != k) return std::nullopt;
  }
  return static_cast<int>(k);
}

/// Ouster SDK default_lidar_origin_to_beam_origin(prod_line) [mm].
double default_beam_offset_mm(const std::string& prod_line) {
  if (prod_line.starts_with("OS-0-")) return 27.67;
  if (prod_line.starts_with("OS-1-")) return 15.806;
  if (prod_line.starts_with("OS-2-")) return 13.762;
  return 12.163;  // Gen 1.
}

/// The lidar-to-sensor transform the Ouster SDK assumes when a file has none (the reduced "sensor
/// config" files): 180° about z, the lidar origin 36.18 mm above the sensor origin [mm].
Eigen::Matrix4d default_lidar_to_sensor() {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t(0, 0) = -1.0;
  t(1, 1) = -1.0;
  t(2, 3) = 36.18;
  return t;
}

/// The beam count a product line names ("OS-1-16-A0" → 16, "OS-0-128" → 128), if it names one.
std::optional<int> product_beam_count(const std::string& prod_line) {
  // The third dash-separated field, all digits.
  const auto first = prod_line.find('-');
  const auto second = first == std::string::npos ? first : prod_line.find('-', first + 1);
  if (second == std::string::npos) return std::nullopt;
  const char* begin = prod_line.data() + second + 1;
  const char* end = prod_line.data() + prod_line.size();
  int beams = 0;
  const auto [ptr, ec] = std::from_chars(begin, end, beams);
  if (ec != std::errc{} || ptr == begin || (ptr != end && *ptr != '-') || beams < 1) return std::nullopt;
  return beams;
}

/// A sensor's answer to a command its firmware does not know ("error: Command not recognized."),
/// which firmware before 1.14 wrote in place of the data format.
bool is_error_reply(const json& j) { return j.is_string() && j.get_ref<const std::string&>().starts_with("error"); }

/// Firmware 1.x on 16- and 32-beam sensors: packets carry 64 channels and the beam table has 64
/// entries, 0° altitude and 0° azimuth for the channels the sensor does not fire (16A0: three in four,
/// 32A02: every other one). When the product line names B beams, the table has H > B entries and
/// exactly H − B of them are (0°, 0°), those rows are marked unused and take the angles of the nearest
/// real beam below (the last rows: above), so that the rows stay ordered from the top beam down; the
/// pixels of those rows never hold a return. Returns false (nothing changed) otherwise.
bool mark_unused_beams(OusterMetadata& m) {
  const std::optional<int> beams = product_beam_count(m.prod_line);
  const auto h = static_cast<std::size_t>(m.pixels_per_column);
  if (!beams || m.pixels_per_column <= *beams || m.beam_altitude_angles_deg.size() != h ||
      m.beam_azimuth_angles_deg.size() != h) {
    return false;
  }
  std::vector<int> unused;
  for (std::size_t r = 0; r < h; ++r) {
    if (m.beam_altitude_angles_deg[r] == 0.0 && m.beam_azimuth_angles_deg[r] == 0.0) unused.push_back(static_cast<int>(r));
  }
  if (static_cast<int>(unused.size()) != m.pixels_per_column - *beams) return false;
  std::vector<bool> real(h, true);
  for (int r : unused) real[static_cast<std::size_t>(r)] = false;
  for (int r : unused) {
    auto from = static_cast<std::size_t>(r);
    while (from < h && !real[from]) ++from;  // The nearest real beam below...
    if (from == h) {
      from = static_cast<std::size_t>(r);
      while (!real[from]) --from;  // ...or above (there is one: B ≥ 1).
    }
    m.beam_altitude_angles_deg[static_cast<std::size_t>(r)] = m.beam_altitude_angles_deg[from];
    m.beam_azimuth_angles_deg[static_cast<std::size_t>(r)] = m.beam_azimuth_angles_deg[from];
  }
  m.unused_beams = std::move(unused);
  return true;
}

/// The member `key` of `object`, or nullptr (also when `object` is not an object). Never throws.
const json* member(const json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

/// Typed, non-throwing field readers; every message starts with the source and names the JSON path.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  [[nodiscard]] Problem missing(const std::string& path) const {
    return {Status::missing_field, source_ + ": " + path + ": missing"};
  }
  [[nodiscard]] Problem invalid(const std::string& path, const std::string& why) const {
    return {Status::invalid_field, source_ + ": " + path + ": " + why};
  }
  [[nodiscard]] Problem wrong_type(const std::string& path, const char* expected, const json& j) const {
    return invalid(path, std::string("expected ") + expected + ", got " + j.type_name());
  }

  Problem object(const json* j, const std::string& path) const {
    if (j == nullptr) return missing(path);
    if (!j->is_object()) return wrong_type(path, "an object", *j);
    return {};
  }
  Problem number(const json* j, const std::string& path, double& out) const {
    if (j == nullptr) return missing(path);
    if (!j->is_number()) return wrong_type(path, "a number", *j);
    out = j->get<double>();  // Cannot throw: the type was checked.
    return {};
  }
  Problem integer(const json* j, const std::string& path, int& out) const {
    double v = 0.0;
    if (Problem p = number(j, path, v); p.any()) return p;
    if (!std::isfinite(v) || v != std::floor(v) || v < std::numeric_limits<int>::min() ||
        v > std::numeric_limits<int>::max()) {
      return invalid(path, "expected an integer, got " + str(v));
    }
    out = static_cast<int>(v);
    return {};
  }
  Problem string(const json* j, const std::string& path, std::string& out) const {
    if (j == nullptr) return missing(path);
    if (!j->is_string()) return wrong_type(path, "a string", *j);
    out = j->get<std::string>();
    return {};
  }
  Problem numbers(const json* j, const std::string& path, std::vector<double>& out) const {
    if (j == nullptr) return missing(path);
    if (!j->is_array()) return wrong_type(path, "an array of numbers", *j);
    out.clear();
    out.reserve(j->size());
    for (std::size_t i = 0; i < j->size(); ++i) {
      double v = 0.0;
      if (Problem p = number(&(*j)[i], path + "[" + std::to_string(i) + "]", v); p.any()) return p;
      out.push_back(v);
    }
    return {};
  }
  Problem integers(const json* j, const std::string& path, std::vector<int>& out) const {
    if (j == nullptr) return missing(path);
    if (!j->is_array()) return wrong_type(path, "an array of integers", *j);
    out.clear();
    out.reserve(j->size());
    for (std::size_t i = 0; i < j->size(); ++i) {
      int v = 0;
      if (Problem p = integer(&(*j)[i], path + "[" + std::to_string(i) + "]", v); p.any()) return p;
      out.push_back(v);
    }
    return {};
  }
  /// 16 numbers, row-major.
  Problem matrix4(const json* j, const std::string& path, Eigen::Matrix4d& out) const {
    std::vector<double> v;
    if (Problem p = numbers(j, path, v); p.any()) return p;
    if (v.size() != 16) return invalid(path, "has " + std::to_string(v.size()) + " numbers, expected 16 (4x4 row-major)");
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) out(r, c) = v[static_cast<std::size_t>(4 * r + c)];
    }
    return {};
  }
  /// "1024x10" → 1024.
  Problem lidar_mode_columns(const json* j, const std::string& path, int& columns) const {
    std::string mode;
    if (Problem p = string(j, path, mode); p.any()) return p;
    const auto x = mode.find('x');
    int w = 0;
    int hz = 0;
    const char* begin = mode.data();
    const char* end = mode.data() + mode.size();
    bool good = x != std::string::npos;
    if (good) {
      const auto [pw, ew] = std::from_chars(begin, begin + x, w);
      const auto [ph, eh] = std::from_chars(begin + x + 1, end, hz);
      good = ew == std::errc{} && pw == begin + x && eh == std::errc{} && ph == end && w > 0 && hz > 0;
    }
    if (!good) return invalid(path, "\"" + mode + "\" is not a lidar mode like \"1024x10\"");
    columns = w;
    return {};
  }

 private:
  std::string source_;
};

Result<OusterMetadata> to_result(Problem p) { return fail<OusterMetadata>(p.status, std::move(p.message)); }

/// data_format (flat) or lidar_data_format (nested). `mode_columns` is the lidar mode's column count,
/// if the file gives one; `profile_found` says whether udp_profile_lidar was there.
Problem read_data_format(const json& df, const std::string& prefix, const std::optional<int>& mode_columns,
                         const std::string& mode_path, const Reader& rd, OusterMetadata& m, bool& profile_found) {
  if (Problem p = rd.integer(member(df, "pixels_per_column"), prefix + ".pixels_per_column", m.pixels_per_column); p.any()) {
    return p;
  }
  if (Problem p = rd.integers(member(df, "pixel_shift_by_row"), prefix + ".pixel_shift_by_row", m.pixel_shift_by_row);
      p.any()) {
    return p;
  }
  if (const json* j = member(df, "columns_per_frame")) {
    if (Problem p = rd.integer(j, prefix + ".columns_per_frame", m.columns_per_frame); p.any()) return p;
    if (mode_columns && *mode_columns != m.columns_per_frame) {
      return rd.invalid(prefix + ".columns_per_frame", std::to_string(m.columns_per_frame) + " but " + mode_path +
                                                           " has " + std::to_string(*mode_columns) + " columns");
    }
  } else if (mode_columns) {
    m.columns_per_frame = *mode_columns;  // The SDK refuses this; the lidar mode says it unambiguously.
  } else {
    return rd.missing(prefix + ".columns_per_frame (and no " + mode_path + " to take it from)");
  }
  if (const json* j = member(df, "column_window")) {
    std::vector<int> w;
    if (Problem p = rd.integers(j, prefix + ".column_window", w); p.any()) return p;
    if (w.size() != 2) return rd.invalid(prefix + ".column_window", "has " + std::to_string(w.size()) + " entries, expected 2");
    m.column_window_first = w[0];
    m.column_window_last = w[1];
  } else {
    m.column_window_first = 0;
    m.column_window_last = m.columns_per_frame - 1;
  }
  if (const json* j = member(df, "columns_per_packet")) {
    if (Problem p = rd.integer(j, prefix + ".columns_per_packet", m.columns_per_packet); p.any()) return p;
    if (m.columns_per_packet < 1 || m.columns_per_packet > 256)
      return rd.invalid(prefix + ".columns_per_packet", std::to_string(m.columns_per_packet) + ": must be in 1..256");
  }
  profile_found = false;
  if (const json* j = member(df, "udp_profile_lidar")) {
    if (Problem p = rd.string(j, prefix + ".udp_profile_lidar", m.udp_profile_lidar); p.any()) return p;
    profile_found = true;
  }
  return {};
}

/// No data format (firmware < 1.14), or the sensor's error reply in its place: the SDK's
/// default_data_format(lidar_mode). 64 pixels per column (the packets of firmware 1.x always carry
/// 64 channels, also on 16- and 32-beam sensors), shifts repeating {18, 12, 6, 0} per 1024 columns,
/// the whole frame as the column window, and the struct's LEGACY profile and 16 columns per packet.
/// `why` says what the file has instead ("no data_format").
Problem firmware1_data_format(const std::optional<int>& mode_columns, const std::string& mode_path,
                              const std::string& why, const Reader& rd, OusterMetadata& m, FieldNames& f) {
  if (!mode_columns) return rd.missing(mode_path + " (needed: the file has " + why + ")");
  if (!valid_column_count(*mode_columns)) {
    return rd.invalid(mode_path, std::to_string(*mode_columns) + " columns: a file with " + why +
                                     " must be 512, 1024, 2048 or 4096");
  }
  m.columns_per_frame = *mode_columns;
  m.pixels_per_column = 64;
  m.pixel_shift_by_row = firmware1_shifts(m.columns_per_frame);
  m.column_window_first = 0;
  m.column_window_last = m.columns_per_frame - 1;
  f.pixels = "pixels_per_column (the default of a file with " + why + ")";
  f.shifts = "pixel_shift_by_row (the default of a file with " + why + ")";
  f.columns = mode_path;
  f.window = "column_window (the default of a file with " + why + ")";
  return {};
}

Result<OusterMetadata> parse_flat(const json& root, const Reader& rd) {
  OusterMetadata m;
  m.source = rd.source();
  FieldNames f;
  f.altitudes = "beam_altitude_angles";
  f.azimuths = "beam_azimuth_angles";
  f.shifts = "data_format.pixel_shift_by_row";
  f.pixels = "data_format.pixels_per_column";
  f.columns = "data_format.columns_per_frame";
  f.window = "data_format.column_window";

  if (const json* j = member(root, "prod_line")) {
    if (Problem p = rd.string(j, "prod_line", m.prod_line); p.any()) return to_result(p);
  }
  if (Problem p = rd.numbers(member(root, "beam_altitude_angles"), f.altitudes, m.beam_altitude_angles_deg); p.any()) {
    return to_result(p);
  }
  if (Problem p = rd.numbers(member(root, "beam_azimuth_angles"), f.azimuths, m.beam_azimuth_angles_deg); p.any()) {
    return to_result(p);
  }
  std::optional<int> mode_columns;
  if (const json* j = member(root, "lidar_mode")) {
    int c = 0;
    if (Problem p = rd.lidar_mode_columns(j, "lidar_mode", c); p.any()) return to_result(p);
    mode_columns = c;
  }
  const json* df = member(root, "data_format");
  if (df != nullptr && !is_error_reply(*df)) {
    if (Problem p = rd.object(df, "data_format"); p.any()) return to_result(p);
    bool profile_found = false;
    if (Problem p = read_data_format(*df, "data_format", mode_columns, "lidar_mode", rd, m, profile_found); p.any()) {
      return to_result(p);
    }
  } else {
    const std::string why = df == nullptr ? "no data_format" : "the sensor's error reply as data_format";
    if (Problem p = firmware1_data_format(mode_columns, "lidar_mode", why, rd, m, f); p.any()) return to_result(p);
  }
  if (const json* j = member(root, "lidar_origin_to_beam_origin_mm")) {
    if (Problem p = rd.number(j, f.beam_offset, m.lidar_origin_to_beam_origin_mm); p.any()) return to_result(p);
  } else {
    m.lidar_origin_to_beam_origin_mm = default_beam_offset_mm(m.prod_line);  // Firmware < 1.14.
    f.beam_offset = "lidar_origin_to_beam_origin_mm (the default for prod_line \"" + m.prod_line + "\")";
  }
  // Some flat files written by newer clients carry the nested layout's beam_to_lidar_transform too.
  if (const json* j = member(root, "beam_to_lidar_transform")) {
    if (Problem p = rd.matrix4(j, f.beam_to_lidar, m.beam_to_lidar_transform); p.any()) return to_result(p);
  } else {
    m.beam_to_lidar_transform = Eigen::Matrix4d::Identity();
    m.beam_to_lidar_transform(0, 3) = m.lidar_origin_to_beam_origin_mm;
  }
  if (const json* j = member(root, "lidar_to_sensor_transform")) {
    if (Problem p = rd.matrix4(j, f.lidar_to_sensor, m.lidar_to_sensor_transform); p.any()) return to_result(p);
  } else {
    m.lidar_to_sensor_transform = default_lidar_to_sensor();  // Reduced "sensor config" files, as the SDK.
    f.lidar_to_sensor = "lidar_to_sensor_transform (the SDK's default)";
  }
  if (const json* j = member(root, "udp_port_lidar")) {
    if (Problem p = rd.integer(j, f.port, m.udp_port_lidar); p.any()) return to_result(p);
  }
  mark_unused_beams(m);
  if (Problem p = check_metadata(m, f); p.any()) return fail<OusterMetadata>(p.status, rd.source() + ": " + p.message);
  return succeed(std::move(m));
}

Result<OusterMetadata> parse_nested(const json& root, const Reader& rd) {
  OusterMetadata m;
  m.source = rd.source();
  FieldNames f;
  f.altitudes = "beam_intrinsics.beam_altitude_angles";
  f.azimuths = "beam_intrinsics.beam_azimuth_angles";
  f.shifts = "lidar_data_format.pixel_shift_by_row";
  f.pixels = "lidar_data_format.pixels_per_column";
  f.columns = "lidar_data_format.columns_per_frame";
  f.beam_offset = "beam_intrinsics.lidar_origin_to_beam_origin_mm";
  f.beam_to_lidar = "beam_intrinsics.beam_to_lidar_transform";
  f.lidar_to_sensor = "lidar_intrinsics.lidar_to_sensor_transform";
  f.window = "lidar_data_format.column_window";
  f.port = "config_params.udp_port_lidar";

  // The SDK requires these to be objects (lidar_data_format and calibration_status need only be
  // present; lidar_data_format is read here, so it must be an object too, or the error reply of a
  // firmware before 1.14, which had no data format command).
  const json& df = *member(root, "lidar_data_format");
  const bool df_error_reply = is_error_reply(df);
  for (const char* key : {"sensor_info", "beam_intrinsics", "imu_intrinsics", "lidar_intrinsics", "config_params",
                          "lidar_data_format"}) {
    if (df_error_reply && std::string_view(key) == "lidar_data_format") continue;
    if (Problem p = rd.object(member(root, key), key); p.any()) return to_result(p);
  }
  const json& info = *member(root, "sensor_info");
  const json& beams = *member(root, "beam_intrinsics");
  const json& lidar = *member(root, "lidar_intrinsics");
  const json& config = *member(root, "config_params");

  if (const json* j = member(info, "prod_line")) {
    if (Problem p = rd.string(j, "sensor_info.prod_line", m.prod_line); p.any()) return to_result(p);
  }
  if (Problem p = rd.numbers(member(beams, "beam_altitude_angles"), f.altitudes, m.beam_altitude_angles_deg); p.any()) {
    return to_result(p);
  }
  if (Problem p = rd.numbers(member(beams, "beam_azimuth_angles"), f.azimuths, m.beam_azimuth_angles_deg); p.any()) {
    return to_result(p);
  }
  const json* offset = member(beams, "lidar_origin_to_beam_origin_mm");
  const json* transform = member(beams, "beam_to_lidar_transform");
  if (offset != nullptr) {
    if (Problem p = rd.number(offset, f.beam_offset, m.lidar_origin_to_beam_origin_mm); p.any()) return to_result(p);
  } else if (transform == nullptr) {
    // Firmware 1.12/1.13 wrote neither: the SDK's default for the product line.
    m.lidar_origin_to_beam_origin_mm = default_beam_offset_mm(m.prod_line);
    f.beam_offset = "beam_intrinsics.lidar_origin_to_beam_origin_mm (the default for prod_line \"" + m.prod_line + "\")";
    f.beam_to_lidar = "beam_intrinsics.beam_to_lidar_transform (the default for prod_line \"" + m.prod_line + "\")";
  }
  if (transform != nullptr) {
    if (Problem p = rd.matrix4(transform, f.beam_to_lidar, m.beam_to_lidar_transform); p.any()) return to_result(p);
    if (offset == nullptr) m.lidar_origin_to_beam_origin_mm = m.beam_to_lidar_transform(0, 3);
  } else {
    m.beam_to_lidar_transform = Eigen::Matrix4d::Identity();
    m.beam_to_lidar_transform(0, 3) = m.lidar_origin_to_beam_origin_mm;
  }
  std::optional<int> mode_columns;
  if (const json* j = member(config, "lidar_mode")) {
    int c = 0;
    if (Problem p = rd.lidar_mode_columns(j, "config_params.lidar_mode", c); p.any()) return to_result(p);
    mode_columns = c;
  }
  bool profile_found = false;
  if (df_error_reply) {
    if (Problem p = firmware1_data_format(mode_columns, "config_params.lidar_mode",
                                          "the sensor's error reply as lidar_data_format", rd, m, f);
        p.any()) {
      return to_result(p);
    }
  } else if (Problem p = read_data_format(df, "lidar_data_format", mode_columns, "config_params.lidar_mode", rd, m,
                                          profile_found);
             p.any()) {
    return to_result(p);
  }
  if (!profile_found) {
    if (const json* j = member(config, "udp_profile_lidar")) {
      if (Problem p = rd.string(j, "config_params.udp_profile_lidar", m.udp_profile_lidar); p.any()) return to_result(p);
    }
  }
  if (const json* j = member(lidar, "lidar_to_sensor_transform")) {
    if (Problem p = rd.matrix4(j, f.lidar_to_sensor, m.lidar_to_sensor_transform); p.any()) return to_result(p);
  } else {
    m.lidar_to_sensor_transform = default_lidar_to_sensor();  // As the SDK.
    f.lidar_to_sensor = "lidar_intrinsics.lidar_to_sensor_transform (the SDK's default)";
  }
  if (const json* j = member(config, "udp_port_lidar")) {
    if (Problem p = rd.integer(j, f.port, m.udp_port_lidar); p.any()) return to_result(p);
  }
  mark_unused_beams(m);
  if (Problem p = check_metadata(m, f); p.any()) return fail<OusterMetadata>(p.status, rd.source() + ": " + p.message);
  return succeed(std::move(m));
}

}  // namespace

std::string OusterMetadata::validate() const { return check_metadata(*this, FieldNames{}).message; }

Result<OusterMetadata> parse_ouster_metadata(const std::string& json_text, const std::string& source) {
  const json root = json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded()) return fail<OusterMetadata>(Status::parse_error, source + ": not valid JSON");
  if (!root.is_object()) {
    return fail<OusterMetadata>(Status::parse_error,
                                source + ": the top level is " + root.type_name() + ", expected an object");
  }
  // The SDK's layout test (is_new_format): all seven keys = nested, none = flat, some = an error.
  std::string present;
  std::string absent;
  for (const char* key : {"sensor_info", "beam_intrinsics", "imu_intrinsics", "lidar_intrinsics", "config_params",
                          "lidar_data_format", "calibration_status"}) {
    std::string& list = member(root, key) != nullptr ? present : absent;
    list += (list.empty() ? "" : ", ") + std::string(key);
  }
  const Reader rd(source);
  if (present.empty()) return parse_flat(root, rd);
  if (!absent.empty()) {
    return fail<OusterMetadata>(Status::missing_field,
                                source + ": nested layout (it has " + present + ") but lacks " + absent);
  }
  return parse_nested(root, rd);
}

Result<OusterMetadata> load_ouster_metadata(const std::string& path) {
  auto text = read_file(path, kMaxFileBytes);
  if (text.status == FileStatus::too_large) {
    return fail<OusterMetadata>(Status::io_error, path + ": more than an Ouster metadata file can be (64 MiB)");
  }
  if (!text) return fail<OusterMetadata>(Status::io_error, text.message);
  return parse_ouster_metadata(text.value(), path);
}

Result<OusterMetadata> nominal_os0_64(int columns) {
  if (columns != 512 && columns != 1024 && columns != 2048) {
    return fail<OusterMetadata>(Status::invalid_argument,
                                "nominal_os0_64: columns = " + std::to_string(columns) + ": must be 512, 1024 or 2048");
  }
  OusterMetadata m;
  m.prod_line = "OS-0-64 (nominal)";
  m.source = "builtin:nominal-os0-64";
  m.pixels_per_column = 64;
  m.columns_per_frame = columns;
  for (int i = 0; i < 64; ++i) m.beam_altitude_angles_deg.push_back(45.0 - 90.0 * i / 63.0);
  m.beam_azimuth_angles_deg.assign(64, 0.0);
  m.pixel_shift_by_row.assign(64, 0);
  m.lidar_origin_to_beam_origin_mm = 0.0;
  m.beam_to_lidar_transform = Eigen::Matrix4d::Identity();
  m.lidar_to_sensor_transform = Eigen::Matrix4d::Identity();
  m.lidar_to_sensor_transform(0, 0) = -1.0;  // A real Ouster's lidar-to-sensor rotation, no translation.
  m.lidar_to_sensor_transform(1, 1) = -1.0;
  m.column_window_first = 0;
  m.column_window_last = columns - 1;
  return succeed(std::move(m));
}

Result<OusterMetadata> with_columns(const OusterMetadata& metadata, int columns) {
  if (!valid_column_count(columns)) {
    return fail<OusterMetadata>(Status::invalid_argument, "with_columns: columns = " + std::to_string(columns) +
                                                              ": must be 512, 1024, 2048 or 4096");
  }
  if (Problem p = check_metadata(metadata, FieldNames{}); p.any()) {
    return fail<OusterMetadata>(p.status, "with_columns: " + p.message);
  }
  OusterMetadata out = metadata;
  const long long old_w = metadata.columns_per_frame;
  const long long new_w = columns;
  const double ratio = static_cast<double>(new_w) / static_cast<double>(old_w);
  const std::optional<int> k = firmware_shift_offset(metadata);
  for (std::size_t r = 0; r < out.pixel_shift_by_row.size(); ++r) {
    const long long s =
        k ? std::llround(metadata.beam_azimuth_angles_deg[r] * static_cast<double>(new_w) / 360.0) +
                std::llround(*k * ratio)
          : std::llround(metadata.pixel_shift_by_row[r] * ratio);
    out.pixel_shift_by_row[r] = static_cast<int>(s % new_w);  // A roll by ±W is a roll by 0.
  }
  // The window keeps covering the same azimuths: its first column rounds down, its end rounds up.
  out.column_window_first = static_cast<int>(metadata.column_window_first * new_w / old_w);
  out.column_window_last = static_cast<int>(((metadata.column_window_last + 1) * new_w + old_w - 1) / old_w - 1);
  out.columns_per_frame = columns;
  return succeed(std::move(out));
}

Result<std::shared_ptr<const SensorGeometry>> make_geometry(const OusterMetadata& metadata) {
  using Ptr = std::shared_ptr<const SensorGeometry>;
  if (Problem p = check_metadata(metadata, FieldNames{}); p.any()) {
    return fail<Ptr>(p.status, "Ouster metadata (" + metadata.source + "): " + p.message);
  }
  const int h = metadata.pixels_per_column;
  const int w = metadata.columns_per_frame;
  auto g = std::make_shared<SensorGeometry>();
  g->name = (metadata.prod_line.empty() ? std::string("Ouster") : metadata.prod_line) + " " + metadata.source;
  g->rows = h;
  g->cols = w;
  g->wraps_horizontally = true;
  g->rays.resize(static_cast<std::size_t>(h) * static_cast<std::size_t>(w));

  // ouster-sdk ouster_client/src/xyzlut.cpp, make_xyz_lut (OS sensors: one angle pair per beam):
  //   encoder  = 2π − col · 2π/W                (col = the staggered column, i.e. the measurement)
  //   azimuth  = −beam_azimuth_deg · π/180
  //   altitude = beam_altitude_deg · π/180
  //   direction = [cos(enc+az)·cos(alt), sin(enc+az)·cos(alt), sin(alt)]
  //   n = B(0,3), or √(B(0,3)² + B(2,3)²) when B(2,3) ≠ 0   (B = beam_to_lidar_transform)
  //   offset = [cos(enc)·B(0,3), sin(enc)·B(0,3), B(2,3)] − n · direction
  //   direction ← R·direction, offset ← R·offset + t          (lidar_to_sensor_transform, mm)
  // and cartesian() gives point = range · direction + offset. So offset is the ray's origin (the
  // point at range 0) and the physical beam origin is offset + n · direction: Ouster's range is
  // measured from n behind the beam origin, which keeps point = origin + range · direction exact.
  const Eigen::Matrix3d rot = metadata.lidar_to_sensor_transform.topLeftCorner<3, 3>();
  const Eigen::Vector3d trans_mm = metadata.lidar_to_sensor_transform.topRightCorner<3, 1>();
  const double nx = metadata.beam_to_lidar_transform(0, 3);
  const double nz = metadata.beam_to_lidar_transform(2, 3);
  const double n = nz != 0.0 ? std::hypot(nx, nz) : nx;
  constexpr double pi = std::numbers::pi;
  const double col_rad = 2.0 * pi / w;
  for (int r = 0; r < h; ++r) {
    const auto ri = static_cast<std::size_t>(r);
    const double azimuth = -metadata.beam_azimuth_angles_deg[ri] * pi / 180.0;
    const double altitude = metadata.beam_altitude_angles_deg[ri] * pi / 180.0;
    const double cos_alt = std::cos(altitude);
    const double sin_alt = std::sin(altitude);
    const int shift = metadata.pixel_shift_by_row[ri];
    for (int col = 0; col < w; ++col) {
      // destagger puts staggered column c at (c + shift) mod W, so destaggered `col` holds c below.
      const auto c = static_cast<double>(detail::wrap(static_cast<long long>(col) - shift, w));
      const double encoder = 2.0 * pi - c * col_rad;
      const Eigen::Vector3d dir(std::cos(encoder + azimuth) * cos_alt, std::sin(encoder + azimuth) * cos_alt, sin_alt);
      const Eigen::Vector3d offset_mm =
          Eigen::Vector3d(std::cos(encoder) * nx, std::sin(encoder) * nx, nz) - n * dir;
      Ray& ray = g->rays[g->index(r, col)];
      ray.direction = (rot * dir).normalized();  // R is rigid to 1e-4; keep the direction exactly unit.
      ray.origin = (rot * offset_mm + trans_mm) * 1e-3;
    }
  }
  return succeed<Ptr>(std::move(g));
}

}  // namespace manhole::sensor
