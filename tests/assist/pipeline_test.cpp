// The whole loop on replay and camera-less sources: the JSON-lines event log, the view output,
// the timing summary, bad input, and a stand-in segmenter for sources without masks.
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "replay_util.h"
#include "t4t/assist/pipeline.h"
#include "t4t/core/error.h"
#include "t4t/core/fs.h"

namespace t4t {
namespace {

using testing::ReplayWriter;
using testing::Scene;
using ::testing::HasSubstr;

std::vector<nlohmann::json> read_jsonl(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<nlohmann::json> out;
  std::string line;
  while (std::getline(in, line)) out.push_back(nlohmann::json::parse(line));  // every line is JSON
  return out;
}

// A colour-only recording: `frames` mid-grey 48x36 frames at 10 fps (MJPEG). False when it cannot be written.
bool write_grey_clip(const std::filesystem::path& video, int frames) {
  cv::VideoWriter vw(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(48, 36));
  if (!vw.isOpened()) return false;
  for (int i = 0; i < frames; ++i) vw.write(cv::Mat(36, 48, CV_8UC3, cv::Scalar(80, 80, 80)));
  return true;
}

// A stand-in for the model: floor in the lower half, a glass door in the upper left quarter.
class FakeSegmenter : public FrameSegmenter {
 public:
  FrameSegmentation segment(const cv::Mat& bgr) override {
    ++calls;
    FrameSegmentation s;
    s.transparency = cv::Mat(bgr.size(), CV_8UC1, cv::Scalar(0));
    s.general = cv::Mat(bgr.size(), CV_8UC1, cv::Scalar(11));
    s.general(cv::Rect(0, bgr.rows / 2, bgr.cols, bgr.rows - bgr.rows / 2)).setTo(kGeneralFloor);
    return s;
  }
  void set_condition(const std::optional<ConditionOptions>& c) override { conditions.push_back(c); }
  int calls = 0;
  std::vector<std::optional<ConditionOptions>> conditions;  // as set mid-session
};

TEST(AssistPipeline, EventLogHasOneJsonLinePerMessageWithSourceTimes) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  w.add_span([](double t) { return Scene().depth_all(t < 10.95 ? 700 : 3000).floor_in_third(kLeft, 60); }, 10.0, 14.0);
  AssistSettings st = testing::cycle_settings();
  const auto events = dir.path() / "out" / "events.jsonl";
  const auto s = testing::run_replay(dir.path() / "seq", st, {}, events.string());
  ASSERT_TRUE(std::filesystem::exists(events));
  EXPECT_FALSE(std::filesystem::exists(events.string() + ".partial"));
  const auto lines = read_jsonl(events);
  int messages = 0, frames = 0;
  for (const auto& j : lines) {
    if (j.contains("function")) {
      ++messages;
      for (const char* k : {"t", "function", "channel", "text", "detail"}) EXPECT_TRUE(j.contains(k)) << j.dump();
      EXPECT_GE(j["t"].get<double>(), 10.0);  // the replay's own clock, not the wall clock
      const std::string ch = j["channel"];
      EXPECT_TRUE(ch == "vibration" || ch == "speech" || ch == "tone");
    } else if (j.contains("frame")) {
      ++frames;
      ASSERT_TRUE(j.contains("timing_ms")) << j.dump();
      for (const char* k : {"acquisition", "segmentation", "decision", "feedback"})
        EXPECT_GE(j["timing_ms"][k].get<double>(), 0.0);
    }
  }
  EXPECT_EQ(messages, static_cast<int>(s.messages.size()));
  EXPECT_EQ(frames, 40);
  ASSERT_TRUE(lines.back().contains("summary"));
  EXPECT_EQ(lines.back()["summary"]["frames"], 40);
  // the first message: the walkable "left" of [10, 12) after the obstacle warning of [10, 11)
  ASSERT_GE(s.messages.size(), 2u);
  EXPECT_EQ(s.messages[0].function, AssistFunction::obstacle);
  EXPECT_NEAR(s.messages[0].t, 11.0, 1e-6);
  const auto obstacle_line = std::find_if(lines.begin(), lines.end(), [](const nlohmann::json& j) {
    return j.contains("function") && j["function"] == "obstacle";
  });
  ASSERT_NE(obstacle_line, lines.end());
  EXPECT_EQ((*obstacle_line)["channel"], "vibration");
  // what became of it: a delivery line, the haptic log sink got the pattern
  const auto delivered = std::find_if(lines.begin(), lines.end(), [](const nlohmann::json& j) {
    return j.value("delivery", "") == "vibrated" && j.value("key", "") == "obstacle";
  });
  ASSERT_NE(delivered, lines.end());
  EXPECT_TRUE((*delivered)["output"].contains("pattern"));
  EXPECT_GE((*delivered)["latency_ms"].get<double>(), 0.0);
}

TEST(AssistPipeline, TimingSummaryStandsBesideThePaper) {
  TempDir dir;
  ReplayWriter w(dir.path());
  w.add_many(Scene(), 12);
  const auto s = testing::run_replay(dir.path(), testing::cycle_settings());
  EXPECT_EQ(s.frames, 12);
  EXPECT_EQ(s.frames_ok, 12);
  ASSERT_EQ(s.timing.size(), 6u);  // five stages and the assistance logic (decision + feedback + view)
  EXPECT_EQ(s.timing[0].stage, "acquisition");
  EXPECT_DOUBLE_EQ(s.timing[0].paper_ms, 0.14);
  EXPECT_DOUBLE_EQ(s.timing[1].paper_ms, 101.5);
  // the paper's 74.47 ms "assistance logic" is everything after the segmentation: decision +
  // feedback + view per frame, not the decision alone
  EXPECT_LT(s.timing[2].paper_ms, 0.0);
  ASSERT_EQ(s.timing.back().stage, "assistance logic");
  EXPECT_DOUBLE_EQ(s.timing.back().paper_ms, 74.47);
  EXPECT_GE(s.timing.back().mean_ms + 1e-9, s.timing[2].mean_ms + s.timing[3].mean_ms);
  EXPECT_NE(s.timing_table().find("| assistance logic |"), std::string::npos);
  EXPECT_GT(s.timing[0].mean_ms, 0.0);
  EXPECT_EQ(s.timing[1].mean_ms, 0.0);  // replay: no network
  EXPECT_LT(s.timing[2].mean_ms, 5.0);
  const std::string table = s.timing_table();
  EXPECT_THAT(table, HasSubstr("| decision |"));
  EXPECT_THAT(table, HasSubstr("74.47"));
  EXPECT_EQ(s.to_json()["frames_ok"], 12);
}

TEST(AssistPipeline, ViewGoesToAPngFolder) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  Scene sc(60, 40);
  sc.floor_everywhere(20).trans(cv::Rect(0, 0, 20, 20), kTransGlassDoor).depth(cv::Rect(40, 0, 20, 20), 500).depth(
      cv::Rect(20, 0, 20, 20), 0);
  w.add_many(sc, 5);
  std::filesystem::create_directories(dir.path() / "seq" / "rgb");
  for (int i = 0; i < 5; ++i) {
    char n[16];
    std::snprintf(n, sizeof n, "%06d.png", i);
    cv::imwrite((dir.path() / "seq" / "rgb" / n).string(), cv::Mat(40, 60, CV_8UC3, cv::Scalar(90, 120, 150)));
  }
  const auto view = dir.path() / "view";
  testing::run_replay(dir.path() / "seq", testing::cycle_settings(), {}, "", view.string());
  const auto files = list_files(view, {".png"});
  ASSERT_EQ(files.size(), 5u);
  const cv::Mat v = cv::imread(files[0].string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(v.empty());
  EXPECT_EQ(v.cols, 3 * 60);  // overlay | walkable thirds | obstacle mask
  EXPECT_GT(v.rows, 40);      // + the text bar
  // obstacle panel: the close block is red, the no-measurement block is not
  const cv::Vec3b close = v.at<cv::Vec3b>(5, 2 * 60 + 50), none = v.at<cv::Vec3b>(5, 2 * 60 + 30);
  EXPECT_EQ(close, cv::Vec3b(0, 0, 255));
  EXPECT_NE(none, cv::Vec3b(0, 0, 255));
  // walkable panel: the floor is green
  const cv::Vec3b floor = v.at<cv::Vec3b>(35, 60 + 30);
  EXPECT_GT(floor[1], 150);
  EXPECT_LT(floor[2], 50);
  // overlay panel: the glass door is tinted with its palette colour (magenta)
  const cv::Vec3b door = v.at<cv::Vec3b>(15, 5);
  EXPECT_GT(door[0], door[1]);
  EXPECT_GT(door[2], door[1]);
}

TEST(AssistPipeline, ViewGoesToAVideoFile) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  w.add_many(Scene(64, 48), 6);
  const auto video = dir.path() / "view.avi";
  testing::run_replay(dir.path() / "seq", testing::cycle_settings(), {}, "", video.string());
  ASSERT_TRUE(std::filesystem::exists(video));
  cv::VideoCapture cap(video.string());
  ASSERT_TRUE(cap.isOpened());
  int n = 0;
  cv::Mat f;
  while (cap.read(f)) ++n;
  EXPECT_EQ(n, 6);
  EXPECT_THROW(make_view_sink("view.gif", 10), Error);
  if (!display_available()) EXPECT_THROW(make_view_sink("window", 10), Error);
}

