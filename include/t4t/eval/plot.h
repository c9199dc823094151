#pragma once
// A PNG line plot of training curves (loss per iteration, mIoU per epoch, ...) drawn with OpenCV,
// written atomically, for the trainer to refresh after every epoch.
#include <string>
#include <vector>

#include "t4t/core/fs.h"

namespace t4t {

struct PlotSeries {
  std::string label;       // legend text, e.g. "train loss"
  std::vector<double> x;   // e.g. iterations or epochs
  std::vector<double> y;   // same length as x; non-finite values are skipped
  int panel = 0;           // which panel (stacked top to bottom) draws it
};

struct PlotPanel {
  std::string title;    // e.g. "loss"
  std::string x_label;  // e.g. "iteration"
  std::string y_label;  // e.g. "cross-entropy"
};

// Draws each panel (axes with ticks, labels, a legend) with its series and writes a PNG.
// `panels` empty: one panel per distinct series.panel, titled by the first series' label.
// Throws t4t::Error naming the file when it cannot be written or a series is malformed.
void write_training_plot(const fs::path& path, const std::vector<PlotSeries>& series,
                         const std::vector<PlotPanel>& panels = {}, int width = 900, int panel_height = 360);

// The usual pair: loss per iteration (top) and validation mIoU per epoch (bottom); more heads add
// more mIoU series with their own labels.
void write_training_plot(const fs::path& path, const std::vector<double>& loss_iterations,
                         const std::vector<double>& loss, const std::vector<double>& miou_epochs,
                         const std::vector<double>& miou);

}  // namespace t4t
