// The web server of `t4t assist --serve` without a browser: tokens, bad requests, limits, path
// traversal, settings, and that a stalled client never blocks the pipeline's observer calls.
#if __has_include(<httplib.h>)
#include <httplib.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "t4t/assist/web.h"
#include "t4t/core/error.h"

namespace t4t {
namespace {

using Ms = std::chrono::duration<double, std::milli>;

class WebTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!web_server_available()) GTEST_SKIP() << "built without cpp-httplib";
  }
  void start(WebServerOptions o = {}) {
    o.host = "127.0.0.1";
    o.port = 0;
    server = std::make_unique<WebServer>(o, &queue);
    server->start();
    ASSERT_GT(server->port(), 0);
  }
  httplib::Client client() {
    httplib::Client c("127.0.0.1", server->port());
    c.set_connection_timeout(2);
    c.set_read_timeout(5);
    return c;
  }
  std::string tok() const { return "token=" + server->token(); }
  httplib::Headers auth() const { return {{"X-T4T-Token", server->token()}}; }

  // One raw request over a plain socket; what came back (up to `max` bytes, `timeout_ms`).
  // half_close: the request ends there (for malformed ones; a whole request is answered without it).
  std::string raw(const std::string& bytes, bool half_close = false, size_t max = 1 << 16) {
    const int fd = connect_raw();
    if (fd < 0) return "";
    ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (half_close) ::shutdown(fd, SHUT_WR);
    std::string out;
    char buf[4096];
    for (;;) {
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0 || out.size() > max) break;
      out.append(buf, n);
    }
    ::close(fd);
    return out;
  }
  int connect_raw(int rcvbuf = 0) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    if (rcvbuf > 0) ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    timeval tv{2, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(server->port()));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(fd);
      return -1;
    }
    return fd;
  }
  static int status_of(const std::string& response) {
    if (response.rfind("HTTP/1.1 ", 0) != 0 || response.size() < 12) return -1;
    return std::stoi(response.substr(9, 3));
  }

  // A frame of noise (JPEG-incompressible, so a stalled client's buffers fill fast).
  static Frame noise_frame(int index, int w = 320, int h = 240) {
    Frame f;
    f.index = index;
    f.t = index * 0.1;
    f.bgr = cv::Mat(h, w, CV_8UC3);
    cv::randu(f.bgr, cv::Scalar::all(0), cv::Scalar::all(255));
    f.depth_m = cv::Mat(h, w, CV_32FC1, cv::Scalar(2.0f));
    return f;
  }
  static FrameSegmentation masks_for(const Frame& f) {
    FrameSegmentation m{cv::Mat(f.bgr.size(), CV_8UC1, cv::Scalar(0)), cv::Mat(f.bgr.size(), CV_8UC1, cv::Scalar(8))};
    m.transparency(cv::Rect(0, 0, f.bgr.cols / 2, f.bgr.rows / 2)).setTo(2);
    return m;
  }
  void feed(int index) {
    const Frame f = noise_frame(index);
    FrameMeasures m;
    m.walkable = {0.1, 0.5, 0.2};
    server->on_frame(f, masks_for(f), m, "forward", {{"fps", 10.0}, {"frames", index + 1}});
  }

  CommandQueue queue;
  std::unique_ptr<WebServer> server;
};

TEST_F(WebTest, EveryRequestNeedsTheToken) {
  start();
  auto c = client();
  auto none = c.Get("/");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 403);
  EXPECT_NE(none->body.find("token"), std::string::npos);
  auto wrong = c.Get("/?token=00000000000000000000000000000000");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 403);
  for (const char* path : {"/app.js", "/style.css", "/frame.jpg", "/api/state", "/api/settings.yaml", "/nothing"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 403) << path;
  }
  auto post = c.Post("/api/command", R"({"command":"mute"})", "application/json");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 403);
  EXPECT_EQ(queue.size(), 0u);

  // with it: as a parameter and as a header
  auto page = c.Get(("/?" + tok()).c_str());
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<title>t4t assist</title>"), std::string::npos);
  EXPECT_NE(page->body.find("app.js?token=" + server->token()), std::string::npos);  // the assets carry it too
  EXPECT_EQ(page->get_header_value("Cache-Control"), "no-store");
  auto state = c.Get("/api/state", auth());
  ASSERT_TRUE(state);
  EXPECT_EQ(state->status, 200);
  EXPECT_TRUE(nlohmann::json::parse(state->body).contains("settings"));
}

TEST_F(WebTest, TokenIs128RandomBitsInHex) {
  const std::string a = random_token(), b = random_token();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(a, b);
}