TEST(AssistPipeline, BadFramesAreReportedSkippedAndNeverAnnounced) {
  TempDir dir;
  ReplayWriter w(dir.path());
  const Scene wall;
  Scene door;
  door.trans(cv::Rect(0, 0, 90, 50), kTransGlassDoor);
  // t 0..1.9: walls; the frames that show a glass door are all broken
  for (int i = 0; i < 20; ++i) {
    const std::string name = w.add(i % 2 ? door : wall, i / 10.0);
    if (i % 2 == 0) continue;
    if (i % 3 == 0) std::ofstream(dir.path() / "g" / (name + ".png")) << "\x89PNG\r\n\x1a\nbroken";
    else if (i % 3 == 1) cv::imwrite((dir.path() / "depth" / (name + ".png")).string(), cv::Mat(10, 10, CV_16UC1, cv::Scalar(1)));
    else std::filesystem::remove(dir.path() / "t" / (name + ".png"));
  }
  w.add(wall, 1.5);  // timestamp goes backwards
  w.add(door, 1.4);  // so does this one: dropped, even though it is a good frame
  const auto events = dir.path() / "e.jsonl";
  const auto s = testing::run_replay(dir.path(), testing::cycle_settings(), {}, events.string());
  EXPECT_EQ(s.frames, 22);
  // the four frames whose depth alone is broken still count (from their masks); the rest fail
  EXPECT_EQ(s.frames_failed, 8);
  EXPECT_EQ(s.frames_ok, 14);
  int backwards = 0;
  for (const auto& e : s.errors) backwards += e.find("timestamp goes backwards") != std::string::npos;
  EXPECT_EQ(backwards, 2);
  for (const auto& m : s.messages) EXPECT_EQ(m.text.find("glass"), std::string::npos) << m.text;
  ASSERT_FALSE(s.messages.empty());  // the good frames still speak
  int error_lines = 0, depth_lines = 0;
  for (const auto& j : read_jsonl(events)) error_lines += j.contains("error"), depth_lines += j.contains("depth_error");
  EXPECT_EQ(error_lines, 8);
  EXPECT_EQ(depth_lines, 4);
}

