// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// Ouster sensor metadata (the JSON every Ouster sensor and driver writes) and the per-pixel rays it
/// defines, exactly as Ouster's XYZ lookup table does (encoder angle, beam azimuth offset, beam-origin
/// offset, lidar-to-sensor transform), plus staggering.

#include <manhole/sensor/export.hpp>
#include <manhole/sensor/sensor_geometry.hpp>
#include <manhole/sensor/status.hpp>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace manhole::sensor {

/// What the rays and the destaggering need from an Ouster metadata file.
/// make_geometry() uses `beam_to_lidar_transform` (as the Ouster SDK does); `lidar_origin_to_beam_origin_mm`
/// is what the file says and is informational once the metadata is built.
struct MANHOLE_SENSOR_EXPORT OusterMetadata {
  std::string prod_line;                        ///< E.g. "OS-0-64-U13"; informational.
  std::string source;                           ///< File it was read from ("builtin:nominal-os0-64" for the default).
  std::vector<double> beam_altitude_angles_deg; ///< Per beam elevation, top beam first (non-increasing) [deg].
  std::vector<double> beam_azimuth_angles_deg;  ///< Per beam azimuth offset [deg] (positive = ahead of the encoder).
  std::vector<int> pixel_shift_by_row;          ///< Per beam destagger shift [columns].
  int columns_per_frame = 1024;                 ///< W (512, 1024, 2048 or 4096).
  int pixels_per_column = 64;                   ///< H.
  double lidar_origin_to_beam_origin_mm = 0.0;  ///< n: beam origin offset from the lidar axis [mm].
  /// Beam-to-lidar transform (4x4, translation in mm): the newer layout gives it; otherwise it is the
  /// identity with n in its (0,3) entry. Only its (0,3) and (2,3) entries are used (as by the SDK).
  Eigen::Matrix4d beam_to_lidar_transform = Eigen::Matrix4d::Identity();
  /// Lidar-to-sensor transform (4x4, translation in mm); its rotation must be orthonormal with det +1.
  Eigen::Matrix4d lidar_to_sensor_transform = Eigen::Matrix4d::Identity();
  int column_window_first = 0;                  ///< lidar_data_format.column_window[0] [column].
  int column_window_last = 1023;                ///< lidar_data_format.column_window[1] [column] (may be < first: wraps).
  int columns_per_packet = 16;                  ///< Columns in one lidar UDP packet (data_format.columns_per_packet).
  int udp_port_lidar = 7502;                    ///< Where its packets arrive (pcap replay).
  std::string udp_profile_lidar = "LEGACY";     ///< Packet layout name.
  /// Rows whose packet channel the sensor does not fire (ascending; empty for most sensors): firmware
  /// 1.x on 16- and 32-beam sensors sends 64 channels and lists 0° for the unused ones. Their pixels
  /// never hold a return; parse_ouster_metadata() gives them the angles of a neighbouring real beam.
  std::vector<int> unused_beams;

  /// Empty when consistent: pixels_per_column in 1..256; columns_per_frame in {512, 1024, 2048, 4096};
  /// as many altitudes, azimuths and shifts as pixels per column; every angle finite (altitudes within
  /// ±90°, azimuths within ±180°); altitudes non-increasing and not all equal (row 0 = highest beam; an
  /// all-zero table is an uncalibrated sensor); |shift| < W; transforms finite with bottom row 0 0 0 1
  /// and a rigid lidar-to-sensor rotation (‖RᵀR − I‖ ≤ 1e-4, det > 0); the column window and the UDP
  /// port in range; unused_beams ascending rows in 0..H−1, fewer than H. Otherwise names the member.
  [[nodiscard]] std::string validate() const;
};

