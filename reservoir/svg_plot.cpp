#include "svg_plot.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

namespace reservoir {
namespace {
std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}
}  // namespace

void write_svg_plot(const std::filesystem::path& path, const std::string& title, const std::string& x_label,
                    const std::vector<double>& x, const std::vector<PlotPanel>& panels) {
  const double width = 720, panel_h = 190, left = 90, right = 20, top = 40, gap = 40;
  const double height = top + panels.size() * (panel_h + gap) + 20;
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
  out << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"12\">\n",
                     width, height);
  out << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  out << fmt::format("<text x=\"{}\" y=\"22\" font-size=\"15\" text-anchor=\"middle\">{}</text>\n", width / 2, escape(title));
  if (x.empty()) {
    out << "</svg>\n";
    return;
  }
  const double x0 = x.front(), x1 = std::max(x.back(), x0 + 1e-300);
  for (size_t p = 0; p < panels.size(); ++p) {
    const auto& y = panels[p].y;
    const double oy = top + p * (panel_h + gap);
    double y0 = *std::min_element(y.begin(), y.end()), y1 = *std::max_element(y.begin(), y.end());
    if (y1 - y0 < 1e-12 * std::max(1.0, std::abs(y1))) {
      y0 -= 0.5 * std::max(1e-12, std::abs(y0));
      y1 += 0.5 * std::max(1e-12, std::abs(y1));
    }
    const double plot_w = width - left - right;
    auto px = [&](double v) { return left + (v - x0) / (x1 - x0) * plot_w; };
    auto py = [&](double v) { return oy + panel_h - (v - y0) / (y1 - y0) * panel_h; };
    out << fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#444\"/>\n", left, oy, plot_w,
                       panel_h);
    out << fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{:.4g}</text>\n", left - 6, oy + 10, y1);
    out << fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{:.4g}</text>\n", left - 6, oy + panel_h, y0);
    out << fmt::format("<text x=\"{}\" y=\"{}\" font-weight=\"bold\">{}</text>\n", left + 6, oy + 16, escape(panels[p].label));
    out << fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"start\">{:.4g}</text>\n", left, oy + panel_h + 14, x0);
    out << fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{:.4g}</text>\n", left + plot_w, oy + panel_h + 14, x1);
    out << fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", left + plot_w / 2, oy + panel_h + 14,
                       escape(x_label));
    out << "<polyline fill=\"none\" stroke=\"#1f5fa8\" stroke-width=\"1.6\" points=\"";
    for (size_t k = 0; k < x.size() && k < y.size(); ++k) out << fmt::format("{:.2f},{:.2f} ", px(x[k]), py(y[k]));
    out << "\"/>\n";
  }
  out << "</svg>\n";
}

}  // namespace reservoir
