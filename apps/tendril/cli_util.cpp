#include "cli_util.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <ostream>
#include <regex>
#include <sstream>

#include "tendril/model/loader.hpp"

namespace tendril::cli {
namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\n\r");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t\n\r");
  return s.substr(first, last - first + 1);
}

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += sep;
    out += items[i];
  }
  return out;
}

bool looks_numeric(const std::string& s) {
  static const std::regex kNumber(R"(^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^[-+]?(nan|inf)$)");
  return std::regex_match(s, kNumber);
}

}  // namespace

std::string error_line(const std::exception& e, const std::string& fallback_where) {
  if (const auto* arg = dynamic_cast<const ArgError*>(&e)) {
    return one_line(arg->what()) + " (" + arg->where() + ")";
  }
  const std::string message = one_line(e.what());
  if (dynamic_cast<const InputError*>(&e) != nullptr) {
    static const std::regex kLocated(R"(^(\S+?:\d+(?::\d+)?): (.+)$)");
    std::smatch m;
    if (std::regex_match(message, m, kLocated)) return m[2].str() + " (" + m[1].str() + ")";
  }
  return message + " (" + fallback_where + ")";
}

double parse_number(const std::string& text, const std::string& flag) {
  const std::string t = trim(text);
  if (t.empty()) throw ArgError(flag, "expected a number, got an empty value");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size()) throw ArgError(flag, "'" + t + "' is not a number");
  if (!std::isfinite(v)) throw ArgError(flag, "'" + t + "' is not a finite number");
  return v;
}

std::vector<double> parse_list(const std::string& text, const std::string& flag) {
  std::vector<double> values;
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, ',')) parts.push_back(part);
  if (!text.empty() && text.back() == ',') parts.emplace_back();
  if (parts.empty()) throw ArgError(flag, "expected comma-separated numbers, got an empty value");
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string t = trim(parts[i]);
    const std::string which = "element " + std::to_string(i + 1);
    if (t.empty()) throw ArgError(flag, which + " is empty");
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size()) throw ArgError(flag, which + " '" + t + "' is not a number");
    if (!std::isfinite(v)) {
      throw ArgError(flag, which + " '" + t + "' is not finite (NaN and infinity are rejected)");
    }
    values.push_back(v);
  }
  return values;
}

VecX parse_vector(const std::string& text, const std::string& flag, int expected,
                  const std::string& what) {
  const std::vector<double> values = parse_list(text, flag);
  if (static_cast<int>(values.size()) != expected) {
    throw ArgError(flag, "expected " + std::to_string(expected) + " values (" + what + "), got " +
                             std::to_string(values.size()));
  }
  return Eigen::Map<const VecX>(values.data(), static_cast<Eigen::Index>(values.size()));
}

bool is_angular_psi(const model::Robot& robot, int i) {
  for (const model::Stage& stage : robot.stages()) {
    if (i >= stage.psi_offset && i < stage.psi_offset + stage.psi_count) {
      return stage.type == model::StageType::kSegment || stage.type == model::StageType::kWristRoll;
    }
  }
  return false;
}

VecX parse_psi(const model::Robot& robot, const std::string& text, bool deg,
               const std::string& flag) {
  const std::string what =
      "one per configuration coordinate of " + robot.name() + ": " + join(robot.psi_names(), ", ");
  VecX psi = parse_vector(text, flag, robot.num_psi(), what);
  constexpr double kRadPerDeg = std::numbers::pi / 180.0;
  for (int i = 0; i < robot.num_psi(); ++i) {
    const bool angular = is_angular_psi(robot, i);
    const double scale = (deg && angular) ? kRadPerDeg : 1.0;
    const double lo = robot.psi_min()[i], hi = robot.psi_max()[i];
    const double v = psi[i] * scale;
    // Tolerate the rounding of a limit given in degrees.
    double tol = 1e-12;
    if (std::isfinite(lo)) tol = std::max(tol, 1e-12 * std::abs(lo));
    if (std::isfinite(hi)) tol = std::max(tol, 1e-12 * std::abs(hi));
    if (v < lo - tol || v > hi + tol) {
      const char* unit = angular ? (deg ? " deg" : " rad") : " m";
      throw ArgError(flag, "element " + std::to_string(i + 1) + " (" +
                               robot.psi_names()[static_cast<size_t>(i)] + " = " +
                               format_number(psi[i], 10) + unit + ") is outside its limits [" +
                               format_number(lo / scale, 10) + ", " +
                               format_number(hi / scale, 10) + "]" + unit);
    }
    psi[i] = std::clamp(v, lo, hi);
  }
  return psi;
}

