#include "app_util.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <ctime>
#include <fstream>
#include <stdexcept>

namespace tendril::app::detail {

std::string shortest(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  f.close();
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

bool is_angle_coordinate(const std::string& n) {
  return n.ends_with(".theta") || n.ends_with(".delta") || n.ends_with(".gamma");
}

bool check_passes(const std::string& op, double v, double limit) {
  if (!std::isfinite(v)) return false;
  if (op == "<=") return v <= limit;
  if (op == ">=") return v >= limit;
  if (op == "<") return v < limit;
  if (op == ">") return v > limit;
  if (op == "==") return v == limit;
  return false;
}

ReportLink segment_link(const model::Stage& stage) {
  ReportLink l;
  l.name = stage.name;
  const model::SegmentParams& s = stage.segment;
  const double r = s.passive ? 2.0 * s.primary.od : s.pitch_radius + s.secondary.od;
  l.radius = std::max(r, 1e-4);
  l.disk_radius = 0.0;
  return l;
}

}  // namespace tendril::app::detail