TEST_F(WebTest, ServeAddress) {
  std::string host;
  int port = -1;
  parse_serve_address("8080", host, port);
  EXPECT_EQ(host, "127.0.0.1");
  EXPECT_EQ(port, 8080);
  parse_serve_address("0.0.0.0:9000", host, port);
  EXPECT_EQ(host, "0.0.0.0");
  EXPECT_EQ(port, 9000);
  EXPECT_FALSE(is_loopback_address(host));
  parse_serve_address("[::1]:81", host, port);
  EXPECT_EQ(host, "::1");
  EXPECT_TRUE(is_loopback_address(host));
  for (const char* bad : {"", "abc", "80x", "host:", ":80", "1.2.3.4:99999", "a b:80", "[::1]80"})
    EXPECT_THROW(parse_serve_address(bad, host, port), Error) << bad;
}

TEST_F(WebTest, CommandsAreCheckedAndQueuedWithSourceWeb) {
  start();
  auto c = client();
  auto ok = c.Post("/api/command", auth(), R"({"command":" mute "})", "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 202);
  auto bad_json = c.Post("/api/command", auth(), "{command: mute", "application/json");
  ASSERT_TRUE(bad_json);
  EXPECT_EQ(bad_json->status, 400);
  EXPECT_NE(bad_json->body.find("bad JSON"), std::string::npos);
  auto not_object = c.Post("/api/command", auth(), R"(["mute"])", "application/json");
  ASSERT_TRUE(not_object);
  EXPECT_EQ(not_object->status, 400);
  // an unknown command is refused here, with the engine's reason, and never queued
  auto unknown = c.Post("/api/command", auth(), R"({"command":"search chiar"})", "application/json");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 400);
  EXPECT_NE(nlohmann::json::parse(unknown->body)["error"].get<std::string>().find("unknown class 'chiar'"), std::string::npos);
  auto nonsense = c.Post("/api/command", auth(), R"({"command":"explode"})", "application/json");
  ASSERT_TRUE(nonsense);
  EXPECT_EQ(nonsense->status, 400);
  auto settings = c.Post("/api/command", auth(), R"({"command":"settings"})", "application/json");
  ASSERT_TRUE(settings);
  EXPECT_EQ(settings->status, 400);  // settings go through /api/settings, validated

  for (const char* cmd : {"unmute", "on obstacle", "off transparency", "search chair", "search off", "count", "repeat",
                          "status", "louder", "quieter", "faster", "slower"}) {
    auto r = c.Post("/api/command", auth(), nlohmann::json{{"command", cmd}}.dump(), "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 202) << cmd << ": " << r->body;
  }
  const auto got = queue.drain();
  ASSERT_EQ(got.size(), 13u);
  EXPECT_EQ(got[0].command, "mute");
  EXPECT_EQ(got[0].source, "web");
  EXPECT_EQ(got[0].say, "");
  EXPECT_EQ(got[4].command, "search chair");
}

TEST_F(WebTest, HugeBodyIs413) {
  start();
  auto c = client();
  const std::string body = "{\"command\":\"" + std::string(200 * 1024, 'a') + "\"}";
  auto r = c.Post("/api/command", auth(), body, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_EQ(queue.size(), 0u);
  // the limit is the body's, not a count of requests: a normal one right after is fine
  auto ok = c.Post("/api/command", auth(), R"({"command":"mute"})", "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 202);
}

TEST_F(WebTest, PathTraversalGives404) {
  start();
  const std::string t = "?" + tok();
  for (const std::string path : {"/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/..%2f..%2fetc%2fpasswd",
                                 "/%2E%2E%2F%2E%2E%2Fetc%2Fpasswd", "/app.js/../../../../etc/passwd", "/web/assist/index.html",
                                 "/index.html/", "//etc/passwd", "/./app.js", "/%00", "/CMakeLists.txt", "/app.js%00.png"}) {
    const std::string r = raw("GET " + path + t + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    // a NUL in the path: httplib drops the connection without an answer (-1 here); never the file
    const bool nul = path.find("%00") != std::string::npos;
    if (!nul || status_of(r) != -1) EXPECT_EQ(status_of(r), 404) << path << "\n" << r.substr(0, 200);
    EXPECT_EQ(r.find("root:"), std::string::npos) << path;
  }
}

TEST_F(WebTest, SettingsRefusedWithTheReasonOrQueued) {
  WebServerOptions o;
  o.settings.cycle_obstacle_s = 1.0;
  start(o);
  auto c = client();
  auto view = c.Get("/api/settings", auth());
  ASSERT_TRUE(view);
  ASSERT_EQ(view->status, 200);
  const auto j = nlohmann::json::parse(view->body);
  EXPECT_DOUBLE_EQ(j["settings"]["cycles.obstacle"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["settings"]["thresholds.walkable"].get<double>(), 0.4);

  auto bad = c.Post("/api/settings", auth(), R"({"cycles.obstacle": -1})", "application/json");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(bad->body.find("cycles.obstacle"), std::string::npos) << bad->body;
  auto bad_range = c.Post("/api/settings", auth(), R"({"thresholds.walkable": 1.5})", "application/json");
  ASSERT_TRUE(bad_range);
  EXPECT_EQ(bad_range->status, 400);
  EXPECT_NE(bad_range->body.find("thresholds.walkable"), std::string::npos) << bad_range->body;
  auto word = c.Post("/api/settings", auth(), R"({"cycles.walkable": "soon"})", "application/json");
  ASSERT_TRUE(word);
  EXPECT_EQ(word->status, 400);
  auto unknown = c.Post("/api/settings", auth(), R"({"cycles.obstacel": 1})", "application/json");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 400);
  EXPECT_NE(unknown->body.find("unknown setting 'cycles.obstacel'"), std::string::npos);
  auto bad_yaml = c.Post("/api/settings", auth(), R"({"yaml": "cycles: [1, 2"})", "application/json");
  ASSERT_TRUE(bad_yaml);
  EXPECT_EQ(bad_yaml->status, 400);
  auto bad_json = c.Post("/api/settings", auth(), "cycles.obstacle=2", "application/x-www-form-urlencoded");
  ASSERT_TRUE(bad_json);
  EXPECT_EQ(bad_json->status, 400);
  EXPECT_EQ(queue.size(), 0u);

  auto good = c.Post("/api/settings", auth(), R"({"cycles.obstacle": 1.5, "thresholds.obstacle_m": 1.2})", "application/json");
  ASSERT_TRUE(good);
  EXPECT_EQ(good->status, 202) << good->body;
  auto got = queue.drain();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].command, "settings");
  EXPECT_EQ(got[0].source, "web");
  const AssistSettings s = parse_assist_settings(got[0].say);
  EXPECT_DOUBLE_EQ(s.cycle_obstacle_s, 1.5);
  EXPECT_DOUBLE_EQ(s.obstacle_m, 1.2);
  EXPECT_DOUBLE_EQ(s.cycle_walkable_s, 2.0);  // the rest as it was

  // what the page shows follows the pipeline (on_settings); the YAML file is the settings in force
  server->on_settings(s);
  auto yaml = c.Get("/api/settings.yaml", auth());
  ASSERT_TRUE(yaml);
  EXPECT_EQ(yaml->status, 200);
  EXPECT_NE(yaml->get_header_value("Content-Disposition").find("attachment"), std::string::npos);
  EXPECT_DOUBLE_EQ(parse_assist_settings(yaml->body).cycle_obstacle_s, 1.5);
}

TEST_F(WebTest, FramesAsJpegAndLongPoll) {
  start();
  auto c = client();
  auto none = c.Get("/frame.jpg", auth());
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 204);
  feed(0);
  auto first = c.Get("/frame.jpg?head=transparency&opacity=80", auth());
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 200);
  EXPECT_EQ(first->get_header_value("Content-Type"), "image/jpeg");
  EXPECT_EQ(first->get_header_value("X-Walkable"), "0.100,0.500,0.200");
  const std::vector<uchar> bytes(first->body.begin(), first->body.end());
  const cv::Mat img = cv::imdecode(bytes, cv::IMREAD_COLOR);
  EXPECT_EQ(img.cols, 320);
  auto panels = c.Get("/frame.jpg?view=panels", auth());
  ASSERT_TRUE(panels);
  ASSERT_EQ(panels->status, 200);
  EXPECT_GT(cv::imdecode(std::vector<uchar>(panels->body.begin(), panels->body.end()), cv::IMREAD_COLOR).cols, 320);
  for (const char* bad : {"/frame.jpg?head=all", "/frame.jpg?opacity=200", "/frame.jpg?after=-1", "/frame.jpg?view=../x"}) {
    auto r = c.Get(bad, auth());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << bad;
  }
  // ?after=SEQ waits for the next frame
  const std::string seq = first->get_header_value("X-Frame-Seq");
  std::thread later([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    feed(1);
  });
  const auto t0 = std::chrono::steady_clock::now();
  auto next = c.Get(("/frame.jpg?after=" + seq).c_str(), auth());
  later.join();
  ASSERT_TRUE(next);
  EXPECT_EQ(next->status, 200);
  EXPECT_EQ(next->get_header_value("X-Frame-Index"), "1");
  EXPECT_GE(Ms(std::chrono::steady_clock::now() - t0).count(), 150);
}

TEST_F(WebTest, EventsArriveAsServerSentEvents) {
  start();
  server->on_event({{"session", {{"source", "replay:x"}}}});
  std::atomic<bool> got{false};
  std::string seen;
  std::thread reader([&] {
    auto c = client();
    c.Get("/events", auth(), [&](const char* data, size_t n) {
      seen.append(data, n);
      if (seen.find("event: message") != std::string::npos && seen.find("\n\n", seen.find("event: message")) != std::string::npos) {
        got = true;
        return false;
      }
      return true;
    });
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  server->on_event({{"t", 0.1}, {"frame", 1}, {"timing_ms", {{"decision", 0.1}}}});  // per-frame lines are left out
  server->on_event({{"t", 2.0}, {"function", "walkable"}, {"channel", "speech"}, {"text", "forward"}});
  for (int i = 0; i < 40 && !got; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_TRUE(got);
  if (!got) server->stop();  // ends the stream
  reader.join();
  EXPECT_NE(seen.find("event: session"), std::string::npos);  // the backlog of a new page
  EXPECT_EQ(seen.find("event: frame"), std::string::npos);
  EXPECT_NE(seen.find("\"text\":\"forward\""), std::string::npos);
  EXPECT_NE(seen.find("server_ms"), std::string::npos);
}

TEST_F(WebTest, StalledMjpegClientNeverBlocksOnFrame) {
  WebServerOptions o;
  o.write_timeout_s = 2;
  start(o);
  // the copies' own cost, with no client at all
  std::vector<double> alone;
  {
    const Frame f = noise_frame(0);
    const FrameSegmentation m = masks_for(f);
    for (int i = 0; i < 30; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      server->on_frame(f, m, FrameMeasures{}, "forward", {{"fps", 30}});
      alone.push_back(Ms(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(alone.begin(), alone.end());
  }
  feed(0);
  // a client that asks for the stream and never reads a byte (small receive buffer: it fills at once)
  const int fd = connect_raw(4096);
  ASSERT_GE(fd, 0);
  const std::string req = "GET /stream.mjpg?" + tok() + " HTTP/1.1\r\nHost: x\r\n\r\n";
  ASSERT_EQ(::send(fd, req.data(), req.size(), MSG_NOSIGNAL), static_cast<ssize_t>(req.size()));
  // and one that reads normally, to be sure frames were being sent all along
  std::atomic<size_t> received{0};
  std::atomic<bool> reading{true};
  std::thread reader([&] {
    auto c = client();
    c.Get(("/stream.mjpg?" + tok()).c_str(), [&](const char*, size_t n) {
      received += n;
      return reading.load();
    });
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::vector<double> ms;
  const Frame f = noise_frame(1);
  const FrameSegmentation m = masks_for(f);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);  // past the write timeout
  for (int i = 1; std::chrono::steady_clock::now() < until; ++i) {
    Frame fi = f;
    fi.index = i;
    const auto t0 = std::chrono::steady_clock::now();
    server->on_frame(fi, m, FrameMeasures{}, "forward", {{"fps", 30}});
    ms.push_back(Ms(std::chrono::steady_clock::now() - t0).count());
    std::this_thread::sleep_for(std::chrono::milliseconds(33));  // a 30 fps camera
  }
  reading = false;
  std::sort(ms.begin(), ms.end());
  const double median = ms[ms.size() / 2], worst = ms.back();
  std::printf("on_frame (320x240 + depth + masks): alone median %.3f ms; with a stalled MJPEG client and a reading one: "
              "%zu frames, median %.3f ms, max %.3f ms, the reading client got %zu bytes\n",
              alone[alone.size() / 2], ms.size(), median, worst, received.load());
  EXPECT_LT(median, 2.0);
  // (the rest over `alone` is the two cores shared with the readers' JPEG encoding: cold caches, preemption)
  // the copies only, never a wait on a client (a write to it blocks for write_timeout_s = 2 s); the
  // margin is for a shared 2-core machine's scheduling, where the readers' JPEG encoding competes
  EXPECT_LT(worst, 10.0);
  EXPECT_GT(received.load(), 20u * 1024);  // another client got frames meanwhile (many: noise JPEGs are big)
  // the server still answers at once
  auto c = client();
  const auto t0 = std::chrono::steady_clock::now();
  auto state = c.Get("/api/state", auth());
  ASSERT_TRUE(state);
  EXPECT_EQ(state->status, 200);
  EXPECT_LT(Ms(std::chrono::steady_clock::now() - t0).count(), 1000);
  reader.join();
  ::close(fd);
  const auto s0 = std::chrono::steady_clock::now();
  server->stop();
  EXPECT_LT(Ms(std::chrono::steady_clock::now() - s0).count(), 5000);
}

TEST_F(WebTest, MalformedRequestsNeverCrashIt) {
  WebServerOptions o;
  o.max_requests_per_s = 100000;  // this test is about parsing, not the rate limit
  start(o);
  const std::string t = tok();
  std::vector<std::string> bad = {
      "",
      "\r\n\r\n",
      "GARBAGE\r\n\r\n",
      "GET\r\n\r\n",
      "GET / HTTP/9.9\r\n\r\n",
      "GET /?" + t + " HTTP/1.1\r\n" + std::string(20000, 'X') + ": y\r\n\r\n",
      "GET /" + std::string(20000, 'a') + " HTTP/1.1\r\n\r\n",
      "POST /api/command?" + t + " HTTP/1.1\r\nContent-Length: -5\r\n\r\n{}",
      "POST /api/command?" + t + " HTTP/1.1\r\nContent-Length: 99999999999999999999\r\n\r\n{}",
      "POST /api/command?" + t + " HTTP/1.1\r\nContent-Length: 100\r\n\r\n{\"command\":",
      "POST /api/command?" + t + " HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\nabc\r\n0\r\n\r\n",
      "POST /api/settings?" + t + " HTTP/1.1\r\nContent-Length: 4\r\n\r\nnull",
      "POST /api/settings?" + t + " HTTP/1.1\r\nContent-Length: 23\r\n\r\n{\"yaml\":\"- - - [[[{{{\"}",
      "POST /api/settings?" + t + " HTTP/1.1\r\nContent-Length: 15\r\n\r\n{\"cycles\": {}}",
      "POST /api/command?" + t + " HTTP/1.1\r\nContent-Length: 22\r\n\r\n{\"command\":\"\\u0000m\"}",
      "GET /frame.jpg?" + t + "&after=99999999999999999999999 HTTP/1.1\r\n\r\n",
      "GET /frame.jpg?" + t + "&opacity=%ff%fe HTTP/1.1\r\n\r\n",
      "GET /%%%%%?" + t + " HTTP/1.1\r\n\r\n",
      "GET /?token=%zz HTTP/1.1\r\n\r\n",
      "GET /events?" + t + " HTTP/1.1\r\nLast-Event-ID: 999999999999999999999999\r\nConnection: close\r\n\r\n",
      "DELETE /api/command?" + t + " HTTP/1.1\r\n\r\n",
      "GET / HTTP/1.1\r\nHost: x\r\nRange: bytes=9-1\r\n\r\n",
  };
  std::mt19937 rng(7);
  for (int i = 0; i < 150; ++i) {
    std::string s(rng() % 600, '\0');
    for (char& ch : s) ch = static_cast<char>(rng() % 256);
    if (i % 3 == 0) s = "GET /?" + t + " HTTP/1.1\r\n" + s;
    if (i % 3 == 1) s = "POST /api/command?" + t + " HTTP/1.1\r\nContent-Length: " + std::to_string(s.size()) + "\r\n\r\n" + s;
    bad.push_back(s);
  }
  // in a burst, several connections at a time
  std::vector<std::thread> workers;
  std::atomic<int> five_hundred{0};
  for (int w = 0; w < 4; ++w)
    workers.emplace_back([&, w] {
      for (size_t i = w; i < bad.size(); i += 4) {
        const std::string r = raw(bad[i], true);
        if (status_of(r) >= 500) ++five_hundred;
      }
    });
  for (auto& th : workers) th.join();
  EXPECT_EQ(five_hundred.load(), 0);
  // still serving
  auto c = client();
  auto ok = c.Get("/api/state", auth());
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(queue.size(), 0u);
}

TEST_F(WebTest, RequestRateIsBounded) {
  WebServerOptions o;
  o.max_requests_per_s = 5;  // a burst of 20
  start(o);
  auto c = client();
  int refused = 0, served = 0;
  for (int i = 0; i < 40; ++i) {
    auto r = c.Get("/api/settings", auth());
    ASSERT_TRUE(r);
    (r->status == 429 ? refused : served) += 1;
  }
  EXPECT_GE(refused, 15);
  EXPECT_LE(served, 25);
}

}  // namespace
}  // namespace t4t
#endif
