// What a new user gets: without --checkpoint the model-running commands run the shipped demo model
// (noted on stderr, at its own input size), random weights only with --random-weights; and every
// command with --json prints nothing but that JSON on stdout (logs, notes and progress on stderr).
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "t4t/assist/voice.h"
#include "t4t/runtime/inference.h"
#include "test_util.h"

using namespace t4t;
namespace fs = std::filesystem;

namespace {

struct Output {
  int rc = -1;
  std::string out, err;  // stdout and stderr apart
};

// `env`: variable assignments put before the command ("NAME=value ...")
Output t4t_run(const std::string& args, const fs::path& dir, const std::string& env = "") {
  const fs::path err = dir / "stderr.txt";
  Output r;
  // (run_command adds 2>&1 after the command: the group keeps stderr in its file)
  r.rc = run_command("{ " + env + (env.empty() ? "" : " ") + (build_dir() / "t4t").string() + " " + args + " 2>" +
                         err.string() + "; }",
                     &r.out);
  std::ifstream in(err);
  std::stringstream s;
  s << in.rdbuf();
  r.err = s.str();
  return r;
}

// stdout parses as one JSON document (a parse error names what was printed)
nlohmann::json json_of(const Output& r) {
  nlohmann::json j;
  EXPECT_NO_THROW(j = nlohmann::json::parse(r.out)) << "stdout is not JSON:\n" << r.out << "\nstderr:\n" << r.err;
  return j;
}

const std::string kDemoNote = "the shipped demo model '" + demo_checkpoint().string() + "'";

}  // namespace

TEST(DefaultModel, BenchRunsTheDemoModelAtItsSizeAndPrintsOnlyJson) {
  ASSERT_TRUE(fs::exists(demo_checkpoint())) << demo_checkpoint();
  TempDir dir;
  const Output r = t4t_run("bench --runs 1 --warmup 0 --threads 1 --json", dir.path());
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  const auto j = json_of(r);
  EXPECT_EQ(j.value("model", ""), "pvtv2_b1");
  EXPECT_EQ(j["size"], nlohmann::json({256, 256})) << "the size.txt beside the demo model";
  EXPECT_NE(r.err.find(kDemoNote), std::string::npos) << r.err;
  // the model flags describe another model: its weights or --random-weights, never silently random
  const Output flags = t4t_run("bench --model pvt_tiny --runs 1 --warmup 0 --json", dir.path());
  EXPECT_EQ(flags.rc, 1);
  EXPECT_NE(flags.err.find("--random-weights"), std::string::npos) << flags.err;
  EXPECT_TRUE(flags.out.empty()) << flags.out;
  const Output random = t4t_run("bench --model pvt_tiny --classes 12,13 --random-weights --size 64x64 --runs 1 --warmup 0 --threads 1 --json",
                             dir.path());
  ASSERT_EQ(random.rc, 0) << random.err;
  EXPECT_EQ(json_of(random).value("model", ""), "pvt_tiny");
  EXPECT_EQ(random.err.find("demo model"), std::string::npos) << random.err;
}