model::Robot load_robot_arg(const std::string& name_or_path) {
  try {
    return model::resolve_robot(name_or_path);
  } catch (const ArgError&) { throw; } catch (const InputError& e) {
    static const std::regex kLocated(R"(^(\S+?:\d+(?::\d+)?): (.+)$)");
    const std::string message = one_line(e.what());
    if (std::regex_match(message, kLocated)) throw;
    throw ArgError("ROBOT argument '" + name_or_path + "'", message);
  }
}

Json number_json(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json vector_json(const Eigen::Ref<const VecX>& v) {
  Json out = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(number_json(v[i]));
  return out;
}

Json matrix_json(const Eigen::Ref<const MatX>& m) {
  Json out = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(number_json(m(r, c)));
    out.push_back(std::move(row));
  }
  return out;
}

Json pose_json(const Pose& X) { return Json{{"p", vector_json(X.p)}, {"R", matrix_json(X.R)}}; }

void print_json(std::ostream& out, const Json& j) {
  // nlohmann prints doubles in the shortest form that round-trips; non-finite values are
  // already null here (number_json), and dump() would print them as null too.
  out << j.dump(-1, ' ', false, Json::error_handler_t::replace) << '\n';
}

std::string format_number(double v, int digits) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0.0) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

Table::Table(std::vector<std::string> header) : header_(std::move(header)) {}

void Table::add_row(std::vector<std::string> cells) {
  cells.resize(header_.size());
  rows_.push_back(std::move(cells));
}

void Table::print(std::ostream& out, const std::string& indent) const {
  const size_t n = header_.size();
  std::vector<size_t> width(n, 0);
  std::vector<bool> numeric(n, true);
  for (size_t c = 0; c < n; ++c) {
    width[c] = header_[c].size();
    bool any = false;
    for (const auto& row : rows_) {
      width[c] = std::max(width[c], row[c].size());
      if (!row[c].empty()) {
        any = true;
        if (!looks_numeric(row[c])) numeric[c] = false;
      }
    }
    if (!any) numeric[c] = false;
  }
  auto print_row = [&](const std::vector<std::string>& cells) {
    std::string line = indent;
    for (size_t c = 0; c < n; ++c) {
      const std::string& cell = cells[c];
      const std::string pad(width[c] - cell.size(), ' ');
      if (c > 0) line += "  ";
      line += numeric[c] ? pad + cell : cell + (c + 1 < n ? pad : "");
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out << line << '\n';
  };
  print_row(header_);
  for (const auto& row : rows_) print_row(row);
}

void print_matrix(std::ostream& out, const Eigen::Ref<const MatX>& m,
                  const std::vector<std::string>& row_names,
                  const std::vector<std::string>& col_names, const std::string& indent) {
  std::vector<std::string> header{""};
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    const auto i = static_cast<size_t>(c);
    header.push_back(i < col_names.size() ? col_names[i] : std::to_string(c));
  }
  Table table(header);
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    const auto i = static_cast<size_t>(r);
    std::vector<std::string> row{i < row_names.size() ? row_names[i] : std::to_string(r)};
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(format_number(m(r, c)));
    table.add_row(std::move(row));
  }
  table.print(out, indent);
}

void print_metrics_and_checks(std::ostream& out, const std::map<std::string, double>& metrics,
                              const std::vector<app::CheckResult>& checks) {
  Table m({"METRIC", "VALUE"});
  for (const auto& [k, v] : metrics) m.add_row({k, format_number(v, 6)});
  m.print(out);
  if (checks.empty()) return;
  Table c({"CHECK", "OK", "VALUE", "LIMIT"});
  for (const app::CheckResult& r : checks) {
    c.add_row({r.name, r.ok ? "yes" : "NO", format_number(r.value, 6), format_number(r.limit, 6)});
  }
  out << "\n";
  c.print(out);
}

}  // namespace tendril::cli
