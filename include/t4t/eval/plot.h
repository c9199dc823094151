#pragma once
// PNG plots drawn with OpenCV, written atomically: line plots of training curves (loss per
// iteration, mIoU per epoch, ...) for the trainer to refresh after every epoch, and the confusion
// matrix of an evaluation (which classes are taken for which).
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

class ConfusionMatrix;

// The confusion matrix as a heat map: row = labelled class, column = predicted class, each cell the
// share of the row's labelled pixels (%, printed in the cell), rows of absent classes left blank;
// one class name per row and column (empty: "class i"); `title` above it (e.g. the split and mIoU).
// Throws t4t::Error naming the file when it cannot be written or the names do not fit the matrix.
void write_confusion_plot(const fs::path& path, const ConfusionMatrix& matrix,
                          const std::vector<std::string>& class_names, const std::string& title = "");

}  // namespace t4t