// --profile writes where a frame's time goes per op (self times, which add up to the frame) to its
// file, and stdout stays the JSON asked for.
TEST(BenchProfile, WritesEveryOpsShareOfTheFrame) {
  TempDir dir;
  const fs::path table = dir.path() / "profile.md";
  for (const char* dtype : {"float32", "bfloat16"}) {
    const Output r = t4t_run(std::string("bench --model pvt_tiny --classes 12,13 --random-weights --size 64x64 --runs 2 "
                                         "--warmup 0 --threads 1 --json --dtype ") +
                                 dtype + " --profile " + table.string(),
                             dir.path());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(json_of(r).value("dtype", ""), dtype);
    EXPECT_NE(r.err.find("wrote the profile to '" + table.string() + "'"), std::string::npos) << r.err;
    std::ifstream in(table);
    ASSERT_TRUE(in) << table;
    std::string line;
    double shares = 0, self_ms = 0, frame_ms = -1;
    std::set<std::string> ops;
    size_t linear_rows = 0, rows = 0;
    while (std::getline(in, line)) {
      const size_t recorded = line.find(" ms a frame recorded");
      if (recorded != std::string::npos) frame_ms = std::stod(line.substr(line.rfind(' ', recorded - 1) + 1));
      if (line.rfind("| ", 0) != 0 || line.find("| op |") == 0) continue;
      std::vector<std::string> cells;  // op, input shapes, calls, self ms, share, total ms
      std::stringstream cs(line.substr(2));
      for (std::string c; std::getline(cs, c, '|');) cells.push_back(c);
      ASSERT_EQ(cells.size(), 6u) << line;
      const std::string op = cells[0].substr(0, cells[0].find(' '));
      ops.insert(op);
      if (op == "t4t::linear") {  // one row per shape: [1, N, K] [Nout, K]
        ++linear_rows;
        EXPECT_NE(cells[1].find("] ["), std::string::npos) << line;
      }
      shares += std::stod(cells[4]);  // "12.3% "
      self_ms += std::stod(cells[3]);
      ++rows;
    }
    EXPECT_GT(linear_rows, 3u) << dtype << ": the products of different shapes share a row";
    for (const char* op : {"t4t::linear", "t4t::attention", "t4t::layer_norm", "t4t::resize_bilinear"})
      EXPECT_EQ(ops.count(op), 1u) << dtype << ": no row for " << op;
    // the self times add up to the frame (each is rounded to 0.001 ms, each share to 0.1%)
    ASSERT_GT(frame_ms, 0.0) << "no 'ms a frame recorded' line";
    EXPECT_NEAR(self_ms, frame_ms, 0.01 + 0.0005 * static_cast<double>(rows)) << dtype << ": self times do not add up to the frame";
    EXPECT_NEAR(shares, 100.0, 0.1 + 0.05 * static_cast<double>(rows)) << dtype;
  }
}

// --dtype bfloat16 where the CPU has no AVX512-BF16 (forced here with T4T_NO_BF16=1): said once on
// stderr, and the model runs float32 (bench's JSON names what ran); where it has them, bfloat16 runs.
TEST(BenchDtype, Bfloat16WithoutTheInstructionsRunsFloat32AndSaysSo) {
  TempDir dir;
  const std::string args = "bench --model pvt_tiny --classes 12,13 --random-weights --size 64x64 --runs 1 --warmup 0 "
                           "--threads 1 --json --dtype bfloat16";
  const Output forced = t4t_run(args, dir.path(), "T4T_NO_BF16=1");
  ASSERT_EQ(forced.rc, 0) << forced.err;
  const auto j = json_of(forced);
  EXPECT_EQ(j.value("dtype", ""), "float32");
  EXPECT_FALSE(j.contains("argmax_agreement_vs_float32"));
  EXPECT_NE(forced.err.find("no AVX512-BF16"), std::string::npos) << forced.err;
  EXPECT_NE(forced.err.find("running float32"), std::string::npos) << forced.err;
  const std::string image = (source_dir() / "assets" / "samples" / "room_1.png").string();
  const Output segment = t4t_run("segment --dtype bfloat16 --input " + image + " --out " + (dir.path() / "seg").string(),
                                 dir.path(), "T4T_NO_BF16=1");
  ASSERT_EQ(segment.rc, 0) << segment.err;
  EXPECT_NE(segment.err.find("no AVX512-BF16"), std::string::npos) << segment.err;
  const Output native = t4t_run(args, dir.path());
  ASSERT_EQ(native.rc, 0) << native.err;
  if (!cpu_has_bfloat16()) GTEST_SKIP() << "this CPU has no AVX512-BF16: only the fallback can be tested here";
  const auto n = json_of(native);
  EXPECT_EQ(n.value("dtype", ""), "bfloat16");
  EXPECT_TRUE(n.contains("argmax_agreement_vs_float32"));
  EXPECT_EQ(native.err.find("no AVX512-BF16"), std::string::npos) << native.err;
}

