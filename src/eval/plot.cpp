#include "t4t/eval/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "t4t/core/error.h"
#include "t4t/core/image_io.h"
#include "t4t/eval/metrics.h"

namespace t4t {

namespace {
const cv::Scalar kColours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                               {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127}};  // BGR

// "Nice" tick positions covering [lo, hi].
std::vector<double> ticks(double lo, double hi, int target = 6) {
  const double span = hi - lo;
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * mag) {
      step = m * mag;
      break;
    }
  std::vector<double> out;
  for (double t = std::ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) out.push_back(std::abs(t) < step * 1e-9 ? 0 : t);
  return out;
}

std::string tick_text(double v) {
  char buf[32];
  const double a = std::abs(v);
  if (a != 0 && (a < 1e-3 || a >= 1e6))
    std::snprintf(buf, sizeof buf, "%.1e", v);
  else
    std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Text reading bottom to top (axis and column labels): drawn black on white, then rotated.
cv::Mat vertical_text(const std::string& text, int font, double scale) {
  const cv::Size sz = cv::getTextSize(text, font, scale, 1, nullptr);
  cv::Mat strip(sz.height + 8, sz.width + 4, CV_8UC3, cv::Scalar::all(255));
  cv::putText(strip, text, {2, sz.height + 2}, font, scale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::rotate(strip, strip, cv::ROTATE_90_COUNTERCLOCKWISE);
  return strip;
}

void draw_panel(cv::Mat& canvas, cv::Rect area, const PlotPanel& panel, const std::vector<const PlotSeries*>& series,
                const std::vector<cv::Scalar>& colours) {
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar black(0, 0, 0), grid(225, 225, 225);
  const cv::Rect plot(area.x + 80, area.y + 34, area.width - 110, area.height - 84);
  // data range
  double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
  for (const auto* s : series)
    for (size_t i = 0; i < s->x.size(); ++i)
      if (std::isfinite(s->x[i]) && std::isfinite(s->y[i])) {
        xmin = std::min(xmin, s->x[i]), xmax = std::max(xmax, s->x[i]);
        ymin = std::min(ymin, s->y[i]), ymax = std::max(ymax, s->y[i]);
      }
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  if (xmax - xmin < 1e-12) xmin -= 0.5, xmax += 0.5;
  if (ymax - ymin < 1e-12) ymin -= 0.5, ymax += 0.5;
  const double pad = 0.05 * (ymax - ymin);
  ymin -= pad, ymax += pad;
  auto px = [&](double x) { return plot.x + static_cast<int>(std::lround((x - xmin) / (xmax - xmin) * plot.width)); };
  auto py = [&](double y) {
    return plot.y + plot.height - static_cast<int>(std::lround((y - ymin) / (ymax - ymin) * plot.height));
  };
  // grid, ticks and their labels
  for (double t : ticks(xmin, xmax)) {
    const int x = px(t);
    cv::line(canvas, {x, plot.y}, {x, plot.y + plot.height}, grid, 1);
    const std::string s = tick_text(t);
    const cv::Size sz = cv::getTextSize(s, font, 0.4, 1, nullptr);
    cv::putText(canvas, s, {x - sz.width / 2, plot.y + plot.height + 16}, font, 0.4, black, 1, cv::LINE_AA);
  }
  for (double t : ticks(ymin, ymax)) {
    const int y = py(t);
    cv::line(canvas, {plot.x, y}, {plot.x + plot.width, y}, grid, 1);
    const std::string s = tick_text(t);
    const cv::Size sz = cv::getTextSize(s, font, 0.4, 1, nullptr);
    cv::putText(canvas, s, {plot.x - sz.width - 6, y + 4}, font, 0.4, black, 1, cv::LINE_AA);
  }
  cv::rectangle(canvas, plot, black, 1);
  // title and axis labels
  const cv::Size title_size = cv::getTextSize(panel.title, font, 0.6, 1, nullptr);
  cv::putText(canvas, panel.title, {area.x + (area.width - title_size.width) / 2, area.y + 22}, font, 0.6, black, 1,
              cv::LINE_AA);
  const cv::Size xl = cv::getTextSize(panel.x_label, font, 0.45, 1, nullptr);
  cv::putText(canvas, panel.x_label, {plot.x + (plot.width - xl.width) / 2, plot.y + plot.height + 38}, font, 0.45,
              black, 1, cv::LINE_AA);
  if (!panel.y_label.empty()) {
    const cv::Mat strip = vertical_text(panel.y_label, font, 0.45);
    const int x0 = area.x + 4, y0 = plot.y + (plot.height - strip.rows) / 2;
    const cv::Rect dst(x0, std::max(area.y, y0), strip.cols, std::min(strip.rows, area.height));
    if ((dst & cv::Rect(0, 0, canvas.cols, canvas.rows)) == dst) strip(cv::Rect(0, 0, dst.width, dst.height)).copyTo(canvas(dst));
  }
  // curves, clipped to the plot
  cv::Mat inner = canvas(plot);
  for (size_t k = 0; k < series.size(); ++k) {
    std::vector<cv::Point> pts;
    for (size_t i = 0; i < series[k]->x.size(); ++i)
      if (std::isfinite(series[k]->x[i]) && std::isfinite(series[k]->y[i]))
        pts.emplace_back(px(series[k]->x[i]) - plot.x, py(series[k]->y[i]) - plot.y);
    if (pts.size() == 1) cv::circle(inner, pts[0], 3, colours[k], cv::FILLED, cv::LINE_AA);
    if (pts.size() >= 2) cv::polylines(inner, pts, false, colours[k], 2, cv::LINE_AA);
    if (pts.size() <= 30)
      for (const auto& p : pts) cv::circle(inner, p, 3, colours[k], cv::FILLED, cv::LINE_AA);
  }
  // legend, top right inside the plot
  int lw = 0;
  for (const auto* s : series) lw = std::max(lw, cv::getTextSize(s->label, font, 0.45, 1, nullptr).width);
  const cv::Rect legend(plot.x + plot.width - lw - 48, plot.y + 8, lw + 40, 8 + 20 * static_cast<int>(series.size()));
  if (!series.empty() && legend.x > plot.x) {
    cv::rectangle(canvas, legend, cv::Scalar::all(255), cv::FILLED);
    cv::rectangle(canvas, legend, cv::Scalar::all(160), 1);
    for (size_t k = 0; k < series.size(); ++k) {
      const int y = legend.y + 16 + 20 * static_cast<int>(k);
      cv::line(canvas, {legend.x + 6, y - 4}, {legend.x + 26, y - 4}, colours[k], 2, cv::LINE_AA);
      cv::putText(canvas, series[k]->label, {legend.x + 32, y}, font, 0.45, black, 1, cv::LINE_AA);
    }
  }
}
}  // namespace

void write_training_plot(const fs::path& path, const std::vector<PlotSeries>& series,
                         const std::vector<PlotPanel>& panels_in, int width, int panel_height) {
  check(width >= 200 && panel_height >= 150, "plot '" + path.string() + "': size too small");
  int num_panels = static_cast<int>(panels_in.size());
  for (const auto& s : series) {
    check(s.x.size() == s.y.size(), "plot '" + path.string() + "': series '" + s.label + "' has " +
                                        std::to_string(s.x.size()) + " x values but " + std::to_string(s.y.size()) +
                                        " y values");
    check(s.panel >= 0 && s.panel < 16, "plot '" + path.string() + "': series '" + s.label + "' has a bad panel index");
    num_panels = std::max(num_panels, s.panel + 1);
  }
  num_panels = std::max(num_panels, 1);
  std::vector<PlotPanel> panels = panels_in;
  while (static_cast<int>(panels.size()) < num_panels) {
    PlotPanel p;
    for (const auto& s : series)
      if (s.panel == static_cast<int>(panels.size())) {
        p.title = s.label;
        break;
      }
    panels.push_back(p);
  }
  cv::Mat canvas(panel_height * num_panels, width, CV_8UC3, cv::Scalar::all(255));
  size_t colour_index = 0;
  for (int p = 0; p < num_panels; ++p) {
    std::vector<const PlotSeries*> mine;
    std::vector<cv::Scalar> colours;
    for (const auto& s : series)
      if (s.panel == p) {
        mine.push_back(&s);
        colours.push_back(kColours[colour_index++ % (sizeof kColours / sizeof kColours[0])]);
      }
    draw_panel(canvas, cv::Rect(0, p * panel_height, width, panel_height), panels[p], mine, colours);
  }
  write_image(path, canvas);
}

void write_training_plot(const fs::path& path, const std::vector<double>& loss_iterations,
                         const std::vector<double>& loss, const std::vector<double>& miou_epochs,
                         const std::vector<double>& miou) {
  write_training_plot(path, {{"train loss", loss_iterations, loss, 0}, {"val mIoU", miou_epochs, miou, 1}},
                      {{"training loss", "iteration", "loss"}, {"validation mIoU", "epoch", "mIoU"}});
}

void write_confusion_plot(const fs::path& path, const ConfusionMatrix& matrix,
                          const std::vector<std::string>& class_names, const std::string& title) {
  const int n = matrix.num_classes();
  check(class_names.empty() || static_cast<int>(class_names.size()) == n,
        "confusion plot '" + path.string() + "': " + std::to_string(class_names.size()) + " class names for " +
            std::to_string(n) + " classes");
  std::vector<std::string> names(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) names[i] = class_names.empty() ? "class " + std::to_string(i) : class_names[i];
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double name_scale = 0.45, cell_scale = n > 24 ? 0.3 : 0.38;
  const int cell = n > 24 ? 30 : 44;
  int name_width = 0;
  for (const auto& s : names) name_width = std::max(name_width, cv::getTextSize(s, font, name_scale, 1, nullptr).width);
  const int left = name_width + 70, top = name_width + 70, right = 20, bottom = 20;
  const int title_width = title.empty() ? 0 : cv::getTextSize(title, font, 0.55, 1, nullptr).width + 16;
  const int width = std::max({left + n * cell + right, 360, title_width}), height = top + n * cell + bottom;
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar::all(255));
  const cv::Scalar black(0, 0, 0);
  const std::vector<int64_t> rows = matrix.label_counts();
  for (int r = 0; r < n; ++r) {
    if (rows[r] == 0) continue;  // absent class: no shares to show
    for (int c = 0; c < n; ++c) {
      const cv::Rect box(left + c * cell, top + r * cell, cell, cell);
      const double share = static_cast<double>(matrix.count(r, c)) / static_cast<double>(rows[r]);
      // white (0%) to dark blue (100%), square-root scaled so that the small confusions show
      const double t = std::sqrt(std::clamp(share, 0.0, 1.0));
      const cv::Scalar colour(255 - t * (255 - 120), 255 - t * (255 - 40), 255 - t * (255 - 10));
      cv::rectangle(canvas, box, colour, cv::FILLED);
      if (share >= 0.0005) {
        char buf[16];
        std::snprintf(buf, sizeof buf, share >= 0.995 ? "%.0f" : "%.1f", 100.0 * share);
        const cv::Size sz = cv::getTextSize(buf, font, cell_scale, 1, nullptr);
        cv::putText(canvas, buf, {box.x + (cell - sz.width) / 2, box.y + (cell + sz.height) / 2}, font, cell_scale,
                    t > 0.6 ? cv::Scalar::all(255) : black, 1, cv::LINE_AA);
      }
    }
  }
  for (int i = 0; i <= n; ++i) {  // cell borders
    cv::line(canvas, {left, top + i * cell}, {left + n * cell, top + i * cell}, cv::Scalar::all(200), 1);
    cv::line(canvas, {left + i * cell, top}, {left + i * cell, top + n * cell}, cv::Scalar::all(200), 1);
  }
  for (int i = 0; i < n; ++i) {
    const cv::Size sz = cv::getTextSize(names[i], font, name_scale, 1, nullptr);
    // row names, right-aligned beside the rows
    cv::putText(canvas, names[i], {left - sz.width - 8, top + i * cell + (cell + sz.height) / 2}, font, name_scale,
                black, 1, cv::LINE_AA);
    // column names, vertical above the columns
    const cv::Mat strip = vertical_text(names[i], font, name_scale);
    const cv::Rect dst(left + i * cell + (cell - strip.cols) / 2, top - strip.rows - 8, strip.cols, strip.rows);
    if ((dst & cv::Rect(0, 0, canvas.cols, canvas.rows)) == dst) strip.copyTo(canvas(dst));
  }
  cv::putText(canvas, "labelled", {8, top - 8}, font, name_scale, cv::Scalar::all(90), 1, cv::LINE_AA);
  cv::putText(canvas, "predicted", {left, top - name_width - 30}, font, name_scale, cv::Scalar::all(90), 1, cv::LINE_AA);
  if (!title.empty()) cv::putText(canvas, title, {8, 22}, font, 0.55, black, 1, cv::LINE_AA);
  write_image(path, canvas);
}

}  // namespace t4t