TEST(AssistPipeline, SourceWithoutMasksNeedsASegmenter) {
  TempDir dir;
  const auto video = dir.path() / "clip.avi";
  ASSERT_TRUE(write_grey_clip(video, 25));
  AssistOptions o;
  o.source = "video:" + video.string();
  o.settings = testing::cycle_settings();
  EXPECT_THROW(run_assist(o, nullptr), Error);
  FakeSegmenter seg;
  const auto s = run_assist(o, &seg);
  EXPECT_EQ(seg.calls, 25);
  ASSERT_GE(s.messages.size(), 1u) << testing::texts(s);
  // colour only: a standing fault says that obstacle warnings are off, then the others work
  ASSERT_FALSE(s.faults.empty());
  EXPECT_EQ(s.faults[0].kind, FaultKind::no_depth);
  EXPECT_EQ(s.faults[0].state, FaultState::start);
  EXPECT_EQ(fault_text(s.faults[0].kind, s.faults[0].state), "no depth, no obstacle warnings");
  EXPECT_EQ(s.messages[0].text, "forward");
  EXPECT_GT(s.timing[1].mean_ms, 0.0);  // segmentation was timed
}

// The phone page's settings reach the camera front end too: condition.enabled false turns it off,
// another threshold is passed on; a refused settings text changes nothing.
TEST(AssistPipeline, SettingsChangeTheSegmentersCameraFrontEnd) {
  TempDir dir;
  const auto video = dir.path() / "clip.avi";
  ASSERT_TRUE(write_grey_clip(video, 10));
  CommandQueue extra;
  AssistOptions o;
  o.source = "video:" + video.string();
  o.settings = testing::cycle_settings();
  o.extra_commands = &extra;
  extra.push({0, "settings", "web", "condition: {enabled: false}\n"});
  extra.push({0, "settings", "web", "condition: {noise_threshold: -3}\n"});  // refused
  extra.push({0, "settings", "web", "condition: {noise_threshold: 9, denoise_method: nlm}\n"});
  FakeSegmenter seg;
  run_assist(o, &seg);
  ASSERT_EQ(seg.conditions.size(), 2u);
  EXPECT_FALSE(seg.conditions[0].has_value());
  ASSERT_TRUE(seg.conditions[1].has_value());
  EXPECT_DOUBLE_EQ(seg.conditions[1]->noise_threshold, 9);
  EXPECT_EQ(seg.conditions[1]->denoise_method, "nlm");
}