// --paired: float32 timed in alternating blocks of 5 frames in the same process, one ratio per pair
// of blocks (runs / 5 pairs), ordered quantiles; bfloat16 really is faster than float32 here. Asked
// with float32 it is a clear error; where bfloat16 falls back to float32 there is nothing to pair.
TEST(BenchDtype, PairedTimingReportsTheRatioOfAlternatingBlocks) {
  TempDir dir;
  const std::string args = "bench --model pvt_tiny --classes 12,13 --random-weights --size 128x128 --runs 20 --warmup 1 "
                           "--threads 1 --json --paired";
  const Output wrong = t4t_run(args, dir.path());
  EXPECT_NE(wrong.rc, 0);
  EXPECT_NE(wrong.err.find("--paired times a reduced precision against float32"), std::string::npos) << wrong.err;
  const Output forced = t4t_run(args + " --dtype bfloat16", dir.path(), "T4T_NO_BF16=1");
  ASSERT_EQ(forced.rc, 0) << forced.err;
  EXPECT_FALSE(json_of(forced).contains("paired_with_float32"));
  EXPECT_NE(forced.err.find("nothing to pair it with"), std::string::npos) << forced.err;
  if (!cpu_has_bfloat16()) GTEST_SKIP() << "this CPU has no AVX512-BF16";
  const Output r = t4t_run(args + " --dtype bfloat16", dir.path());
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto p = json_of(r)["paired_with_float32"];
  EXPECT_EQ(p["pairs"], 4);
  EXPECT_EQ(p["frames_per_block"], 5);
  const double lo = p["ratio_min"], q1 = p["ratio_p25"], med = p["ratio_median"], q3 = p["ratio_p75"], hi = p["ratio_max"];
  EXPECT_TRUE(lo <= q1 && q1 <= med && med <= q3 && q3 <= hi) << p.dump();
  EXPECT_GT(lo, 0.0);
  EXPECT_LT(med, 1.0) << "bfloat16 is no faster than float32 when timed side by side: " << p.dump();
}

