#pragma once
// Helpers shared by the report writer and its figures (not installed).

#include <cstddef>
#include <string>
#include <string_view>

namespace tendril::app::detail {

/// Text escaped for XML and HTML content and attribute values (& < > " ').
std::string xml_escape(std::string_view text);

/// Colour of the k-th series of a plot, "#rrggbb" (the page uses the same palette).
const char* series_colour(std::size_t k);

}  // namespace tendril::app::detail
