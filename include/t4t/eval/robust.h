#pragma once
// The corruption benchmark's figures (`t4t robust`, `t4t eval --corrupt`): the clean score, one score
// per corruption and severity (t4t/data/corrupt.h), and what is derived from them in the manner of
// ImageNet-C / Cityscapes-C: the mean per corruption over its severities, the mean per severity over
// the corruptions, the suite mean, and the mean relative robustness (corrupted / clean mIoU, averaged
// over every corruption and severity scored). A table (Markdown), JSON and a plot.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "t4t/core/fs.h"
#include "t4t/data/corrupt.h"

namespace t4t {

struct CorruptionScore {
  Corruption corruption;
  double miou = 0;            // 0..1
  double pixel_accuracy = 0;  // 0..1
};

struct RobustnessReport {
  std::optional<double> clean_miou, clean_pixel_accuracy;  // unset: not scored (no relative figures)
  std::vector<CorruptionScore> scores;

  // mIoU of `kind` averaged over its scored severities (nullopt: none scored).
  std::optional<double> corruption_mean(CorruptionKind kind) const;
  // mIoU at `severity` averaged over the corruptions scored at it (nullopt: none).
  std::optional<double> severity_mean(int severity) const;
  // mIoU averaged over every score (nullopt: none).
  std::optional<double> suite_mean() const;
  // corrupted / clean mIoU averaged over every score (nullopt: no clean score or none, or clean 0).
  std::optional<double> mean_relative() const;
  // The lowest corrupted / clean ratio among the scores at `severity`, with its corruption.
  std::optional<CorruptionScore> worst_at(int severity) const;
};

// Markdown: one row per corruption (mIoU % at severities 1..5, its mean, its mean relative to clean),
// then the per-severity means, the suite mean and the mean relative robustness.
std::string robustness_table_markdown(const RobustnessReport& report, const std::string& title = "");

// {"clean": {"mIoU", "pixel_accuracy"}, "scores": [{"corruption", "name", "severity", "mIoU",
//  "pixel_accuracy", "relative"}], "per_corruption": {...}, "per_severity": {...}, "suite_mean",
//  "mean_relative", "worst_at_severity_3"} plus `extra`'s keys. Values 0..1; absent figures are null.
nlohmann::json robustness_json(const RobustnessReport& report, const nlohmann::json& extra = nlohmann::json::object());

// mIoU (%) against severity (0 = clean) per corruption, one panel per group (noise, blur, weather,
// digital), written atomically as PNG. Throws t4t::Error naming the file when it cannot be written.
void write_robustness_plot(const fs::path& path, const RobustnessReport& report, const std::string& title = "");

}  // namespace t4t
