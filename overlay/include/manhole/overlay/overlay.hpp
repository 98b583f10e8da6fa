// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file
/// A picture of what the detector did on one frame (like the paper's Fig. 3 and Fig. 6): the 8-bit range
/// image Canny saw, in grey, every closed contour coloured by its outcome, accepted rims outlined, and a
/// legend. For people; nothing reads it back.
///
/// Its own component (`manhole::overlay`), apart from the flight library `manhole::detection`: drawing
/// needs OpenCV's image codecs, which flight software that only detects never links.

#include <manhole/detection/detector.hpp>
#include <manhole/detection/status.hpp>
#include <manhole/overlay/export.hpp>
#include <manhole/sensor/frame.hpp>

#include <array>
#include <cstdint>
#include <string>

namespace manhole::overlay {

using detection::DetectionResult;
using detection::DetectorConfig;
using detection::Reason;
using detection::Result;
using detection::Status;

/// How the overlay image is drawn.
struct MANHOLE_OVERLAY_EXPORT OverlayOptions {
  int row_scale = 4;        ///< Each frame row becomes this many image rows (64 beams are flat otherwise), 1-16.
  int col_scale = 1;        ///< Each column becomes this many image columns, 1-16.
  bool legend = true;       ///< A strip at the bottom naming the colours.

  /// Empty when row_scale and col_scale are in [1, 16], else "member: why (value)".
  [[nodiscard]] std::string validate() const;
};

/// RGB colour used for a candidate outcome.
[[nodiscard]] MANHOLE_OVERLAY_EXPORT std::array<std::uint8_t, 3> reason_colour(Reason reason) noexcept;

/// PNG bytes of the overlay. `config` must be the one that produced `result` (its range mapping and
/// mask). Errors: invalid_config (options), invalid_frame (sizes disagree with the frame), size_mismatch
/// (config's occlusion mask has another size than the frame), io_error (the encoder or OpenCV failed).
/// Candidates without kept pixels are drawn as their pixel bounds.
[[nodiscard]] MANHOLE_OVERLAY_EXPORT Result<std::string> encode_overlay_png(const sensor::Frame& frame, const DetectionResult& result,
                                                     const DetectorConfig& config, const OverlayOptions& options = {});

}  // namespace manhole::overlay
