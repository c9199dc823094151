// Writes the starting corpus of the input fuzz targets: make_input_seeds OUT_DIR SOURCE_DIR writes
// OUT_DIR/<target>/<seed> for config_fuzz, settings_fuzz, sources_fuzz, image_fuzz, control_fuzz,
// stanford_fuzz and web_fuzz, from the project's own files (configs/, the Stanford2D3D maps) and
// images made here: palette, grey, 16-bit, colour PNGs and JPEGs of odd sizes (1x1, 3x5, 17x1) and
// bit depths (1, 2, 4, 8, 16), depth that does not match its colour, and truncated files.
#include <filesystem>
#include <linux/input.h>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace fs = std::filesystem;

namespace {
const std::string kSep = "\n--8<--\n";  // fuzz_util.h's separator

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
void put(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}
std::string encode(const cv::Mat& m, const std::string& ext, std::vector<int> params = {}) {
  std::vector<uchar> buf;
  cv::imencode(ext, m, buf, params);
  return std::string(buf.begin(), buf.end());
}
std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? kSep : "") + parts[i];
  return out;
}
// A minimal palette or grey PNG of bit depth `bits`, written by hand (OpenCV writes neither).
uint32_t crc32(const std::string& s) {
  uint32_t c = 0xffffffffu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}
