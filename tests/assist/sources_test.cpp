// The sources on generated data: TUM RGB-D layout, colour/depth pairs, video, replay, the parser,
// and bad input.
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "replay_util.h"
#include "t4t/assist/source.h"
#include "t4t/core/error.h"

namespace t4t {
namespace {

using ::testing::HasSubstr;

cv::Mat colour(int w, int h, int v = 100) { return cv::Mat(h, w, CV_8UC3, cv::Scalar(v, v, v)); }
cv::Mat depth16(int w, int h, int raw) { return cv::Mat(h, w, CV_16UC1, cv::Scalar(raw)); }

TEST(AssistSources, ParsesSourceStrings) {
  EXPECT_EQ(parse_source_spec("camera:0").kind, "camera");
  EXPECT_EQ(parse_source_spec("tum:/data/fr1").arg, "/data/fr1");
  EXPECT_EQ(parse_source_spec("video:a:b.mp4").arg, "a:b.mp4");  // only the first colon splits
  EXPECT_EQ(parse_source_spec("replay:x").kind, "replay");
  EXPECT_EQ(parse_source_spec("realsense").kind, "realsense");
  EXPECT_THROW(parse_source_spec("webcam:0"), Error);
  EXPECT_THROW(parse_source_spec("camera:front"), Error);
  EXPECT_THROW(parse_source_spec("tum:"), Error);
  EXPECT_THROW(parse_source_spec("folder"), Error);
}

TEST(AssistSources, CameraThatDoesNotOpenIsAClearError) {
  try {
    open_source("camera:97", AssistSettings{});
    FAIL() << "camera 97 opened";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("camera 97 does not open"));
  }
  EXPECT_THROW(open_source("video:/nonexistent/clip.mp4", AssistSettings{}), Error);
  EXPECT_THROW(open_source("replay:/nonexistent", AssistSettings{}), Error);
  EXPECT_THROW(open_source("tum:/nonexistent", AssistSettings{}), Error);
}

TEST(AssistSources, TumLayoutAssociatesByTimestampAndScales5000) {
  TempDir dir;
  const auto& d = dir.path();
  std::filesystem::create_directories(d / "rgb");
  std::filesystem::create_directories(d / "depth");
  std::ofstream rgb(d / "rgb.txt"), dep(d / "depth.txt");
  rgb << "# colour images\n# file: 'generated'\n# timestamp filename\n";
  dep << "# depth maps\n# file: 'generated'\n# timestamp filename\n";
  for (int i = 0; i < 4; ++i) {
    const double t = 1305031102.0 + i * 0.1;
    const std::string c = "rgb/" + std::to_string(t) + ".png", z = "depth/" + std::to_string(t + 0.01) + ".png";
    cv::imwrite((d / c).string(), colour(32, 24));
    cv::imwrite((d / z).string(), depth16(32, 24, 5000 + 500 * i));  // 1.0, 1.1, ... metres
    rgb << std::to_string(t) << " " << c << "\n";
    if (i != 2) dep << std::to_string(t + 0.01) << " " << z << "\n";  // frame 2: no depth near it
  }
  rgb.close();
  dep.close();
  auto src = open_source("tum:" + d.string(), AssistSettings{});
  EXPECT_TRUE(src->has_depth());
  EXPECT_DOUBLE_EQ(src->depth_scale(), 5000);
  EXPECT_EQ(src->size(), 4);
  std::vector<Frame> frames;
  while (auto f = src->next()) frames.push_back(*f);
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_TRUE(frames[0].ok()) << frames[0].error;
  EXPECT_NEAR(frames[0].t, 1305031102.0, 1e-5);  // the source's own timestamps
  EXPECT_NEAR(frames[0].depth_m.at<float>(0, 0), 1.0, 1e-6);
  EXPECT_NEAR(frames[1].depth_m.at<float>(5, 5), 1.1, 1e-6);
  // no depth near frame 2: the frame keeps its colour (glass, path and objects still come from it)
  EXPECT_TRUE(frames[2].ok()) << frames[2].error;
  EXPECT_THAT(frames[2].depth_error, HasSubstr("no depth image within"));
  EXPECT_FALSE(frames[2].bgr.empty());
  EXPECT_TRUE(frames[2].depth_m.empty());
  EXPECT_TRUE(frames[3].ok());

  AssistSettings mm;
  mm.depth_scale = 1000;  // a setting overrides the layout's convention
  auto src2 = open_source("tum:" + d.string(), mm);
  EXPECT_NEAR(src2->next()->depth_m.at<float>(0, 0), 5.0, 1e-6);
}

TEST(AssistSources, TumBadIndexLineNamesFileAndLine) {
  TempDir dir;
  std::ofstream(dir.path() / "rgb.txt") << "# ok\n1.0 rgb/a.png\nnot-a-number rgb/b.png\n";
  std::ofstream(dir.path() / "depth.txt") << "";
  try {
    open_source("tum:" + dir.path().string(), AssistSettings{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("rgb.txt:3"));
  }
}

TEST(AssistSources, PairsFolderInBothLayouts) {
  TempDir dir;
  const auto& d = dir.path();
  std::filesystem::create_directories(d / "sub" / "color");
  std::filesystem::create_directories(d / "sub" / "depth");
  for (int i = 0; i < 3; ++i) {
    const std::string n = "f" + std::to_string(i);
    cv::imwrite((d / "sub" / "color" / (n + ".png")).string(), colour(20, 10));
    cv::imwrite((d / "sub" / "depth" / (n + ".png")).string(), depth16(i == 1 ? 21 : 20, 10, 1500));
    cv::imwrite((d / (n + "_color.png")).string(), colour(20, 10));
    cv::imwrite((d / (n + "_depth.png")).string(), depth16(20, 10, 800));
  }
  std::ofstream(d / "sub" / "frames.txt") << "f0 0.5\nf1 0.6\nf2 0.7\n";
  {
    auto src = open_source("pairs:" + (d / "sub").string(), AssistSettings{});
    EXPECT_TRUE(src->has_timestamps());
    auto f0 = src->next();
    ASSERT_TRUE(f0 && f0->ok()) << f0->error;
    EXPECT_NEAR(f0->t, 0.5, 1e-9);
    EXPECT_NEAR(f0->depth_m.at<float>(0, 0), 1.5, 1e-6);  // millimetres
    auto f1 = src->next();
    ASSERT_TRUE(f1);
    EXPECT_TRUE(f1->ok());  // depth 21x10 beside colour 20x10: the colour frame still counts
    EXPECT_THAT(f1->depth_error, HasSubstr("21x10"));
    EXPECT_TRUE(f1->depth_m.empty());
    EXPECT_TRUE(src->next()->ok());
    EXPECT_FALSE(src->next());
  }
  {
    AssistSettings s;
    s.source_fps = 4;
    auto src = open_source("pairs:" + d.string(), s);
    EXPECT_FALSE(src->has_timestamps());
    int n = 0;
    while (auto f = src->next()) {
      ASSERT_TRUE(f->ok()) << f->error;
      EXPECT_NEAR(f->t, n * 0.25, 1e-9);  // 1/fps apart
      EXPECT_NEAR(f->depth_m.at<float>(0, 0), 0.8, 1e-6);
      ++n;
    }
    EXPECT_EQ(n, 3);
  }
}

TEST(AssistSources, VideoIsColourOnly) {
  TempDir dir;
  const auto path = dir.path() / "clip.avi";
  {
    cv::VideoWriter w(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 5, cv::Size(32, 24));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 6; ++i) w.write(colour(32, 24, 40 * i));
  }
  auto src = open_source("video:" + path.string(), AssistSettings{});
  EXPECT_FALSE(src->has_depth());
  int n = 0;
  while (auto f = src->next()) {
    ASSERT_TRUE(f->ok());
    EXPECT_EQ(f->bgr.size(), cv::Size(32, 24));
    EXPECT_TRUE(f->depth_m.empty());
    EXPECT_NEAR(f->t, n / 5.0, 1e-6);
    ++n;
  }
  EXPECT_EQ(n, 6);
}

TEST(AssistSources, ReplayBadFramesCarryTheirErrorAndTheStreamGoesOn) {
  TempDir dir;
  testing::ReplayWriter w(dir.path());
  testing::Scene s(30, 20);
  w.add(s, 0.0);
  w.add(s, 0.1);
  w.add(s, 0.2);
  w.add_line("000077 0.3");  // listed, but no files: a missing frame
  w.add(s, 0.4);
  std::filesystem::remove(dir.path() / "g" / "000001.png");
  std::ofstream(dir.path() / "t" / "000002.png") << "\x89PNG\r\n\x1a\n garbage";  // corrupt
  auto src = open_source("replay:" + dir.path().string(), AssistSettings{});
  std::vector<Frame> f;
  while (auto x = src->next()) f.push_back(*x);
  ASSERT_EQ(f.size(), 5u);
  EXPECT_TRUE(f[0].ok());
  EXPECT_THAT(f[1].error, HasSubstr("000001.png"));
  EXPECT_THAT(f[2].error, HasSubstr("000002.png"));
  EXPECT_THAT(f[3].error, HasSubstr("000077"));
  EXPECT_FALSE(f[1].masks.has_value());
  EXPECT_TRUE(f[4].ok()) << f[4].error;
  EXPECT_EQ(f[4].name, "000003");
  EXPECT_THAT(f[4].error, ::testing::IsEmpty());
}

TEST(AssistSources, ReplayDepthOfAnotherSizeKeepsTheMasks) {
  TempDir dir;
  testing::ReplayWriter w(dir.path());
  w.add(testing::Scene(30, 20), 0.0);
  cv::imwrite((dir.path() / "depth" / "000000.png").string(), depth16(31, 20, 1000));
  auto f = open_source("replay:" + dir.path().string(), AssistSettings{})->next();
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->ok()) << f->error;
  EXPECT_TRUE(f->masks.has_value());
  EXPECT_TRUE(f->depth_m.empty());
  EXPECT_THAT(f->depth_error, HasSubstr("31x20"));
  EXPECT_THAT(f->depth_error, HasSubstr("30x20"));
}

TEST(AssistSources, ReplayMissingFramesListIsAnError) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "t");
  EXPECT_THROW(open_source("replay:" + dir.path().string(), AssistSettings{}), Error);
  std::ofstream(dir.path() / "frames.txt") << "000000 zero\n";
  std::filesystem::create_directories(dir.path() / "g");
  try {
    open_source("replay:" + dir.path().string(), AssistSettings{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("frames.txt:1"));
  }
}

}  // namespace
}  // namespace t4t