TEST(AssistPipeline, UserCommandFile) {
  TempDir dir;
  std::ofstream(dir.path() / "c.txt") << "# requests\n0 search cup\n2.5 count chair\n4 mute\n";
  const auto c = load_user_commands(dir.path() / "c.txt");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_DOUBLE_EQ(c[1].t, 2.5);
  EXPECT_EQ(c[1].command, "count chair");
  std::ofstream(dir.path() / "bad.txt") << "soon mute\n";
  try {
    load_user_commands(dir.path() / "bad.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.txt:1"));
  }
}

// The WAV the first sound of `key` was written to.
std::string first_audio(const AssistSummary& s, const std::string& key) {
  for (const auto& d : s.deliveries)
    if (d.key == key && d.what == "started") return d.output["audio"].get<std::string>();
  ADD_FAILURE() << "no sound of " << key;
  return "";
}

TEST(AssistPipeline, SpeechToWavThroughThePipeline) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  w.add_many(Scene().floor_in_third(kRight, 60), 20);
  AssistOptions o;
  o.source = "replay:" + (dir.path() / "seq").string();
  o.settings = testing::cycle_settings();
  o.speech = "wav:" + (dir.path() / "wav").string();
  const auto s = run_assist(o, nullptr);
  ASSERT_EQ(s.messages.size(), 1u);
  EXPECT_EQ(s.messages[0].text, "right");
  const std::string wav = first_audio(s, "walkable");
  const Pcm pcm = read_wav(wav);
  EXPECT_GT(pcm.duration_s(), 0.2);
  EXPECT_LT(pcm.duration_s(), 5.0);
}

TEST(AssistPipeline, ToneChannelWritesStereoWavs) {
  TempDir dir;
  ReplayWriter w(dir.path() / "seq");
  w.add_many(Scene().floor_in_third(kLeft, 60), 20);
  AssistOptions o;
  o.source = "replay:" + (dir.path() / "seq").string();
  o.settings = testing::cycle_settings();
  o.settings.channels[static_cast<int>(AssistFunction::walkable)] = FeedbackChannel::tone;
  o.speech = "off";
  o.tones = "wav:" + (dir.path() / "tones").string();
  const auto s = run_assist(o, nullptr);
  ASSERT_EQ(s.messages.size(), 1u);
  EXPECT_EQ(s.messages[0].channel, FeedbackChannel::tone);
  const Pcm pcm = read_wav(first_audio(s, "walkable"));
  EXPECT_EQ(pcm.channels, 2);
  double left = 0, right = 0;
  for (size_t i = 0; i + 1 < pcm.samples.size(); i += 2) left += std::abs(pcm.samples[i]), right += std::abs(pcm.samples[i + 1]);
  EXPECT_GT(left, 2 * right);  // "left": the left ear is louder
}

}  // namespace
}  // namespace t4t
