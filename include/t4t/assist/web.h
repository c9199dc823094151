#pragma once
// `t4t assist --serve ADDR:PORT`: a small embedded HTTP server (cpp-httplib) with one page that shows
// and controls the running system, for a sighted helper or a partially sighted user on a phone:
//   live view     the colour frame with the masks overlaid (head and opacity chosen on the page), the
//                 walkable thirds, the last message in large text; JPEG long-polling or MJPEG
//   live events   messages, commands, prompts and faults as they happen (Server-Sent Events), with
//                 the live figures (fps, latency median/p95, dropped frames)
//   controls      every live command, pushed into the pipeline's command queue with source "web"
//   settings      cycles and thresholds, validated as a settings file is; downloadable as YAML
// The server is an AssistObserver: the pipeline's calls only copy into "latest" slots under a
// mutex and return; rendering, JPEG encoding and every write to a client happen on the server's
// own threads, so a slow or gone client drops frames and never delays the walker's feedback.
//
// Security: every request carries the access token (128 random bits from /dev/urandom, hex) as
// ?token=... or the header X-T4T-Token (403 otherwise); only the page's three assets are served
// (names fixed here, read once at start from the asset folder); bodies over max_body_bytes get 413,
// more than max_requests_per_s from one address 429, anything malformed 4xx.
//
// HTTP API (all need the token):
//   GET  /                 the page (also /index.html); /app.js, /style.css its assets
//   GET  /frame.jpg        the newest frame as JPEG; ?after=SEQ waits (up to 2 s) for a newer one
//                          (204 when none came); ?view=overlay|panels, head=both|transparency|general|none,
//                          opacity=0..100. Headers X-Frame-Seq, X-Frame-Index, X-Frame-T, X-Walkable.
//   GET  /stream.mjpg      the same as multipart/x-mixed-replace (each new frame once)
//   GET  /events           Server-Sent Events: message, command, prompt, fault, delivery, session,
//                          summary (event-log lines), stats (live figures), settings; Last-Event-ID resumes
//   GET  /api/state        {"stats", "last_message", "frame", "settings", "commands"}
//   POST /api/command      {"command": "mute"} -> 202 {"queued": ...}; a command the engine does not
//                          know -> 400 {"error": reason} (check_command), nothing queued
//   GET  /api/settings     {"settings": {"cycles.obstacle": 1.0, ...}, "yaml": "..."}
//   POST /api/settings     {"cycles.obstacle": 1.5, ...} or {"yaml": "..."}: validated by
//                          parse_assist_settings (400 with the reason), then queued as a "settings" command
//   GET  /api/settings.yaml  the settings as a YAML file (attachment)
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>

#include "t4t/assist/control.h"
#include "t4t/assist/pipeline.h"
#include "t4t/assist/settings.h"

namespace t4t {

struct WebServerOptions {
  std::string host = "127.0.0.1";
  int port = 0;                         // 0: any free port (port() says which)
  std::string token;                    // "" = a fresh random one (random_token())
  std::filesystem::path assets_dir;     // "" = web_assets_dir() (t4t/core/paths.h)
  AssistSettings settings;              // the settings at the start (on_settings keeps them current)
  size_t max_body_bytes = 64 * 1024;    // larger request bodies: 413
  double max_requests_per_s = 40;       // per client address, with a burst of 4x that; over: 429
  int max_streams = 8;                  // open /events and /stream.mjpg connections together; over: 503
  int threads = 16;                     // connection threads (one per open connection)
  int jpeg_quality = 75;
  int write_timeout_s = 3;              // a client that takes no data this long is dropped
};

// Whether this build has the server (cpp-httplib was found at build time).
bool web_server_available();
// 128 bits from /dev/urandom as 32 hex digits; throws t4t::Error when it cannot be read.
std::string random_token();
// "PORT" (binds 127.0.0.1) or "ADDR:PORT" ("[v6]:PORT" too); throws t4t::Error on anything else.
void parse_serve_address(const std::string& spec, std::string& host, int& port);
bool is_loopback_address(const std::string& host);

class WebServer : public AssistObserver {
 public:
  // `commands`: where the page's commands go (the pipeline's AssistOptions::extra_commands).
  WebServer(WebServerOptions options, CommandQueue* commands);
  ~WebServer() override;
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  // Reads the assets, binds and serves on a thread of its own; throws t4t::Error (why) on failure
  // (no cpp-httplib in this build, a missing asset, the address in use).
  void start();
  void stop();  // wakes every stream, closes the connections, joins; idempotent
  int port() const;
  const std::string& token() const;
  std::string url() const;  // http://HOST:PORT/?token=...

  void on_frame(const Frame& frame, const FrameSegmentation& masks, const FrameMeasures& measures,
                const std::string& last_message, const nlohmann::json& stats) override;
  void on_event(const nlohmann::ordered_json& line) override;
  void on_settings(const AssistSettings& settings) override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace t4t
