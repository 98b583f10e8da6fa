// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// The detector's settings as a YAML file (docs/detector.md lists every key with its unit and default).
/// Keys are DetectorConfig's member names; absent keys keep their defaults; an unknown key, a value of
/// the wrong type or out of range is an error that names the key. Never throws.

#include <manhole/detection/detector.hpp>
#include <manhole/detection/export.hpp>
#include <manhole/detection/status.hpp>

#include <string>
#include <string_view>

namespace manhole::detection {

/// Parses YAML text on top of `base` (default: the built-in defaults). Errors: parse_error (not YAML, a
/// wrong type; with line and column), unknown_key, invalid_config (DetectorConfig::validate's message).
/// At most 1 MiB of text and 64 levels of flow nesting (deeper input is refused, not recursed into).
/// `occlusion_mask` is not a key: it is an image (the command line's --mask).
[[nodiscard]] MANHOLE_DETECTION_EXPORT Result<DetectorConfig> parse_detector_config(std::string_view yaml_text, const std::string& source = "<string>",
                                                           const DetectorConfig& base = {});

/// Reads a file (io_error if unreadable, at most 1 MiB) and parses it.
[[nodiscard]] MANHOLE_DETECTION_EXPORT Result<DetectorConfig> load_detector_config(const std::string& path, const DetectorConfig& base = {});

/// The configuration as YAML that parse_detector_config reads back to the same values (no mask).
[[nodiscard]] MANHOLE_DETECTION_EXPORT std::string to_yaml(const DetectorConfig& config);

/// "automatic", "wrap" or "no_wrap".
[[nodiscard]] MANHOLE_DETECTION_EXPORT std::string_view to_string(WrapMode mode) noexcept;

}  // namespace manhole::detection