TEST(DefaultModel, SegmentSaysWhichWeightsItRuns) {
  TempDir dir;
  const std::string image = (source_dir() / "assets" / "samples" / "room_1.png").string();
  const Output r = t4t_run("segment --input " + image + " --out " + (dir.path() / "demo").string(), dir.path());
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_NE(r.err.find(kDemoNote), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("model input size 256x256"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("RANDOM"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir.path() / "demo" / "room_1_head2_mask.png"));
  const Output random = t4t_run("segment --random-weights --size 64x64 --input " + image + " --out " + (dir.path() / "random").string(),
                             dir.path());
  ASSERT_EQ(random.rc, 0) << random.err;
  EXPECT_NE(random.out.find("RANDOM weights"), std::string::npos) << random.out;
  const Output both = t4t_run("segment --random-weights --checkpoint " + demo_checkpoint().string() + " --input " + image +
                               " --out " + (dir.path() / "both").string(),
                           dir.path());
  EXPECT_EQ(both.rc, 1);
  EXPECT_NE(both.err.find("exclude each other"), std::string::npos) << both.err;
  // a data folder without the demo model: one clear line that names where it looked and what to give
  const std::string env = "T4T_DATA_DIR=" + dir.path().string() + " ";
  std::string out;
  EXPECT_EQ(run_command(env + (build_dir() / "t4t").string() + " segment --input " + image + " --out " +
                            (dir.path() / "nodemo").string(),
                        &out),
            1);
  EXPECT_NE(out.find("t4t: error: no --checkpoint given, and the shipped demo model is not at '" + dir.path().string()), std::string::npos)
      << out;
  EXPECT_NE(out.find("--random-weights"), std::string::npos) << out;
}

TEST(JsonOutput, SimBenchWithTheDemoModel) {
  TempDir dir;
  const Output r = t4t_run("sim-bench --walks 1 --frames 8 --size 60x80 --threads 1 --model-threads 1 --json", dir.path());
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  const auto j = json_of(r);
  EXPECT_TRUE(j.is_object()) << r.out;
  EXPECT_NE(r.err.find(kDemoNote), std::string::npos) << r.err;
  // with fault injection the fault lines, too, stay off stdout
  const Output faults = t4t_run("sim-bench --ground-truth --walks 1 --frames 20 --size 60x80 --threads 1 --faults black:0.5-1 --json",
                             dir.path());
  ASSERT_EQ(faults.rc, 0) << faults.err;
  EXPECT_TRUE(json_of(faults).is_object());
}

TEST(JsonOutput, InfoEvalAndCalibrateOnAGeneratedSplit) {
  TempDir dir;
  const Output info = t4t_run("info --checkpoint " + demo_checkpoint().string() + " --json", dir.path());
  ASSERT_EQ(info.rc, 0) << info.err;
  EXPECT_EQ(json_of(info)["size"], nlohmann::json({256, 256}));
  const fs::path data = dir.path() / "t10k";
  const Output gen = t4t_run("sim dataset --format trans10k --out " + data.string() +
                              " --train 0 --val 2 --test 0 --size 64x64 --seed 3 --threads 1",
                          dir.path());
  ASSERT_EQ(gen.rc, 0) << gen.out << gen.err;
  const std::string split = " --dataset trans10k --data-root " + data.string() + " --split val --workers 1 --threads 1 --json";
  const Output eval = t4t_run("eval" + split, dir.path());
  ASSERT_EQ(eval.rc, 0) << eval.out << eval.err;
  const auto j = json_of(eval);
  EXPECT_EQ(j.value("checkpoint", ""), demo_checkpoint().string());
  EXPECT_EQ(j.value("images", 0), 2);
  EXPECT_NE(eval.err.find(kDemoNote), std::string::npos) << eval.err;
  const Output cal = t4t_run("calibrate" + split + " --out " + (dir.path() / "cal.pth").string() + " --step 1 --max-offset 1", dir.path());
  ASSERT_EQ(cal.rc, 0) << cal.out << cal.err;
  EXPECT_TRUE(json_of(cal).is_object());
  EXPECT_TRUE(fs::exists(dir.path() / "cal.pth"));
}

// `text` spoken by espeak-ng into DIR/say.wav (16 kHz mono, 1 s of silence before, 1.5 s after).
fs::path say(const fs::path& dir, const std::string& text) {
  const fs::path raw = dir / "raw.wav", wav = dir / "say.wav";
  std::string out;
  EXPECT_EQ(run_command("espeak-ng -v en-us+klatt -s 150 -w " + raw.string() + " '" + text + "' && sox -R " + raw.string() +
                            " -r 16000 -c 1 -b 16 " + wav.string() + " pad 1 1.5 norm -3",
                        &out),
            0)
      << out;
  return wav;
}

TEST(JsonOutput, ListenPrintsOneObjectPerLine) {
  if (!voice_available()) GTEST_SKIP() << "built without pocketsphinx";
  TempDir dir;
  const fs::path wav = say(dir.path(), "navigator status");
  const Output r = t4t_run("listen --wav " + wav.string() + " --all --json", dir.path());
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  std::istringstream lines(r.out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    EXPECT_TRUE(nlohmann::json::accept(line)) << line;
    ++n;
  }
  EXPECT_GE(n, 1) << r.out << r.err;
}

// t4t listen --push-to-talk: the recording said with the talk button held, or only over --presses;
// a presses file that is not "DOWN UP" seconds a line is refused by file, line and value.
TEST(JsonOutput, ListenPushToTalkTakesThePressesOfAFile) {
  if (!voice_available()) GTEST_SKIP() << "built without pocketsphinx";
  TempDir dir;
  const fs::path wav = say(dir.path(), "status");
  const Output whole = t4t_run("listen --wav " + wav.string() + " --push-to-talk --json", dir.path());
  ASSERT_EQ(whole.rc, 0) << whole.err;
  EXPECT_NE(whole.out.find("\"command\":\"status\""), std::string::npos) << whole.out << whole.err;
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir.path() / name) << text;
    return (dir.path() / name).string();
  };
  // held before the words only: nothing said while it was held, and the recording's lead-in is
  // digital silence, as from a muted microphone: said so, no command
  const Output early = t4t_run("listen --wav " + wav.string() + " --push-to-talk --json --presses " +
                                   write("early.txt", "# down up\n0 0.8\n"),
                               dir.path());
  ASSERT_EQ(early.rc, 0) << early.err;
  EXPECT_EQ(early.out.find("\"command\""), std::string::npos) << early.out;
  EXPECT_NE(early.out.find("\"decision\":\"no_sound\""), std::string::npos) << early.out;
  EXPECT_NE(early.out.find("\"say\":\"microphone silent\""), std::string::npos) << early.out;
  struct Bad {
    std::string text, names;
  };
  for (const Bad& b : {Bad{"0.5 0.2\n", "line 1"}, Bad{"0.5\n", "line 1"}, Bad{"1 2\nsoon later\n", "line 2"},
                       Bad{"1 2 3\n", "line 1"}}) {
    const std::string file = write("bad.txt", b.text);
    const Output r = t4t_run("listen --wav " + wav.string() + " --push-to-talk --presses " + file, dir.path());
    EXPECT_NE(r.rc, 0) << b.text;
    EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(b.names), std::string::npos) << r.err;
  }
  const Output no_ptt = t4t_run("listen --wav " + wav.string() + " --presses " + write("p.txt", "0 3\n"), dir.path());
  EXPECT_NE(no_ptt.rc, 0);
  EXPECT_NE(no_ptt.err.find("--push-to-talk"), std::string::npos) << no_ptt.err;
}