std::string be32(uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8), static_cast<char>(v)};
}
std::string chunk(const std::string& type, const std::string& data) {
  return be32(static_cast<uint32_t>(data.size())) + type + data + be32(crc32(type + data));
}
std::string stored_zlib(const std::string& raw) {  // zlib stream with one stored block
  std::string z = "\x78\x01";
  z += '\x01';
  const uint16_t n = static_cast<uint16_t>(raw.size());
  z += static_cast<char>(n & 0xff);
  z += static_cast<char>(n >> 8);
  z += static_cast<char>(~n & 0xff);
  z += static_cast<char>((~n >> 8) & 0xff);
  z += raw;
  uint32_t a = 1, b = 0;
  for (unsigned char c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
  return z + be32((b << 16) | a);
}
std::string hand_png(int w, int h, int bits, int colour_type) {
  std::string ihdr = be32(static_cast<uint32_t>(w)) + be32(static_cast<uint32_t>(h));
  ihdr += static_cast<char>(bits);
  ihdr += static_cast<char>(colour_type);
  ihdr += std::string(3, '\0');
  const int row_bytes = (w * bits + 7) / 8;
  std::string raw;
  for (int y = 0; y < h; ++y) {
    raw += '\0';
    for (int x = 0; x < row_bytes; ++x) raw += static_cast<char>((x * 37 + y * 11) & 0xff);
  }
  std::string png = "\x89PNG\r\n\x1a\n";
  png += chunk("IHDR", ihdr);
  if (colour_type == 3) {
    std::string plte;
    for (int i = 0; i < (1 << std::min(bits, 8)); ++i) plte += std::string{static_cast<char>(i), static_cast<char>(255 - i), 0};
    png += chunk("PLTE", plte);
  }
  png += chunk("IDAT", stored_zlib(raw));
  png += chunk("IEND", "");
  return png;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: make_input_seeds OUT_DIR SOURCE_DIR\n";
    return 2;
  }
  const fs::path out = argv[1], root = argv[2];

  // ---- config_fuzz: every shipped training config, _BASE_ chains, overrides, bad values
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(root / "configs"))
    if (e.path().extension() == ".yaml" && e.path().filename() != "assist.yaml" && n < 40)
      put(out / "config_fuzz" / ("shipped_" + std::to_string(n++)), slurp(e.path()));
  const std::string some = "DATASET:\n  NAME: trans10k\nTRAIN:\n  EPOCHS: 2\n  CROP_SIZE: (64, 64)\nSOLVER:\n  LR: 0.0001\n";
  put(out / "config_fuzz" / "base_chain", join({"_BASE_: b.yaml\nSOLVER:\n  LR: 0.0002\n", some, "TRAIN:\n  BATCH_SIZE: 2\n"}));
  put(out / "config_fuzz" / "base_list", join({"_BASE_: [b.yaml, sub/c.yaml]\nMODEL:\n  BACKBONE: mit_b1\n", some,
                                               "_BASE_: ../b.yaml\nTEST:\n  SCALES: [0.5, 1.0]\n"}));
  put(out / "config_fuzz" / "base_cycle", join({"_BASE_: b.yaml\n", "_BASE_: a.yaml\n"}));
  put(out / "config_fuzz" / "base_self", "_BASE_: a.yaml\n");
  put(out / "config_fuzz" / "overrides", join({some, "", "", "SOLVER.LR=0.0003\nTRAIN.CROP_SIZE=(32, 48)\nAUG.CROP=None\n"}));
  put(out / "config_fuzz" / "values", "SOLVER:\n  LR: .nan\n  WEIGHT_DECAY: -1\nTRAIN:\n  BATCH_SIZE: 0\n  BASE_SIZE: -5\n");
  put(out / "config_fuzz" / "inf", "SOLVER:\n  LR: .inf\nTEST:\n  SCALES: (0.5, inf)\nDATASET:\n  MEAN: [nan, 0, 1]\n");

  // ---- settings_fuzz
  put(out / "settings_fuzz" / "assist.yaml", slurp(root / "configs" / "assist.yaml"));
  put(out / "settings_fuzz" / "small", "cycles: {obstacle: 0.5}\nthresholds: {obstacle_m: 1.2}\nsearch: {target: chair}\n"
                                       "control: {keys: {m: toggle mute}, buttons: {BTN_SOUTH: {short: repeat, long: status}}}\n");
  put(out / "settings_fuzz" / "values", "cycles: {obstacle: .nan, object: -1}\ntone: {volume: .inf}\nfaults: {after_s: 0}\n");
  put(out / "settings_fuzz" / "empty", "");
  put(out / "settings_fuzz" / "list_key", "[a, b]: 1\ncycles:\n  ? [x]\n  : 1\n");  // a crasher (docs/fuzz.md)

  // ---- images of odd sizes and bit depths
  cv::Mat c35(3, 5, CV_8UC3), g17(1, 17, CV_8UC1), d16(3, 5, CV_16UC1), d16b(4, 5, CV_16UC1), one(1, 1, CV_8UC3, cv::Scalar(9, 8, 7));
  cv::randu(c35, 0, 255);
  cv::randu(g17, 0, 12);
  cv::randu(d16, 0, 6000);
  cv::randu(d16b, 0, 6000);
  const std::string png_c = encode(c35, ".png"), jpg_c = encode(c35, ".jpg"), png_g = encode(g17, ".png"),
                    png_d = encode(d16, ".png"), png_d_other = encode(d16b, ".png"), png_1 = encode(one, ".png"),
                    mask = encode(cv::Mat(3, 5, CV_8UC1, cv::Scalar(2)), ".png"),
                    mask16 = encode(cv::Mat(3, 5, CV_16UC1, cv::Scalar(300)), ".png"),
                    bmp = encode(c35, ".bmp"), ppm = encode(c35, ".ppm");
  std::vector<std::pair<std::string, std::string>> images = {
      {"colour.png", png_c}, {"colour.jpg", jpg_c}, {"grey.png", png_g}, {"depth16.png", png_d}, {"one.png", png_1},
      {"colour.bmp", bmp}, {"colour.ppm", ppm}, {"truncated.png", png_c.substr(0, png_c.size() / 2)},
      {"truncated.jpg", jpg_c.substr(0, jpg_c.size() / 2)}};
  for (int bits : {1, 2, 4, 8}) images.push_back({"palette" + std::to_string(bits) + ".png", hand_png(7, 3, bits, 3)});
  for (int bits : {1, 2, 4, 8, 16}) images.push_back({"grey" + std::to_string(bits) + ".png", hand_png(5, 2, bits, 0)});
  images.push_back({"huge_header.png", hand_png(1, 1, 8, 0).replace(16, 8, be32(100000) + be32(100000))});
  for (size_t i = 0; i < images.size(); ++i) {
    const auto& [name, bytes] = images[i];
    const char first = name.find(".jpg") != std::string::npos ? 1 : name.find(".bmp") != std::string::npos ? 2
                     : name.find(".ppm") != std::string::npos ? 3 : 0;
    put(out / "image_fuzz" / name, std::string(1, first) + bytes);
  }

  // ---- sources_fuzz: the first byte picks replay (0), tum (1), pairs in folders (2), flat pairs (3)
  put(out / "sources_fuzz" / "replay", std::string(1, 0) + join({"000000 0.0\n000001 0.1\n", mask, mask, png_d, png_c, mask, mask, png_d_other}));
  put(out / "sources_fuzz" / "replay_16bit_masks", std::string(1, 0) + join({"000000 0.0\n", mask16, mask, png_c, png_g}));
  put(out / "sources_fuzz" / "tum", std::string(1, 1) + join({"# colour\n1.0 rgb/1.png\n2.0 rgb/2.jpg\n",
                                                               "1.01 depth/1.png\n2.0 depth/2.png\n", png_c, png_d, jpg_c, png_d_other,
                                                               "{\"depth_scale\": 1000}"}));
  put(out / "sources_fuzz" / "pairs", std::string(1, 2) + join({"a 0.5\nb 0.7\n", png_c, png_d, jpg_c, png_g}));
  put(out / "sources_fuzz" / "pairs_flat", std::string(1, 3) + join({"", png_1, png_d, jpg_c, png_d}));

  // ---- control_fuzz: the first byte picks commands file (0), stdin lines (1), fault plan (2), specs (3)
  put(out / "control_fuzz" / "commands", std::string(1, 0) + "# walk\n1.0 mute\n2.5 unmute\n4 count chair\n6.0 search door\n7 off obstacle\n");
  put(out / "control_fuzz" / "stdin", std::string(1, 1) + "mute\n  toggle transparency\r\n# note\nsearch next\nsearch chiar\ncount\nlouder");
  put(out / "control_fuzz" / "faults", std::string(1, 2) + "stall:2-3.5,nodepth:5-7,gone:9-12,slow:1-2:900,black:0-1,drop:3-4");
  put(out / "control_fuzz" / "specs", std::string(1, 3) + "replay:/tmp/x" + kSep + "[::1]:8080");
  put(out / "control_fuzz" / "specs2", std::string(1, 3) + "camera:0" + kSep + "0.0.0.0:65535");
  {  // 4: a recorded gamepad and clicker (short, long and double presses, autorepeat, a SYN after each)
    std::string rec(1, 4);
    auto ev = [&rec](double t, int type, int code, int value) {
      input_event e{};
      e.input_event_sec = 5000 + static_cast<long>(t);
      e.input_event_usec = static_cast<long>((t - static_cast<long>(t)) * 1e6);
      e.type = static_cast<uint16_t>(type);
      e.code = static_cast<uint16_t>(code);
      e.value = value;
      rec.append(reinterpret_cast<const char*>(&e), sizeof e);
      input_event syn{};
      syn.input_event_sec = e.input_event_sec;
      syn.input_event_usec = e.input_event_usec;
      rec.append(reinterpret_cast<const char*>(&syn), sizeof syn);
    };
    ev(0.0, EV_KEY, BTN_EAST, 1), ev(0.1, EV_KEY, BTN_EAST, 0);
    ev(0.3, EV_KEY, BTN_SOUTH, 1), ev(0.8, EV_KEY, BTN_SOUTH, 2), ev(1.1, EV_KEY, BTN_SOUTH, 0);
    ev(1.3, EV_KEY, KEY_PAGEDOWN, 1), ev(1.35, EV_KEY, KEY_PAGEDOWN, 0);
    ev(1.5, EV_KEY, KEY_PAGEDOWN, 1), ev(1.55, EV_KEY, KEY_PAGEDOWN, 0);
    ev(1.7, EV_ABS, ABS_X, 120), ev(2.0, EV_KEY, BTN_START, 1);
    put(out / "control_fuzz" / "evdev", rec);
    // events lost to a full queue: a press held across a SYN_DROPPED (and its SYN_REPORT), the talk
    // button too, released after it
    rec.assign(1, 4);
    ev(0.0, EV_KEY, BTN_SOUTH, 1), ev(0.1, EV_KEY, BTN_TR2, 1), ev(0.2, EV_SYN, SYN_DROPPED, 0);
    ev(0.3, EV_ABS, ABS_Y, 7), ev(1.0, EV_KEY, BTN_SOUTH, 0), ev(1.2, EV_KEY, BTN_TR2, 0), ev(1.5, EV_KEY, BTN_EAST, 1);
    put(out / "control_fuzz" / "evdev_dropped", rec);
  }

  // ---- stanford_fuzz: the shipped maps, and small ones with a semantic image
  const fs::path maps = root / ".." / "shared" / "data" / "stanford2d3d";
  if (fs::exists(maps / "semantic_labels.json"))
    put(out / "stanford_fuzz" / "shipped", join({slurp(maps / "semantic_labels.json"), slurp(maps / "name2label.json"),
                                                 std::string("\x00\x00\x00\x00\x01\x00\x00\x02\x00\x05\x00\x00", 12)}));
  put(out / "stanford_fuzz" / "id_beyond_int", join({"[\"wall_1\"]", "{\"wall\": 2147483648}"}));  // UB before the fix
  put(out / "stanford_fuzz" / "small", join({"[\"wall_1_office_1_3\", \"chair_2_office_1_3\", \"<UNK>_0_0_0\"]",
                                             "{\"<UNK>\": 0, \"wall\": 1, \"chair\": 4}",
                                             std::string("\x00\x00\x00\x01\x00\x00\x02\x00\x00\x03\x00\x00\x00\x00\x07", 15)}));

  // ---- web_fuzz: requests as a browser sends them ("TOKEN" stands for the server's token)
  const std::vector<std::pair<std::string, std::string>> requests = {
      {"index", "GET /?token=TOKEN HTTP/1.1\r\nHost: x\r\n\r\n"},
      {"state", "GET /api/state HTTP/1.1\r\nHost: x\r\nX-T4T-Token: TOKEN\r\n\r\n"},
      {"frame", "GET /frame.jpg?token=TOKEN&view=overlay&head=t&opacity=50 HTTP/1.1\r\nHost: x\r\n\r\n"},
      {"events", "GET /events?token=TOKEN HTTP/1.1\r\nHost: x\r\n\r\n"},
      {"stream", "GET /stream.mjpg?token=TOKEN&view=depth HTTP/1.1\r\nHost: x\r\n\r\n"},
      {"command", "POST /api/command?token=TOKEN HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                  "Content-Length: 19\r\n\r\n{\"command\":\"mute\"}"},
      {"settings", "POST /api/settings HTTP/1.1\r\nHost: x\r\nX-T4T-Token: TOKEN\r\nContent-Type: application/json\r\n"
                   "Content-Length: 38\r\n\r\n{\"cycles.obstacle\": 0.5, \"mute\": true}"},
      {"settings_yaml", "GET /api/settings.yaml?token=TOKEN HTTP/1.1\r\nHost: x\r\n\r\n"},
      {"chunked", "POST /api/command?token=TOKEN HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n"
                  "5\r\n{\"com\r\ne\r\nmand\":\"count\"}\r\n0\r\n\r\n"},
      {"keepalive", "GET /api/settings?token=TOKEN HTTP/1.1\r\nHost: x\r\n\r\nGET /app.js?token=TOKEN HTTP/1.1\r\nHost: x\r\n\r\n"},
      {"range", "GET /style.css?token=TOKEN HTTP/1.1\r\nHost: x\r\nRange: bytes=0-10,20-\r\n\r\n"},
      {"no_token", "GET /api/state HTTP/1.0\r\n\r\n"},
  };
  for (const auto& [name, bytes] : requests) put(out / "web_fuzz" / name, bytes);
  std::cerr << "seeds written to " << out << "\n";
  return 0;
}
