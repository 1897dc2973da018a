// Frame ranges and file-name patterns, as oiiotool reads them (DESIGN §6).
//
// Ranges: "1-100", "1-100x2" (step), "1,5,9", and comma-separated mixtures ("1-10,20-30x5");
// negative frames are allowed ("-5-5"). Patterns in a path: each '#' is 4 digits (so "####" is
// 16 digits, as in oiiotool), each '@' is 1 digit, and printf-style "%0Nd" / "%d" is N digits.
#pragma once

#include <string>
#include <vector>

namespace facerelight::host {

/// Expands a frame-range expression; throws Error on a malformed one.
std::vector<int> parse_frame_range(const std::string& spec);

/// True if `s` contains a frame pattern (#, @ or %0Nd).
bool has_frame_pattern(const std::string& s);

/// `s` with every frame pattern replaced by `frame`, zero-padded to the pattern's width.
std::string substitute_frame(const std::string& s, int frame);

}  // namespace facerelight::host