// scripts/omp_regions.sh (speed work): every parallel region of a run timed with each thread's share,
// named by its function, and the frame's serial, waiting and fork-and-join time.
TEST(BenchTools, OmpRegionsTimesTheParallelRegionsOfARun) {
  std::string out;
  const std::string cmd = "DELAY_S=0 '" + (source_dir() / "scripts" / "omp_regions.sh").string() + "' '" +
                          build_dir().string() +
                          "' -- --model pvt_tiny --classes 12,13 --random-weights --size 64x64 --runs 20 --warmup 1 "
                          "--threads 2";
  ASSERT_EQ(run_command(cmd, &out), 0) << out;
  EXPECT_NE(out.find("per frame:"), std::string::npos) << out;
  ASSERT_NE(out.find("| region (its function)"), std::string::npos) << out;
  EXPECT_NE(out.find("| oneDNN's primitives (the products) |"), std::string::npos) << out;
  EXPECT_NE(out.find("Trans4TransImpl::decode_all"), std::string::npos) << out;  // the heads side by side
  // each row: busiest thread >= idlest, and wall >= busiest
  std::istringstream rows(out.substr(out.find("| region (its function)")));
  int checked = 0;
  for (std::string line; std::getline(rows, line);) {
    if (line.rfind("| ", 0) != 0 || line.find("region (its function)") != std::string::npos) continue;
    std::vector<double> v;
    std::istringstream cells(line.substr(line.find(" | ") + 3));
    for (std::string cell; std::getline(cells, cell, '|');)
      if (cell.find_first_not_of(" ") != std::string::npos) {
        char* end = nullptr;
        v.push_back(std::strtod(cell.c_str(), &end));
        EXPECT_EQ(std::string(end).find_first_not_of(" "), std::string::npos) << "not a number: " << line;
      }
    ASSERT_EQ(v.size(), 4u) << line;
    EXPECT_GE(v[1] + 1, v[2]) << line;  // (rounded to whole microseconds)
    EXPECT_GE(v[2] + 1, v[3]) << line;
    if (line.find("oneDNN") != std::string::npos || line.find("decode_all") != std::string::npos)
      EXPECT_GT(v[2], 0) << "no thread's time was taken: " << line;
    ++checked;
  }
  EXPECT_GE(checked, 3) << out;
}
