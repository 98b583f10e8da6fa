// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target for manhole::detection::parse_detector_config. Any bytes give a configuration or an
// error with a message, never a crash or an exception. A configuration that parses is valid, and
// to_yaml writes it as text that parses again to the same values: to_yaml of the two is the same text.

#include <manhole/detection/config_yaml.hpp>

#include "fuzz_check.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace det = manhole::detection;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto parsed = det::parse_detector_config(text, "<fuzz>");
  if (!parsed.ok()) {
    MANHOLE_FUZZ_CHECK(!parsed.message.empty());
    return 0;
  }
  MANHOLE_FUZZ_CHECK(parsed.value().validate().empty());
  MANHOLE_FUZZ_CHECK(parsed.value().occlusion_mask.empty());
  const std::string yaml = det::to_yaml(parsed.value());
  const auto again = det::parse_detector_config(yaml, "<to_yaml>");
  if (!again.ok()) std::fprintf(stderr, "to_yaml output does not parse: %s\n%s", again.message.c_str(), yaml.c_str());
  MANHOLE_FUZZ_CHECK(again.ok());
  MANHOLE_FUZZ_CHECK(det::to_yaml(again.value()) == yaml);
  // Parsing on top of a non-default base keeps the text's values: the same text over the parsed
  // configuration gives it again (every key the text sets is set once more, the rest stay).
  const auto over = det::parse_detector_config(text, "<fuzz>", parsed.value());
  MANHOLE_FUZZ_CHECK(over.ok());
  MANHOLE_FUZZ_CHECK(det::to_yaml(over.value()) == yaml);
  return 0;
}
