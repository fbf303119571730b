#pragma once
// The report page bundle (JavaScript and CSS), compiled in from web/ by web/embed.cmake.

#include <string>

namespace tendril::app::detail {

const std::string& report_bundle_js();   ///< one IIFE script, ASCII
const std::string& report_bundle_css();  ///< one stylesheet, ASCII
bool report_bundle_full();               ///< false: the tables-only fallback

}  // namespace tendril::app::detail
