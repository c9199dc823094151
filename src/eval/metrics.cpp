#include "t4t/eval/metrics.h"

#include <cstdio>

#include "t4t/core/error.h"

namespace t4t {

ConfusionMatrix::ConfusionMatrix(int num_classes) : num_classes_(num_classes) {
  check(num_classes > 0, "confusion matrix needs at least one class, got " + std::to_string(num_classes));
  counts_.assign(static_cast<size_t>(num_classes) * num_classes, 0);
}

void ConfusionMatrix::reset() { std::fill(counts_.begin(), counts_.end(), 0); }

namespace {
[[noreturn]] void bad_id(const char* kind, long long value, int n, const std::string& what) {
  throw Error(std::string(kind) + " id " + std::to_string(value) + (what.empty() ? "" : " in '" + what + "'") +
              " is outside 0.." + std::to_string(n - 1));
}

template <typename P, typename L>
void accumulate(const cv::Mat& pred, const cv::Mat& label, int ignore, int n, std::vector<int64_t>& counts,
                const std::string& what) {
  for (int y = 0; y < pred.rows; ++y) {
    const P* p = pred.ptr<P>(y);
    const L* l = label.ptr<L>(y);
    for (int x = 0; x < pred.cols; ++x) {
      const int lv = static_cast<int>(l[x]);
      if (lv == ignore) continue;
      if (lv < 0 || lv >= n) bad_id("label", lv, n, what);
      const int pv = static_cast<int>(p[x]);
      if (pv < 0 || pv >= n) bad_id("predicted class", pv, n, what);
      ++counts[static_cast<size_t>(lv) * n + pv];
    }
  }
}

template <typename P>
void accumulate_label(const cv::Mat& pred, const cv::Mat& label, int n, std::vector<int64_t>& counts,
                      const std::string& what) {
  if (label.type() == CV_32SC1)
    accumulate<P, int32_t>(pred, label, -1, n, counts, what);
  else if (label.type() == CV_8UC1)
    accumulate<P, uint8_t>(pred, label, 255, n, counts, what);
  else
    throw Error("labels must be CV_32S (-1 = ignore) or CV_8U (255 = ignore)" + (what.empty() ? "" : " ('" + what + "')"));
}
}  // namespace

void ConfusionMatrix::add(const cv::Mat& prediction, const cv::Mat& label, const std::string& what) {
  check(prediction.size() == label.size(),
        "prediction is " + std::to_string(prediction.cols) + "x" + std::to_string(prediction.rows) + " but label is " +
            std::to_string(label.cols) + "x" + std::to_string(label.rows) + (what.empty() ? "" : " ('" + what + "')"));
  switch (prediction.type()) {
    case CV_8UC1: accumulate_label<uint8_t>(prediction, label, num_classes_, counts_, what); break;
    case CV_16UC1: accumulate_label<uint16_t>(prediction, label, num_classes_, counts_, what); break;
    case CV_32SC1: accumulate_label<int32_t>(prediction, label, num_classes_, counts_, what); break;
    default: throw Error("predictions must be one-channel CV_8U, CV_16U or CV_32S class ids");
  }
}

void ConfusionMatrix::add(const int64_t* prediction, const int64_t* label, size_t n, const std::string& what) {
  for (size_t i = 0; i < n; ++i) {
    const int64_t lv = label[i];
    if (lv < 0) continue;
    if (lv >= num_classes_) bad_id("label", lv, num_classes_, what);
    const int64_t pv = prediction[i];
    if (pv < 0 || pv >= num_classes_) bad_id("predicted class", pv, num_classes_, what);
    ++counts_[static_cast<size_t>(lv) * num_classes_ + static_cast<size_t>(pv)];
  }
}

void ConfusionMatrix::merge(const ConfusionMatrix& other) {
  check(other.num_classes_ == num_classes_, "cannot merge a confusion matrix of " + std::to_string(other.num_classes_) +
                                                " classes into one of " + std::to_string(num_classes_));
  for (size_t i = 0; i < counts_.size(); ++i) counts_[i] += other.counts_[i];
}

std::vector<int64_t> ConfusionMatrix::intersection() const {
  std::vector<int64_t> out(num_classes_);
  for (int c = 0; c < num_classes_; ++c) out[c] = count(c, c);
  return out;
}

std::vector<int64_t> ConfusionMatrix::label_counts() const {
  std::vector<int64_t> out(num_classes_, 0);
  for (int l = 0; l < num_classes_; ++l)
    for (int p = 0; p < num_classes_; ++p) out[l] += count(l, p);
  return out;
}

std::vector<int64_t> ConfusionMatrix::union_counts() const {
  std::vector<int64_t> out = label_counts();
  for (int p = 0; p < num_classes_; ++p) {
    for (int l = 0; l < num_classes_; ++l) out[p] += count(l, p);  // predicted as p
    out[p] -= count(p, p);
  }
  return out;
}

int64_t ConfusionMatrix::labelled_pixels() const {
  int64_t s = 0;
  for (int64_t v : counts_) s += v;
  return s;
}

int64_t ConfusionMatrix::correct_pixels() const {
  int64_t s = 0;
  for (int c = 0; c < num_classes_; ++c) s += count(c, c);
  return s;
}

std::vector<double> ConfusionMatrix::iou() const {
  const auto inter = intersection(), uni = union_counts();
  std::vector<double> out(num_classes_, 0.0);
  for (int c = 0; c < num_classes_; ++c) out[c] = uni[c] > 0 ? static_cast<double>(inter[c]) / uni[c] : 0.0;
  return out;
}

double ConfusionMatrix::mean_iou() const {
  double s = 0;
  for (double v : iou()) s += v;
  return s / num_classes_;
}

double ConfusionMatrix::pixel_accuracy() const {
  const int64_t n = labelled_pixels();
  return n > 0 ? static_cast<double>(correct_pixels()) / n : 0.0;
}

std::vector<double> ConfusionMatrix::class_accuracy() const {
  const auto inter = intersection(), rows = label_counts();
  std::vector<double> out(num_classes_, 0.0);
  for (int c = 0; c < num_classes_; ++c) out[c] = rows[c] > 0 ? static_cast<double>(inter[c]) / rows[c] : 0.0;
  return out;
}

namespace {
std::string class_name(const std::vector<std::string>& names, int c) {
  return c < static_cast<int>(names.size()) ? names[c] : "class " + std::to_string(c);
}
std::string percent(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", 100.0 * v);
  return buf;
}
}  // namespace

std::string results_table_markdown(const ConfusionMatrix& m, const std::vector<std::string>& class_names,
                                   const std::string& title) {
  const auto iou = m.iou(), acc = m.class_accuracy();
  const auto pixels = m.label_counts();
  std::string out;
  if (!title.empty()) out += "### " + title + "\n\n";
  out += "| class | IoU (%) | accuracy (%) | labelled pixels |\n|---|---:|---:|---:|\n";
  for (int c = 0; c < m.num_classes(); ++c)
    out += "| " + class_name(class_names, c) + " | " + percent(iou[c]) + " | " + percent(acc[c]) + " | " +
           std::to_string(pixels[c]) + " |\n";
  out += "| **mean** | **" + percent(m.mean_iou()) + "** | " + percent(m.pixel_accuracy()) + " (pixel acc.) | " +
         std::to_string(m.labelled_pixels()) + " |\n";
  return out;
}

nlohmann::json results_json(const ConfusionMatrix& m, const std::vector<std::string>& class_names,
                            const nlohmann::json& extra) {
  nlohmann::json j = extra.is_object() ? extra : nlohmann::json::object();
  j["num_classes"] = m.num_classes();
  j["mIoU"] = m.mean_iou();
  j["pixel_accuracy"] = m.pixel_accuracy();
  j["labelled_pixels"] = m.labelled_pixels();
  const auto iou = m.iou(), acc = m.class_accuracy();
  const auto inter = m.intersection(), uni = m.union_counts(), pixels = m.label_counts();
  nlohmann::json classes = nlohmann::json::array();
  for (int c = 0; c < m.num_classes(); ++c)
    classes.push_back({{"name", class_name(class_names, c)},
                       {"iou", iou[c]},
                       {"accuracy", acc[c]},
                       {"intersection", inter[c]},
                       {"union", uni[c]},
                       {"pixels", pixels[c]}});
  j["classes"] = classes;
  nlohmann::json rows = nlohmann::json::array();
  for (int l = 0; l < m.num_classes(); ++l) {
    nlohmann::json row = nlohmann::json::array();
    for (int p = 0; p < m.num_classes(); ++p) row.push_back(m.count(l, p));
    rows.push_back(row);
  }
  j["confusion_matrix"] = rows;
  return j;
}

ConfusionMatrix confusion_matrix_from_json(const nlohmann::json& results) {
  check(results.is_object() && results.contains("confusion_matrix") && results["confusion_matrix"].is_array(),
        "results JSON has no confusion_matrix");
  const auto& rows = results["confusion_matrix"];
  const int n = static_cast<int>(rows.size());
  ConfusionMatrix m(n);
  for (int l = 0; l < n; ++l) {
    check(rows[l].is_array() && static_cast<int>(rows[l].size()) == n, "results JSON: confusion_matrix is not square");
    for (int p = 0; p < n; ++p) {
      check(rows[l][p].is_number_integer() && rows[l][p].get<int64_t>() >= 0,
            "results JSON: confusion_matrix entries must be counts");
      m.counts()[static_cast<size_t>(l) * n + p] = rows[l][p].get<int64_t>();
    }
  }
  return m;
}

}  // namespace t4t