/// Reads either layout: `json_calibration_version` 4 / legacy flat files (beam_altitude_angles at the top)
/// and the newer nested one (beam_intrinsics, lidar_data_format, lidar_intrinsics, config_params).
/// Never throws. Rules (those of the Ouster SDK where it has one):
///  - nested when any of sensor_info, beam_intrinsics, imu_intrinsics, lidar_intrinsics, config_params,
///    lidar_data_format, calibration_status is present, and then all seven must be (missing_field lists
///    the absent ones): a flat file with one nested key is refused, not guessed;
///  - columns_per_frame may be absent when lidar_mode ("1024x10") gives it; when both are present they
///    must agree;
///  - a flat file without data_format (firmware < 1.14), or either layout whose data_format /
///    lidar_data_format is the sensor's error reply (a string starting "error", as firmware 1.12/1.13
///    wrote), gets the SDK's defaults from lidar_mode: 64 pixels per column (the 64 channels of a
///    firmware-1.x packet), shifts repeating {18, 12, 6, 0} per 1024 columns (W ∈ {512, ..., 4096}), the
///    whole frame as column window, LEGACY, 16 columns per packet; any other non-object data format is
///    refused;
///  - n from the product line (OS-0 27.67 mm, OS-1 15.806 mm, OS-2 13.762 mm, else 12.163 mm) when
///    lidar_origin_to_beam_origin_mm is absent (nested: when beam_to_lidar_transform is absent too);
///  - lidar_to_sensor_transform absent (the reduced "sensor config" files of Ouster Studio / firmware
///    2.0, which hold only the beam angles and lidar_mode): the SDK's default, 180° about z and
///    36.18 mm up; udp_port_lidar absent: 7502, udp_profile_lidar absent: LEGACY;
///  - 16- and 32-beam sensors on firmware 1.x list 64 beams with 0° altitude and azimuth for the
///    channels they do not fire: when the product line names B beams (its third field, "OS-1-16-A0")
///    and exactly H − B of the H entries are (0°, 0°), H stays the packet's 64 channels, those rows go
///    to unused_beams and take the angles of the nearest real beam below (the last rows: above), so the
///    rows stay ordered (Ouster SDK ≤ 0.12 loads them so, with the zeros kept; since 0.13 it takes H
///    from the product line and its tests no longer load these files);
///    other out-of-order tables are refused;
///  - missing fields give missing_field, wrong types or values invalid_field, and disagreeing counts
///    size_mismatch; every message starts with `source` and names the field by its JSON path.
[[nodiscard]] MANHOLE_SENSOR_EXPORT Result<OusterMetadata> parse_ouster_metadata(const std::string& json_text, const std::string& source = "<string>");
/// Reads a file (at most 64 MiB; io_error if it cannot be read) and parses it.
[[nodiscard]] MANHOLE_SENSOR_EXPORT Result<OusterMetadata> load_ouster_metadata(const std::string& path);

/// The built-in nominal OS0-64: 64 beams uniform over +45°..-45° (row i at 45 − 90·i/63 deg), no azimuth
/// offsets, no shifts, no beam offset, and the lidar-to-sensor rotation of a real Ouster (180° about z,
/// no translation), so that its columns face the same way as a real file's: column W/2 looks along +x,
/// W/4 along +y, 0 along −x. Every ray starts at the sensor origin. `columns` ∈ {512, 1024, 2048},
/// otherwise invalid_argument.
[[nodiscard]] MANHOLE_SENSOR_EXPORT Result<OusterMetadata> nominal_os0_64(int columns = 1024);

/// Same metadata with another column count. The angles are per beam and do not change; the column
/// window scales (its start rounded down, its end up). The shifts: Ouster's tables follow
/// shift[r] = round(azimuth_deg[r] · W / 360) + K for one integer K per unit (true of every sample file);
/// a table that does is rebuilt by that rule at the new W with K → round(K · new / old), so the new table
/// is the one the firmware would report. Any other table is scaled: round(shift · new / old).
/// invalid_argument for a column count not in {512, 1024, 2048, 4096}; the metadata's own validation
/// error if it is inconsistent.
[[nodiscard]] MANHOLE_SENSOR_EXPORT Result<OusterMetadata> with_columns(const OusterMetadata& metadata, int columns);

/// The rays of every pixel, destaggered, in the sensor frame, in metres; wraps horizontally.
/// Exactly Ouster's XYZ lookup table (ouster-sdk ouster_client/src/xyzlut.cpp, make_xyz_lut), applied
/// to the staggered column c = (col − pixel_shift_by_row[row]) mod W that destagger() moves to `col`:
///   θ_e = 2π − 2π·c/W (encoder), θ_a = −2π·azimuth_deg/360, φ = 2π·altitude_deg/360,
///   d_L = [cos(θ_e+θ_a)·cos φ, sin(θ_e+θ_a)·cos φ, sin φ],
///   n_x = B(0,3), n_z = B(2,3) (B = beam_to_lidar_transform), n = n_z ≠ 0 ? √(n_x² + n_z²) : n_x,
///   o_L = [n_x·cos θ_e, n_x·sin θ_e, n_z] − n·d_L      [mm],
///   direction = R·d_L, origin = (R·o_L + t)/1000       (R, t = lidar_to_sensor_transform),
/// so that the SDK's point r·d_L + o_L (r = the reported range) is origin + r·direction. Errors: the
/// metadata's validation error.
[[nodiscard]] MANHOLE_SENSOR_EXPORT Result<std::shared_ptr<const SensorGeometry>> make_geometry(const OusterMetadata& metadata);

/// Staggered (as measured: column = measurement) → destaggered (column = azimuth), per row shifted by
/// pixel_shift_by_row, as Ouster's destagger (ouster-sdk lidar_scan.h: the row is rolled right by
/// shift[r]): out(r, (c + shift[r]) mod W) = in(r, c). Any shift (negative or ≥ W) is taken mod W.
/// Wrong sizes (rows, cols ≤ 0, staggered.size() ≠ rows * cols, shift.size() ≠ rows) give an empty vector.
template <class T>
[[nodiscard]] std::vector<T> destagger(const std::vector<T>& staggered, int rows, int cols, const std::vector<int>& shift);
/// The inverse of destagger.
template <class T>
[[nodiscard]] std::vector<T> stagger(const std::vector<T>& destaggered, int rows, int cols, const std::vector<int>& shift);

}  // namespace manhole::sensor

#include <manhole/sensor/detail/stagger_impl.hpp>
