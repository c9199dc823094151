#pragma once
// Segmentation scores over a whole split, by the paper's convention (SegmenTron's SegmentationMetric):
// a confusion matrix of (label, prediction) on the labelled pixels; IoU_c = inter_c / union_c;
// mIoU = mean over ALL classes of the dataset (a class with an empty union counts as 0);
// pixel accuracy = correct / labelled pixels. Matrices from several workers or processes merge by
// adding their raw counts (counts() is contiguous for an all-reduce).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace t4t {

class ConfusionMatrix {
 public:
  explicit ConfusionMatrix(int num_classes);

  int num_classes() const { return num_classes_; }

  // Adds one prediction/label pair of the same size. prediction: CV_8U/CV_16U/CV_32S ids 0..N-1;
  // label: CV_32S (-1 = ignore) or CV_8U (255 = ignore). Ignored pixels are skipped; any other id
  // outside 0..N-1 is a t4t::Error (naming `what`, e.g. the image file, when given).
  void add(const cv::Mat& prediction, const cv::Mat& label, const std::string& what = "");
  // The same for raw buffers of `n` values (e.g. tensors' data): labels < 0 are ignored.
  void add(const int64_t* prediction, const int64_t* label, size_t n, const std::string& what = "");
  // Adds another matrix's counts (same number of classes).
  void merge(const ConfusionMatrix& other);
  void reset();

  // count(label, prediction): pixels of class `label` predicted as `prediction`.
  int64_t count(int label, int prediction) const { return counts_[static_cast<size_t>(label) * num_classes_ + prediction]; }
  // Row-major N x N counts, row = label, column = prediction; writable for an all-reduce.
  std::vector<int64_t>& counts() { return counts_; }
  const std::vector<int64_t>& counts() const { return counts_; }

  std::vector<int64_t> intersection() const;  // per class: diagonal
  std::vector<int64_t> union_counts() const;  // per class: row + column - diagonal
  std::vector<int64_t> label_counts() const;  // per class: row sums (labelled pixels of the class)
  int64_t labelled_pixels() const;
  int64_t correct_pixels() const;

  std::vector<double> iou() const;  // per class; 0 for an empty union
  double mean_iou() const;          // over all classes
  double pixel_accuracy() const;    // 0 when nothing is labelled
  // Per-class accuracy (recall): correct / labelled pixels of the class, 0 when the class is absent.
  std::vector<double> class_accuracy() const;

 private:
  int num_classes_;
  std::vector<int64_t> counts_;
};

// The per-class table of the paper: class | IoU (%) | accuracy (%) | labelled pixels, then the mean
// row with mIoU and pixel accuracy, in Markdown. `class_names` has one name per class (empty: "class i").
std::string results_table_markdown(const ConfusionMatrix& matrix, const std::vector<std::string>& class_names,
                                   const std::string& title = "");

// Scores as JSON: {"num_classes", "mIoU", "pixel_accuracy", "labelled_pixels", "classes": [{"name",
// "iou", "accuracy", "intersection", "union", "pixels"}...], "confusion_matrix": [[...]...]} plus the
// fields of `extra` (dataset, split, checkpoint, protocol...). Fractions in 0..1.
nlohmann::json results_json(const ConfusionMatrix& matrix, const std::vector<std::string>& class_names,
                            const nlohmann::json& extra = nlohmann::json::object());
// Reads the matrix back from results_json output (to merge results of separate runs).
ConfusionMatrix confusion_matrix_from_json(const nlohmann::json& results);

}  // namespace t4t
