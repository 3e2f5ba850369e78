// panorelight — the report's page builder (report.hpp): shared state and helpers of the
// section writers (report_html.cpp sections 1–3, report_sections.cpp 4–7, report_page.cpp the
// page). Internal to report*.cpp.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "panorelight/report/report.hpp"
#include "panorelight/report/report_data.hpp"

namespace pano {

struct ReportCtx {
  const ReportOptions& opt;
  std::string charts, img;  // report/charts, report/img
  std::string prefix;       // per-scene file prefix, "s0-"
  std::string h;            // the HTML being written
  int threads = 1;
};

// One data series of a chart: rows of numbers, optional per-row labels.
struct Series {
  std::string title;
  std::vector<std::vector<double>> rows;
  std::vector<std::string> labels;
};

std::string html_escape(const std::string& s);
std::string gq(const std::string& s);  // a gnuplot single-quoted string
std::string datablock(const std::string& name, const Series& s);
// Column 1 against column `col` of each series (style "lp", "p"); `labels` adds the row
// labels next to the points; `more` is appended to the plot command (", <function> ..."; e.g.
// floor_plot's line). Writes charts/<prefix><name>.svg; false when nothing to plot.
bool line_chart(const ReportCtx& c, const std::string& name, const std::vector<Series>& ss,
                const std::string& xl, const std::string& yl, int col, const std::string& extra,
                bool labels = false, const std::string& style = "lp", const std::string& more = "");
std::string img_tag(const std::string& rel, const std::string& alt,
                    const std::string& cls = "chart");
double p99_max_channel(const Image& im, const PixelMask& mask);

using json = nlohmann::ordered_json;
void section_k(ReportCtx& c, const OutData& d, json& sj);
void section_rd_speed(ReportCtx& c, const OutData& d, json& sj);
void section_grid(ReportCtx& c, const OutData& d, json& sj);
void section_stability(ReportCtx& c, const OutData& d, json& sj);
void section_recommend(ReportCtx& c, const OutData& d, json& sj);
void section_adaptive(ReportCtx& c, const OutData& d, json& sj);
// The sun-path frames (math/sun_path.hpp): per-frame errors, a strip and an animation
// (report_day.cpp); nothing when the bake has none.
void section_day(ReportCtx& c, const OutData& d, json& sj);
// Held-out point lights: the near-field model against the seed's (report_point.cpp).
void section_point_lights(ReportCtx& c, const OutData& d, json& sj);
void section_proxy(ReportCtx& c, const OutData& d, json& sj);  // report_proxy.cpp
// The floor (report_floor.cpp, floor.hpp): the main grid's (nullptr when none); its line as a
// plot clause for line_chart's `more` ("" when none), `what` one of srgb_psnr, psnr, ssim,
// rel_rmse, rmse, with the floors of the swept grids `grids` (specs) after it; the verdict (whether
// k, the basis or the grid is the limit) as JSON and as a paragraph; the floor section (report.json
// "floor" per grid and "floor_limit").
struct Budget;
const FloorEval* main_floor(const OutData& d);
std::string floor_plot(const OutData& d, const std::string& what,
                       const std::vector<std::string>& grids = {});
json floor_limit_json(const OutData& d, const Budget& b);
std::string floor_summary(const OutData& d, const Budget& b);
void section_floor(ReportCtx& c, const OutData& d, json& sj);
// A caution when the PSNR hardly moves over the k sweep (report_page.cpp); "" otherwise.
std::string flat_psnr_note(const OutData& d);

}  // namespace pano
