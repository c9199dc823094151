// The small-sensor camera model of the walks (t4t/sim/camera.h): auto exposure with lag, noise that
// grows in the dark, motion blur from the walker's speed and turning, MJPEG; deterministic by seed.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/sim/camera.h"
#include "t4t/sim/walk.h"
#include "test_util.h"

using namespace t4t;
using namespace t4t::sim;

namespace {
cv::Mat scene(int grey) {
  cv::Mat img(64, 80, CV_8UC3, cv::Scalar(grey, grey, grey));
  for (int x = 0; x < 80; x += 8) cv::line(img, {x, 0}, {x, 63}, cv::Scalar(std::min(255, grey * 2), grey, grey / 2), 2);
  return img;
}
double sharpness(const cv::Mat& img) {
  cv::Mat g, l;
  cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  cv::Laplacian(g, l, CV_32F);
  return cv::mean(cv::abs(l))[0];
}
double mean_grey(const cv::Mat& img) { return cv::mean(img.reshape(1))[0]; }
}  // namespace

TEST(CameraTest, AutoExposureLagsBehindAChangeOfLight) {
  CameraSensorOptions o;
  o.enabled = true;
  o.jpeg_quality = 0;
  CameraSensor cam(o);
  CameraFrameInfo info;
  for (int i = 0; i < 20; ++i) cam.capture(scene(120), 0, 0, 100, 0.1, &info);  // settled in a lit room
  const double lit_gain = info.gain;
  const double settled = mean_grey(cam.capture(scene(120), 0, 0, 100, 0.1, &info));
  // into a dark corridor: the first frame is dark, then the gain rises and the picture brightens
  const double first_dark = mean_grey(cam.capture(scene(30), 0, 0, 100, 0.1, &info));
  EXPECT_LT(first_dark, 0.6 * settled);
  EXPECT_LT(info.gain, 2 * lit_gain);
  double later = 0;
  for (int i = 0; i < 30; ++i) later = mean_grey(cam.capture(scene(30), 0, 0, 100, 0.1, &info));
  EXPECT_GT(later, 1.5 * first_dark);
  EXPECT_GT(info.gain, 4 * lit_gain);
}

TEST(CameraTest, NoiseGrowsInTheDarkAndBlurWithSpeed) {
  CameraSensorOptions o;
  o.enabled = true;
  o.jpeg_quality = 0;
  o.ae_time_s = 0;  // no lag: each frame exposed for itself
  auto noise_of = [&](int grey) {
    CameraSensor cam(o);
    cv::Mat flat(64, 64, CV_8UC3, cv::Scalar(grey, grey, grey));
    CameraFrameInfo info;
    const cv::Mat out = cam.capture(flat, 0, 0, 100, 0.1, &info);
    cv::Scalar m, s;
    cv::meanStdDev(out.reshape(1), m, s);
    return std::pair{s[0], info.analog_gain};
  };
  const auto [bright_noise, bright_gain] = noise_of(150);
  const auto [dark_noise, dark_gain] = noise_of(12);
  EXPECT_GT(dark_gain, 3 * bright_gain);  // 4: the exposure time took the rest of the gain 16
  EXPECT_GT(dark_noise, 2 * bright_noise);  // after the auto exposure brought both to the same brightness

  o.shot = o.read = 0;  // the blur alone
  CameraSensor still(o), walking(o), turning(o);
  CameraFrameInfo a, b, c;
  const cv::Mat s0 = still.capture(scene(40), 0, 0, 100, 0.1, &a);
  const cv::Mat s1 = walking.capture(scene(40), 1.3, 0, 100, 0.1, &b);
  const cv::Mat s2 = turning.capture(scene(40), 0, 1.5, 100, 0.1, &c);
  EXPECT_EQ(a.blur_px, 0);
  EXPECT_GT(b.blur_px, 1);
  EXPECT_GT(c.blur_px, 2);
  EXPECT_LT(sharpness(s2), 0.8 * sharpness(s0));
}

TEST(CameraTest, DeterministicBySeedAndCompressed) {
  CameraSensorOptions o;
  o.enabled = true;
  o.seed = 3;
  CameraSensor a(o), b(o);
  cv::Mat d;
  cv::absdiff(a.capture(scene(80), 1, 0.2, 100, 0.1), b.capture(scene(80), 1, 0.2, 100, 0.1), d);
  EXPECT_EQ(cv::countNonZero(d.reshape(1)), 0);
  o.seed = 4;
  CameraSensor c(o);
  cv::absdiff(a.capture(scene(80), 1, 0.2, 100, 0.1), c.capture(scene(80), 1, 0.2, 100, 0.1), d);
  EXPECT_GT(cv::countNonZero(d.reshape(1)), 0);
  o.jpeg_quality = 101;
  EXPECT_THROW(CameraSensor{o}, Error);
  EXPECT_THROW(CameraSensor(CameraSensorOptions{}).capture(cv::Mat(4, 4, CV_8UC1), 0, 0, 1, 0.1), Error);
}

TEST(CameraTest, WalksWithTheCameraDifferOnlyInTheirColourFrames) {
  TempDir dir;
  WalkOptions o;
  o.walks = 1;
  o.frames = 4;
  o.height = 48;
  o.width = 64;
  o.threads = 1;
  o.out = dir.path() / "clean";
  write_walks(o);
  o.out = dir.path() / "camera";
  o.camera.enabled = true;
  write_walks(o);
  const fs::path a = dir.path() / "clean" / "walk_000", b = dir.path() / "camera" / "walk_000";
  EXPECT_EQ(read_file(a / "gt" / "t" / "000002.png"), read_file(b / "gt" / "t" / "000002.png"));
  EXPECT_EQ(read_file(a / "depth.txt").size(), read_file(b / "depth.txt").size());
  const auto frames = nlohmann::json::parse(read_file(a / "walk.json"))["frame_list"];
  const std::string ts = walk_timestamp(frames[2]["seconds"].get<double>());
  EXPECT_NE(read_file(a / "rgb" / (ts + ".png")), read_file(b / "rgb" / (ts + ".png")));
  const auto j = nlohmann::json::parse(read_file(b / "walk.json"));
  ASSERT_TRUE(j.contains("camera"));
  EXPECT_EQ(j["camera"]["frames"].size(), 4u);
  EXPECT_FALSE(nlohmann::json::parse(read_file(a / "walk.json")).contains("camera"));
}
