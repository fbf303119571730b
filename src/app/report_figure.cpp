// Static SVG figures of the report's plots: a clean line plot for papers.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "report_internal.hpp"
#include "tendril/app/report.hpp"

namespace tendril::app {
namespace {

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  bool empty() const { return !(lo <= hi); }
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

// Ticks at 1, 2 or 5 times a power of ten, about `target` of them, covering [lo, hi].
struct Ticks {
  double first = 0.0, step = 1.0;
  int count = 0;
  double value(int i) const { return first + step * i; }
};

Ticks nice_ticks(double lo, double hi, int target) {
  const double raw = (hi - lo) / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double nice = norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0;
  Ticks t;
  t.step = nice * mag;
  t.first = std::ceil(lo / t.step - 1e-9) * t.step;
  t.count = static_cast<int>(std::floor((hi - t.first) / t.step + 1e-9)) + 1;
  return t;
}

// Decimals that show a tick step exactly (0.25 -> 2, 5 -> 0).
int decimals_for(double step) {
  for (int d = 0; d < 10; ++d) {
    const double scaled = step * std::pow(10.0, d);
    if (std::abs(scaled - std::round(scaled)) < 1e-6 * std::max(1.0, scaled)) return d;
  }
  return 10;
}

std::string fixed(double v, int decimals) {
  if (std::abs(v) < 1e-12) v = 0.0;  // no "-0.00"
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string px(double v) { return fixed(v, 1); }

// A SI prefix for values of magnitude 10^e3 (e3 a multiple of 3), "" if none fits.
const char* si_prefix(int e3) {
  switch (e3) {
    case -9:
      return "n";
    case -6:
      return "\u00b5";
    case -3:
      return "m";
    case 3:
      return "k";
    case 6:
      return "M";
    case 9:
      return "G";
    default:
      return "";
  }
}

bool takes_prefix(const std::string& unit) {
  const std::string head = unit.substr(0, unit.find_first_of("/\u00b7*^ "));
  static const char* const kUnits[] = {"m", "N", "s", "rad", "Pa", "V", "A", "W", "J", "Hz", "g"};
  return std::any_of(std::begin(kUnits), std::end(kUnits),
                     [&](const char* u) { return head == u; });
}

// Estimated width of text in a sans-serif font (no font metrics in a static export).
double text_width(const std::string& s, double font_size) {
  double w = 0.0;
  for (unsigned char c : s) {
    if ((c & 0xC0) == 0x80) continue;  // UTF-8 continuation byte
    w += (c == 'i' || c == 'l' || c == '.' || c == ',' || c == ' ') ? 0.3
         : std::isupper(c) || c == 'm' || c == 'w'                  ? 0.72
                                                                    : 0.56;
  }
  return w * font_size;
}

// Indices of the points to draw: every point when there are few, else per pixel column the
// first, minimum, maximum and last point, in time order (the shape of the curve is kept).
std::vector<size_t> reduce(const std::vector<double>& t, const std::vector<double>& y, double t0,
                           double t1, int columns) {
  std::vector<size_t> keep;
  const size_t n = y.size();
  if (n <= static_cast<size_t>(4 * columns) || !(t1 > t0)) {
    keep.resize(n);
    for (size_t i = 0; i < n; ++i) keep[i] = i;
    return keep;
  }
  size_t i = 0;
  while (i < n) {
    if (!std::isfinite(y[i])) {
      keep.push_back(i++);
      continue;
    }
    const auto column = static_cast<long>((t[i] - t0) / (t1 - t0) * columns);
    size_t first = i, lo = i, hi = i, last = i;
    while (i < n && std::isfinite(y[i]) &&
           static_cast<long>((t[i] - t0) / (t1 - t0) * columns) == column) {
      if (y[i] < y[lo]) lo = i;
      if (y[i] > y[hi]) hi = i;
      last = i++;
    }
    size_t pts[4] = {first, std::min(lo, hi), std::max(lo, hi), last};
    for (int k = 0; k < 4; ++k)
      if (keep.empty() || keep.back() != pts[k]) keep.push_back(pts[k]);
  }
  return keep;
}

}  // namespace

std::string figure_svg(const ReportPlot& plot, const std::vector<ReportEvent>& events,
                       const FigureOptions& options) {
  const double W = options.width, H = options.height, fs = options.font_size;
  const std::string font = "DejaVu Sans, Helvetica, Arial, sans-serif";

  // Legend entries laid out in rows under the title.
  struct Entry {
    double x, y;
    std::string text;
  };
  std::vector<Entry> legend;
  const double legend_top = 14 + 1.2 * fs + 1.5 * fs;  // title line, then a gap
  double lx = 64, ly = legend_top;
  for (const ReportSeries& s : plot.series) {
    const double w = 26 + text_width(s.name, fs) + 18;
    if (lx + w > W - 16 && lx > 64) {
      lx = 64;
      ly += 1.5 * fs;
    }
    legend.push_back({lx, ly, s.name});
    lx += w;
  }
  const double top = (plot.series.empty() ? legend_top : ly + 0.6 * fs) + 10;
  const double left = 78, right = W - 20, bottom = H - 50;
  const double plot_w = right - left, plot_h = bottom - top;

  Range tr, yr;
  for (double t : plot.time) tr.add(t);
  for (const ReportSeries& s : plot.series)
    for (double v : s.values) yr.add(v);
  if (tr.empty()) tr = {0.0, 1.0};
  if (!(tr.hi > tr.lo)) tr.hi = tr.lo + 1.0;
  if (yr.empty()) yr = {0.0, 1.0};
  if (!(yr.hi > yr.lo)) {
    const double pad = std::abs(yr.lo) > 0 ? 0.1 * std::abs(yr.lo) : 1.0;
    yr = {yr.lo - pad, yr.hi + pad};
  }
  const Ticks xt = nice_ticks(tr.lo, tr.hi, 8);
  // The y axis spans whole ticks, so the curves never touch the frame.
  Ticks yt = nice_ticks(yr.lo, yr.hi, 6);
  const double y0 = std::floor(yr.lo / yt.step + 1e-9) * yt.step;
  const double y1 = std::ceil(yr.hi / yt.step - 1e-9) * yt.step;
  yt.first = y0;
  yt.count = static_cast<int>(std::lround((y1 - y0) / yt.step)) + 1;
  const double t0 = tr.lo, t1 = tr.hi;
  auto X = [&](double t) { return left + (t - t0) / (t1 - t0) * plot_w; };
  auto Y = [&](double v) { return bottom - (v - y0) / (y1 - y0) * plot_h; };

  // The unit of the y axis, with an SI prefix or a power of ten for small or large values.
  std::string unit = plot.series.empty() ? "" : plot.series.front().unit;
  bool one_unit = true;
  for (const ReportSeries& s : plot.series) one_unit = one_unit && s.unit == unit;
  const double top_abs = std::max(std::abs(y0), std::abs(y1));
  int e3 = top_abs > 0 ? static_cast<int>(std::floor(std::log10(top_abs) / 3.0)) * 3 : 0;
  // Values from 0.1 to 9999 read fine as they are (0.8 rad, 250 N); smaller or larger ones get
  // an SI prefix or a power of ten (0.004 m -> 4 mm).
  if (e3 < -9 || e3 > 9 || (top_abs >= 0.1 && top_abs < 1e4)) e3 = 0;
  std::string y_unit;
  if (!one_unit) {
    std::string all;
    for (const ReportSeries& s : plot.series)
      if (all.find(s.unit) == std::string::npos) all += (all.empty() ? "" : ", ") + s.unit;
    y_unit = all;
    e3 = 0;
  } else if (e3 != 0 && !unit.empty() && takes_prefix(unit)) {
    y_unit = si_prefix(e3) + unit;
  } else if (e3 != 0) {
    y_unit = "\u00d710^" + std::to_string(e3) + (unit.empty() ? "" : " " + unit);
  } else {
    y_unit = unit;
  }
  const double y_scale = std::pow(10.0, -e3);
  std::string y_label = plot.y_label;
  if (!y_unit.empty()) y_label += (y_label.empty() ? "[" : " [") + y_unit + "]";

  std::string o;
  o.reserve(64 * 1024);
  o += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + px(W) + "\" height=\"" + px(H) +
       "\" viewBox=\"0 0 " + px(W) + " " + px(H) + "\" font-family=\"" + font + "\" font-size=\"" +
       px(fs) + "\">\n";
  o += "<title>" + detail::xml_escape(plot.title) + "</title>\n";
  o += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  o += "<defs><clipPath id=\"plot-area\"><rect x=\"" + px(left) + "\" y=\"" + px(top) +
       "\" width=\"" + px(plot_w) + "\" height=\"" + px(plot_h) + "\"/></clipPath></defs>\n";
  o += "<text x=\"" + px(left - 14) + "\" y=\"" + px(14 + fs) + "\" font-size=\"" + px(fs * 1.2) +
       "\" font-weight=\"bold\" fill=\"#1f2933\">" + detail::xml_escape(plot.title) + "</text>\n";

  // Grid and ticks.
  o += "<g stroke=\"#e4e7eb\" stroke-width=\"1\">\n";
  for (int i = 0; i < xt.count; ++i)
    o += "<line x1=\"" + px(X(xt.value(i))) + "\" y1=\"" + px(top) + "\" x2=\"" +
         px(X(xt.value(i))) + "\" y2=\"" + px(bottom) + "\"/>\n";
  for (int i = 0; i < yt.count; ++i)
    o += "<line x1=\"" + px(left) + "\" y1=\"" + px(Y(yt.value(i))) + "\" x2=\"" + px(right) +
         "\" y2=\"" + px(Y(yt.value(i))) + "\"/>\n";
  o += "</g>\n";
  o += "<rect x=\"" + px(left) + "\" y=\"" + px(top) + "\" width=\"" + px(plot_w) + "\" height=\"" +
       px(plot_h) + "\" fill=\"none\" stroke=\"#7b8794\" stroke-width=\"1\"/>\n";
  const int xd = decimals_for(xt.step);
  o += "<g fill=\"#3e4c59\" text-anchor=\"middle\" class=\"x-ticks\">\n";
  for (int i = 0; i < xt.count; ++i) {
    const double x = X(xt.value(i));
    o += "<line x1=\"" + px(x) + "\" y1=\"" + px(bottom) + "\" x2=\"" + px(x) + "\" y2=\"" +
         px(bottom + 5) + "\" stroke=\"#7b8794\"/>";
    o += "<text x=\"" + px(x) + "\" y=\"" + px(bottom + 7 + fs) + "\">" + fixed(xt.value(i), xd) +
         "</text>\n";
  }
  o += "</g>\n";
  const int yd = decimals_for(yt.step * y_scale);
  o += "<g fill=\"#3e4c59\" text-anchor=\"end\" class=\"y-ticks\">\n";
  for (int i = 0; i < yt.count; ++i) {
    const double y = Y(yt.value(i));
    o += "<line x1=\"" + px(left - 5) + "\" y1=\"" + px(y) + "\" x2=\"" + px(left) + "\" y2=\"" +
         px(y) + "\" stroke=\"#7b8794\"/>";
    o += "<text x=\"" + px(left - 8) + "\" y=\"" + px(y + 0.35 * fs) + "\">" +
         fixed(yt.value(i) * y_scale, yd) + "</text>\n";
  }
  o += "</g>\n";
  o += "<text x=\"" + px(left + plot_w / 2) + "\" y=\"" + px(H - 10) +
       "\" text-anchor=\"middle\" fill=\"#1f2933\">" +
       detail::xml_escape(plot.x_label.empty() ? std::string("time [s]") : plot.x_label) + "</text>\n";
  o += "<text transform=\"translate(" + px(18) + " " + px(top + plot_h / 2) +
       ") rotate(-90)\" text-anchor=\"middle\" fill=\"#1f2933\">" + detail::xml_escape(y_label) +
       "</text>\n";

  // Events: dashed lines, labels staggered so neighbours do not overlap.
  // Labels with a white halo, so they stay legible over the curves.
  o += "<g class=\"events\" font-size=\"" + px(fs * 0.85) +
       "\" fill=\"#52606d\" stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\" "
       "stroke-linejoin=\"round\">\n";
  double last_end = -1e9;
  int row = 0;
  for (const ReportEvent& e : events) {
    if (!(e.t >= t0 && e.t <= t1)) continue;
    const double x = X(e.t);
    o += "<line x1=\"" + px(x) + "\" y1=\"" + px(top) + "\" x2=\"" + px(x) + "\" y2=\"" +
         px(bottom) + "\" stroke=\"#9aa5b1\" stroke-width=\"1\" stroke-dasharray=\"4 3\"/>";
    const double w = text_width(e.label, fs * 0.85);
    row = x < last_end + 6 ? (row + 1) % 3 : 0;
    const bool flip = x + 4 + w > right;
    o += "<text x=\"" + px(flip ? x - 4 : x + 4) + "\" y=\"" + px(top + fs * (1.0 + 1.1 * row)) +
         "\"" + (flip ? " text-anchor=\"end\"" : "") + ">" + detail::xml_escape(e.label) +
         "</text>\n";
    last_end = std::max(last_end, flip ? x : x + 4 + w);
  }
  o += "</g>\n";

  // Curves.
  o += "<g clip-path=\"url(#plot-area)\" fill=\"none\" stroke-width=\"1.8\" "
       "stroke-linejoin=\"round\" stroke-linecap=\"round\">\n";
  for (size_t k = 0; k < plot.series.size(); ++k) {
    const ReportSeries& s = plot.series[k];
    const std::vector<size_t> idx =
        reduce(plot.time, s.values, t0, t1, static_cast<int>(std::ceil(plot_w)));
    std::string d, last;
    int run = 0;  // points of the current stretch between gaps
    // A sample with gaps on both sides is a zero-length segment, which the round caps draw as
    // a dot (a lone move-to draws nothing).
    auto end_run = [&] {
      if (run == 1) d += " L" + last;
      run = 0;
    };
    for (size_t i : idx) {
      const double v = s.values[i];
      if (!std::isfinite(v) || !std::isfinite(plot.time[i])) {
        end_run();
        continue;
      }
      last = px(X(plot.time[i])) + " " + px(Y(v));
      d += run > 0 ? " L" : (d.empty() ? "M" : " M");
      d += last;
      ++run;
    }
    end_run();
    o += "<path class=\"series\" data-name=\"" + detail::xml_escape(s.name) + "\" stroke=\"" +
         detail::series_colour(k) + "\" d=\"" + d + "\"/>\n";
  }
  o += "</g>\n";

  o += "<g class=\"legend\" fill=\"#1f2933\">\n";
  for (size_t k = 0; k < legend.size(); ++k) {
    const Entry& e = legend[k];
    o += "<line x1=\"" + px(e.x) + "\" y1=\"" + px(e.y - 0.35 * fs) + "\" x2=\"" + px(e.x + 20) +
         "\" y2=\"" + px(e.y - 0.35 * fs) + "\" stroke=\"" + detail::series_colour(k) +
         "\" stroke-width=\"2.5\"/>";
    o += "<text x=\"" + px(e.x + 26) + "\" y=\"" + px(e.y) + "\">" + detail::xml_escape(e.text) +
         "</text>\n";
  }
  o += "</g>\n</svg>\n";
  return o;
}

std::string figure_stem(const ReportPlot& plot) {
  const std::string& source = plot.id.empty() ? plot.title : plot.id;
  std::string stem;
  for (unsigned char c : source) {
    if (std::isalnum(c) || c == '_') {
      stem += static_cast<char>(std::tolower(c));
    } else if (!stem.empty() && stem.back() != '-') {
      stem += '-';
    }
  }
  while (!stem.empty() && stem.back() == '-') stem.pop_back();
  return stem.empty() ? "plot" : stem;
}

}  // namespace tendril::app
