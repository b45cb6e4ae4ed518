// A small SVG line-plot writer (no plotting dependency): panels stacked vertically, one curve
// each, sharing the x axis; each panel labels its axis with the quantity and unit and its range.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace reservoir {

struct PlotPanel {
  std::string label;  // "rate (m^3/d)"
  std::vector<double> y;
};

void write_svg_plot(const std::filesystem::path& path, const std::string& title, const std::string& x_label,
                    const std::vector<double>& x, const std::vector<PlotPanel>& panels);

}  // namespace reservoir
