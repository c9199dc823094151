// The corruption benchmark's figures (t4t/eval/robust.h): per corruption, per severity, the suite mean,
// the mean relative robustness, the worst at severity 3; the table, JSON and plot.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "t4t/core/fs.h"
#include "t4t/eval/robust.h"
#include "test_util.h"

using namespace t4t;

namespace {
RobustnessReport sample_report() {
  RobustnessReport r;
  r.clean_miou = 0.8;
  r.clean_pixel_accuracy = 0.95;
  // jpeg: 0.7 0.6 0.5 (severities 1-3); fog 0.8 0.4 at severities 1 and 3
  r.scores = {{{CorruptionKind::jpeg, 1}, 0.7, 0.9}, {{CorruptionKind::jpeg, 2}, 0.6, 0.9},
              {{CorruptionKind::jpeg, 3}, 0.5, 0.9}, {{CorruptionKind::fog, 1}, 0.8, 0.9},
              {{CorruptionKind::fog, 3}, 0.4, 0.8}};
  return r;
}
}  // namespace

TEST(RobustTest, MeansPerCorruptionPerSeverityAndRelative) {
  const RobustnessReport r = sample_report();
  EXPECT_DOUBLE_EQ(*r.corruption_mean(CorruptionKind::jpeg), 0.6);
  EXPECT_DOUBLE_EQ(*r.corruption_mean(CorruptionKind::fog), 0.6);
  EXPECT_FALSE(r.corruption_mean(CorruptionKind::glare));
  EXPECT_DOUBLE_EQ(*r.severity_mean(1), 0.75);
  EXPECT_DOUBLE_EQ(*r.severity_mean(3), 0.45);
  EXPECT_FALSE(r.severity_mean(5));
  EXPECT_DOUBLE_EQ(*r.suite_mean(), 0.6);
  EXPECT_DOUBLE_EQ(*r.mean_relative(), 0.75);
  EXPECT_EQ(r.worst_at(3)->corruption.kind, CorruptionKind::fog);
  RobustnessReport no_clean = r;
  no_clean.clean_miou.reset();
  EXPECT_FALSE(no_clean.mean_relative());
  EXPECT_FALSE(RobustnessReport{}.suite_mean());
}

TEST(RobustTest, TableJsonAndPlot) {
  const RobustnessReport r = sample_report();
  const std::string t = robustness_table_markdown(r, "title");
  EXPECT_NE(t.find("| jpeg | digital | 70.0 | 60.0 | 50.0 | - | - | 60.0 | 0.750 |"), std::string::npos) << t;
  EXPECT_NE(t.find("| fog | weather | 80.0 | - | 40.0 | - | - | 60.0 | 0.750 |"), std::string::npos) << t;
  EXPECT_NE(t.find("clean mIoU 80.00%"), std::string::npos) << t;
  EXPECT_NE(t.find("lowest at severity 3: fog 40.0% (0.500 of clean)"), std::string::npos) << t;
  EXPECT_EQ(t.find("glare"), std::string::npos);  // not scored: no row

  const nlohmann::json j = robustness_json(r, {{"split", "test"}});
  EXPECT_EQ(j["split"], "test");
  EXPECT_DOUBLE_EQ(j["clean"]["mIoU"].get<double>(), 0.8);
  EXPECT_EQ(j["scores"].size(), 5u);
  EXPECT_EQ(j["scores"][2]["name"], "jpeg:3");
  EXPECT_DOUBLE_EQ(j["scores"][2]["relative"].get<double>(), 0.625);
  EXPECT_DOUBLE_EQ(j["per_corruption"]["fog"]["mIoU"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(j["per_severity"]["3"]["relative"].get<double>(), 0.5625);
  EXPECT_DOUBLE_EQ(j["mean_relative"].get<double>(), 0.75);
  EXPECT_EQ(j["worst_at_severity_3"]["corruption"], "fog");

  TempDir dir;
  const fs::path png = dir.path() / "robust.png";
  write_robustness_plot(png, r, "demo");
  const cv::Mat img = cv::imread(png.string());
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 900);
  EXPECT_EQ(img.rows, 2 * 300);  // two groups scored (weather, digital): two panels
  // a path under a regular file cannot be written: an error naming it
  write_file_atomically(dir.path() / "file", "x");
  try {
    write_robustness_plot(dir.path() / "file" / "robust.png", r);
    ADD_FAILURE() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("robust.png"), std::string::npos) << e.what();
  }
}
