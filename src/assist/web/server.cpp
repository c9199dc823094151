// The phone page of `t4t assist --serve` (see t4t/assist/web.h): cpp-httplib, one thread per open
// connection from a fixed pool; the pipeline's observer calls only swap "latest" slots.
#include "t4t/assist/web.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include "t4t/assist/view.h"
#include "t4t/core/error.h"
#include "t4t/core/paths.h"
#include "t4t/data/classes.h"

#ifdef T4T_HAVE_HTTPLIB
#include <httplib.h>
#endif

namespace t4t {

bool web_server_available() {
#ifdef T4T_HAVE_HTTPLIB
  return true;
#else
  return false;
#endif
}

std::string random_token() {
  std::ifstream in("/dev/urandom", std::ios::binary);
  unsigned char bytes[16];
  if (!in.read(reinterpret_cast<char*>(bytes), sizeof bytes)) throw Error("cannot read /dev/urandom for the access token");
  std::string hex;
  for (unsigned char b : bytes) {
    char buf[3];
    std::snprintf(buf, sizeof buf, "%02x", b);
    hex += buf;
  }
  return hex;
}

void parse_serve_address(const std::string& spec, std::string& host, int& port) {
  const std::string forms = "expected PORT (on 127.0.0.1) or ADDR:PORT, e.g. 8080 or 0.0.0.0:8080";
  std::string h, p;
  if (!spec.empty() && spec[0] == '[') {
    const auto close = spec.find(']');
    if (close == std::string::npos || close + 1 >= spec.size() || spec[close + 1] != ':')
      throw Error("--serve '" + spec + "': " + forms);
    h = spec.substr(1, close - 1), p = spec.substr(close + 2);
  } else {
    const auto colon = spec.rfind(':');
    if (colon == std::string::npos) h = "127.0.0.1", p = spec;
    else h = spec.substr(0, colon), p = spec.substr(colon + 1);
  }
  if (h.empty() || p.empty() || p.size() > 5 || !std::all_of(p.begin(), p.end(), [](char c) { return c >= '0' && c <= '9'; }))
    throw Error("--serve '" + spec + "': " + forms);
  for (char c : h)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == ':' || c == '-'))
      throw Error("--serve '" + spec + "': '" + h + "' is not an address; " + forms);
  const int n = std::stoi(p);
  if (n > 65535) throw Error("--serve '" + spec + "': port " + p + " is over 65535");
  host = h, port = n;
}

bool is_loopback_address(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

namespace {

using Clock = std::chrono::steady_clock;

// What one frame left for the page: copies, so the pipeline's buffers are never shared.
struct Snapshot {
  uint64_t seq = 0;
  int index = 0;
  double t = 0;
  cv::Mat bgr, depth_m;
  FrameSegmentation masks;
  FrameMeasures measures;
  std::string last_message;
  nlohmann::json stats;
};

struct Event {
  uint64_t id = 0;
  std::string kind;  // message | command | prompt | fault | delivery | session | summary | other
  std::string data;  // the JSON line
};

std::string event_kind(const nlohmann::ordered_json& line) {
  if (!line.is_object()) return "other";
  if (line.contains("frame") && line.contains("timing_ms")) return "frame";
  if (line.contains("fault")) return "fault";
  if (line.contains("delivery")) return "delivery";
  if (line.contains("command")) return "command";
  if (line.contains("prompt")) return "prompt";
  if (line.contains("function") && line.contains("text")) return "message";
  if (line.contains("session")) return "session";
  if (line.contains("summary")) return "summary";
  return "other";
}

bool same_token(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char d = 0;
  for (size_t i = 0; i < a.size(); ++i) d |= static_cast<unsigned char>(a[i] ^ b[i]);
  return d == 0;
}

// The settings as a flat map "section.key" -> scalar, for the page.
nlohmann::ordered_json flat_settings(const AssistSettings& s) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  const YAML::Node root = YAML::Load(assist_settings_to_yaml(s));
  auto value = [](const YAML::Node& n) -> nlohmann::ordered_json {
    const std::string text = n.Scalar();
    if (text == "true") return true;
    if (text == "false") return false;
    try {
      size_t used = 0;
      const double v = std::stod(text, &used);
      if (used == text.size()) return v;
    } catch (...) {
    }
    return text;
  };
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (kv.second.IsScalar()) out[key] = value(kv.second);
    else if (kv.second.IsMap())
      for (const auto& inner : kv.second)
        if (inner.second.IsScalar()) out[key + "." + inner.first.as<std::string>()] = value(inner.second);
  }
  return out;
}

// The overlay the page shows by default: the colour frame with one head, both or none blended in.
cv::Mat overlay_image(const Snapshot& s, const std::string& head, double opacity) {
  const cv::Size size = !s.bgr.empty() ? s.bgr.size() : s.masks.general.size();
  cv::Mat out = !s.bgr.empty() ? s.bgr.clone() : cv::Mat(size, CV_8UC3, cv::Scalar(64, 64, 64));
  if (head == "none" || opacity <= 0) return out;
  static const auto& tset = class_set("trans10k");
  static const auto& gset = class_set("stanford2d3d");
  const bool general = (head == "both" || head == "general") && s.masks.general.size() == size;
  const bool trans = (head == "both" || head == "transparency") && s.masks.transparency.size() == size;
  const double a = std::clamp(opacity, 0.0, 1.0), at = std::min(1.0, a * 1.4);
  for (int y = 0; y < out.rows; ++y) {
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    const uint8_t* g = general ? s.masks.general.ptr<uint8_t>(y) : nullptr;
    const uint8_t* t = trans ? s.masks.transparency.ptr<uint8_t>(y) : nullptr;
    for (int x = 0; x < out.cols; ++x) {
      if (g && g[x] < gset.palette_rgb.size()) {
        const cv::Vec3b& p = gset.palette_rgb[g[x]];
        for (int c = 0; c < 3; ++c) o[x][c] = static_cast<uint8_t>((1 - a) * o[x][c] + a * p[2 - c]);
      }
      if (t && t[x] > 0 && t[x] < tset.palette_rgb.size()) {
        const cv::Vec3b& p = tset.palette_rgb[t[x]];
        for (int c = 0; c < 3; ++c) o[x][c] = static_cast<uint8_t>((1 - at) * o[x][c] + at * p[2 - c]);
      }
    }
  }
  return out;
}

nlohmann::ordered_json class_legend() {
  nlohmann::ordered_json out;
  for (const char* set : {"trans10k", "stanford2d3d"}) {
    const ClassSet& cs = class_set(set);
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (int i = 0; i < cs.num_classes(); ++i) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "#%02x%02x%02x", cs.palette_rgb[i][0], cs.palette_rgb[i][1], cs.palette_rgb[i][2]);
      list.push_back({{"id", i}, {"name", cs.class_names[i]}, {"colour", hex}});
    }
    out[std::string(set) == "trans10k" ? "transparency" : "general"] = list;
  }
  return out;
}

const char* const kCommands[] = {"mute", "unmute", "on obstacle", "off obstacle", "on transparency",
                                 "off transparency", "on walkable", "off walkable", "on object", "off object",
                                 "search CLASS", "search off", "count", "repeat", "status", "louder",
                                 "quieter", "faster", "slower"};

}  // namespace

struct WebServer::Impl {
  WebServerOptions opt;
  CommandQueue* commands = nullptr;
  std::string token;
  std::map<std::string, std::pair<std::string, std::string>> assets;  // path -> (content, type)
  std::atomic<bool> stopping{false};
  std::atomic<bool> started{false};

  // latest frame
  std::mutex frame_mu;
  std::condition_variable frame_cv;
  std::shared_ptr<const Snapshot> latest;
  std::shared_ptr<Snapshot> spare;  // a former latest no client holds: its buffers are reused
  uint64_t seq = 0;

  // rendered JPEGs of the latest frame, by view parameters
  std::mutex render_mu;
  uint64_t render_seq = 0;
  std::map<std::string, std::shared_ptr<const std::string>> rendered;

  // event-log lines (frame lines left out), newest last
  std::mutex ev_mu;
  std::condition_variable ev_cv;
  std::deque<Event> events;
  uint64_t next_event_id = 1;
  static constexpr size_t kMaxEvents = 512;

  // settings: in force (as the pipeline last said) and last accepted from the page
  std::mutex set_mu;
  AssistSettings current, requested;
  uint64_t settings_version = 1;

  // per-address token buckets
  std::mutex rl_mu;
  struct Bucket {
    double tokens = 0;
    Clock::time_point last;
  };
  std::map<std::string, Bucket> buckets;

  std::atomic<int> streams{0};
  std::atomic<uint64_t> commands_queued{0};

#ifdef T4T_HAVE_HTTPLIB
  httplib::Server svr;
#endif
  std::thread thread;
  int bound_port = 0;

  bool rate_ok(const std::string& addr) {
    std::lock_guard<std::mutex> lock(rl_mu);
    const auto now = Clock::now();
    const double burst = opt.max_requests_per_s * 4;
    if (buckets.size() > 4096) buckets.clear();
    auto [it, fresh] = buckets.try_emplace(addr);
    Bucket& b = it->second;
    if (fresh) b.tokens = burst, b.last = now;
    b.tokens = std::min(burst, b.tokens + std::chrono::duration<double>(now - b.last).count() * opt.max_requests_per_s);
    b.last = now;
    if (b.tokens < 1) return false;
    b.tokens -= 1;
    return true;
  }

  std::shared_ptr<const Snapshot> snapshot(uint64_t* seq_out = nullptr) {
    std::lock_guard<std::mutex> lock(frame_mu);
    if (seq_out) *seq_out = seq;
    return latest;
  }

  // Waits (on a server thread) for a frame newer than `after`; null on timeout or stop.
  std::shared_ptr<const Snapshot> wait_frame(uint64_t after, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(frame_mu);
    frame_cv.wait_for(lock, timeout, [&] { return stopping.load() || seq > after; });
    if (stopping || seq <= after) return nullptr;
    return latest;
  }

  AssistSettings settings_now() {
    std::lock_guard<std::mutex> lock(set_mu);
    return current;
  }

  std::shared_ptr<const std::string> jpeg(const std::shared_ptr<const Snapshot>& s, const std::string& view,
                                          const std::string& head, int opacity) {
    const std::string key = view + "/" + head + "/" + std::to_string(opacity);
    std::lock_guard<std::mutex> lock(render_mu);  // one render per frame and parameters
    if (render_seq != s->seq) rendered.clear(), render_seq = s->seq;
    auto it = rendered.find(key);
    if (it != rendered.end()) return it->second;
    cv::Mat img;
    if (view == "panels") {
      const cv::Mat bgr = s->bgr;
      img = render_view(bgr, s->masks, s->depth_m, s->measures, settings_now(), s->last_message);
    } else {
      img = overlay_image(*s, head, opacity / 100.0);
    }
    std::vector<uchar> buf;
    cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, opt.jpeg_quality});
    auto out = std::make_shared<const std::string>(buf.begin(), buf.end());
    if (rendered.size() > 16) rendered.clear();
    rendered[key] = out;
    return out;
  }

  nlohmann::json stats_json(const Snapshot& s) {
    nlohmann::json j = s.stats.is_object() ? s.stats : nlohmann::json::object();
    j["seq"] = s.seq;
    j["frame"] = s.index;
    j["t"] = s.t;
    j["last_message"] = s.last_message;
    j["walkable"] = {s.measures.walkable[0], s.measures.walkable[1], s.measures.walkable[2]};
    if (s.measures.obstacle_depth_m) j["obstacle_depth_m"] = *s.measures.obstacle_depth_m;
    j["has_depth"] = s.measures.has_depth;
    return j;
  }

  nlohmann::ordered_json settings_json() {
    AssistSettings cur, req;
    {
      std::lock_guard<std::mutex> lock(set_mu);
      cur = current, req = requested;
    }
    const std::string yaml = assist_settings_to_yaml(cur);
    return {{"settings", flat_settings(cur)}, {"yaml", yaml}, {"pending", assist_settings_to_yaml(req) != yaml}};
  }

  // Validates a settings change from the page; "" and the YAML queued, or the reason it was refused.
  std::string change_settings(const nlohmann::json& body, std::string& yaml_out) {
    if (!body.is_object() || body.empty()) return "expected a JSON object: {\"cycles.obstacle\": 1.5, ...} or {\"yaml\": \"...\"}";
    std::string text;
    if (body.contains("yaml")) {
      if (body.size() != 1 || !body["yaml"].is_string()) return "\"yaml\" must be a string and alone";
      text = body["yaml"].get<std::string>();
    } else {
      AssistSettings base;
      {
        std::lock_guard<std::mutex> lock(set_mu);
        base = requested;
      }
      YAML::Node root = YAML::Load(assist_settings_to_yaml(base));
      for (const auto& [key, value] : body.items()) {
        const auto dot = key.find('.');
        const std::string section = key.substr(0, dot), name = dot == std::string::npos ? "" : key.substr(dot + 1);
        YAML::Node node;
        if (name.empty()) {
          if (!root[section] || !root[section].IsScalar()) return "unknown setting '" + key + "'";
          node = root[section];
        } else {
          if (!root[section] || !root[section].IsMap() || !root[section][name] || !root[section][name].IsScalar())
            return "unknown setting '" + key + "'";
          node = root[section][name];
        }
        if (value.is_boolean()) node = value.get<bool>();
        else if (value.is_number_integer()) node = value.get<long long>();
        else if (value.is_number()) node = value.get<double>();
        else if (value.is_string() && value.get<std::string>().size() <= 200) node = value.get<std::string>();
        else return "setting '" + key + "': expected a number, true/false or a short text";
      }
      YAML::Emitter e;
      e << root;
      text = e.c_str();
      text += "\n";
    }
    AssistSettings parsed;
    try {
      parsed = parse_assist_settings(text, "web settings");
    } catch (const std::exception& e) {
      return e.what();
    }
    {
      std::lock_guard<std::mutex> lock(set_mu);
      requested = parsed;
    }
    yaml_out = assist_settings_to_yaml(parsed);
    return "";
  }

  std::string sse(const Event& e) { return "id: " + std::to_string(e.id) + "\nevent: " + e.kind + "\ndata: " + e.data + "\n\n"; }

#ifdef T4T_HAVE_HTTPLIB
  void routes();
#endif
};

WebServer::WebServer(WebServerOptions options, CommandQueue* commands) : impl_(std::make_unique<Impl>()) {
  impl_->opt = std::move(options);
  impl_->commands = commands;
  impl_->token = impl_->opt.token.empty() ? random_token() : impl_->opt.token;
  impl_->current = impl_->requested = impl_->opt.settings;
}

WebServer::~WebServer() { stop(); }

int WebServer::port() const { return impl_->bound_port; }
const std::string& WebServer::token() const { return impl_->token; }
std::string WebServer::url() const {
  const std::string& h = impl_->opt.host;
  const std::string host = h.find(':') != std::string::npos ? "[" + h + "]" : h;
  return "http://" + host + ":" + std::to_string(impl_->bound_port) + "/?token=" + impl_->token;
}

void WebServer::on_frame(const Frame& frame, const FrameSegmentation& masks, const FrameMeasures& measures,
                         const std::string& last_message, const nlohmann::json& stats) {
  Impl& m = *impl_;
  if (m.stopping) return;
  // Copies first (no lock held: nothing waits on them), then one pointer swap under the lock. The
  // copies go into the buffers of a snapshot no client holds any more, so no allocation either.
  std::shared_ptr<Snapshot> s;
  {
    std::lock_guard<std::mutex> lock(m.frame_mu);
    s = std::move(m.spare);
  }
  if (!s) s = std::make_shared<Snapshot>();
  s->index = frame.index;
  s->t = frame.t;
  auto copy = [](const cv::Mat& from, cv::Mat& to) {
    if (from.empty()) to.release();
    else from.copyTo(to);
  };
  copy(frame.bgr, s->bgr);
  copy(frame.depth_m, s->depth_m);
  copy(masks.transparency, s->masks.transparency);
  copy(masks.general, s->masks.general);
  s->measures = measures;
  s->last_message = last_message;
  s->stats = stats;
  std::shared_ptr<const Snapshot> old;
  {
    std::lock_guard<std::mutex> lock(m.frame_mu);
    s->seq = ++m.seq;
    old = std::move(m.latest);
    m.latest = std::move(s);
    // the one before, when no client holds it, is the next frame's buffers
    if (old && old.use_count() == 1) m.spare = std::const_pointer_cast<Snapshot>(std::move(old));
  }
  m.frame_cv.notify_all();
}

void WebServer::on_event(const nlohmann::ordered_json& line) {
  Impl& m = *impl_;
  const std::string kind = event_kind(line);
  if (kind == "frame" || m.stopping) return;  // per-frame lines come as the stats instead
  Event e;
  e.kind = kind;
  nlohmann::ordered_json copy = line;
  // the server's wall clock when the pipeline wrote it (ms since the epoch): the page's delay
  copy["server_ms"] = std::chrono::duration_cast<std::chrono::milliseconds>(
                          std::chrono::system_clock::now().time_since_epoch()).count();
  e.data = copy.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  {
    std::lock_guard<std::mutex> lock(m.ev_mu);
    e.id = m.next_event_id++;
    m.events.push_back(std::move(e));
    if (m.events.size() > Impl::kMaxEvents) m.events.pop_front();
  }
  m.ev_cv.notify_all();
}

void WebServer::on_settings(const AssistSettings& settings) {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lock(m.set_mu);
    m.current = m.requested = settings;
    ++m.settings_version;
  }
  m.ev_cv.notify_all();
}

#ifdef T4T_HAVE_HTTPLIB

namespace {

void send_json(httplib::Response& res, int status, const nlohmann::ordered_json& j) {
  res.status = status;
  res.set_content(j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace), "application/json");
}

int int_param(const httplib::Request& req, const std::string& name, int def, int lo, int hi, bool& bad) {
  if (!req.has_param(name.c_str())) return def;
  const std::string v = req.get_param_value(name.c_str());
  if (v.empty() || v.size() > 9 || !std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    bad = true;
    return def;
  }
  const int n = std::stoi(v);
  if (n < lo || n > hi) bad = true;
  return std::clamp(n, lo, hi);
}

// The view parameters of /frame.jpg and /stream.mjpg; "" or the reason they are bad.
std::string view_params(const httplib::Request& req, std::string& view, std::string& head, int& opacity) {
  view = req.has_param("view") ? req.get_param_value("view") : "overlay";
  head = req.has_param("head") ? req.get_param_value("head") : "both";
  bool bad = false;
  opacity = int_param(req, "opacity", 50, 0, 100, bad);
  if (view != "overlay" && view != "panels") return "view must be overlay or panels";
  if (head != "both" && head != "transparency" && head != "general" && head != "none")
    return "head must be both, transparency, general or none";
  if (bad) return "opacity must be 0..100";
  return "";
}

void frame_headers(httplib::Response& res, const Snapshot& s) {
  char walk[96];
  std::snprintf(walk, sizeof walk, "%.3f,%.3f,%.3f", s.measures.walkable[0], s.measures.walkable[1], s.measures.walkable[2]);
  res.set_header("X-Frame-Seq", std::to_string(s.seq));
  res.set_header("X-Frame-Index", std::to_string(s.index));
  res.set_header("X-Frame-T", std::to_string(s.t));
  res.set_header("X-Walkable", walk);
}

// Decrements the open-stream count when the stream's response goes away.
struct StreamSlot {
  std::atomic<int>& n;
  explicit StreamSlot(std::atomic<int>& c) : n(c) {}
  ~StreamSlot() { --n; }
};

}  // namespace

void WebServer::Impl::routes() {
  svr.new_task_queue = [n = opt.threads] { return new httplib::ThreadPool(static_cast<size_t>(std::max(2, n))); };
  svr.set_payload_max_length(opt.max_body_bytes);
  svr.set_read_timeout(5, 0);
  svr.set_write_timeout(opt.write_timeout_s, 0);
  svr.set_keep_alive_timeout(2);
  svr.set_keep_alive_max_count(1000);
  svr.set_default_headers({{"Cache-Control", "no-store"},
                           {"X-Content-Type-Options", "nosniff"},
                           {"Referrer-Policy", "no-referrer"},
                           {"X-Frame-Options", "DENY"}});

  svr.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (!rate_ok(req.remote_addr)) {
      send_json(res, 429, {{"error", "too many requests; slow down"}});
      return httplib::Server::HandlerResponse::Handled;
    }
    std::string given = req.get_param_value("token");
    if (given.empty()) given = req.get_header_value("X-T4T-Token");
    if (!same_token(given, token)) {
      send_json(res, 403, {{"error", given.empty() ? "an access token is needed: open the URL that t4t printed at start"
                                                   : "wrong access token"}});
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  svr.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) {
      const char* what = res.status == 404 ? "not found" : res.status == 413 ? "request too large" : "bad request";
      send_json(res, res.status, {{"error", what}});
    }
  });
  svr.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "internal error";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    send_json(res, 500, {{"error", what}});
  });

  // the page: its three assets, nothing else from the disk
  auto asset = [this](const std::string& name) {
    return [this, name](const httplib::Request&, httplib::Response& res) {
      const auto& [content, type] = assets.at(name);
      if (name == "index.html") {
        std::string page = content;
        for (size_t at; (at = page.find("__T4T_TOKEN__")) != std::string::npos;) page.replace(at, 13, token);
        res.set_content(page, type.c_str());
        res.set_header("Content-Security-Policy",
                       "default-src 'self'; img-src 'self' blob: data:; connect-src 'self'; style-src 'self'; "
                       "script-src 'self'; frame-ancestors 'none'");
      } else {
        res.set_content(content, type.c_str());
      }
    };
  };
  svr.Get("/", asset("index.html"));
  svr.Get(R"(/index\.html)", asset("index.html"));
  svr.Get(R"(/app\.js)", asset("app.js"));
  svr.Get(R"(/style\.css)", asset("style.css"));

  svr.Get(R"(/frame\.jpg)", [this](const httplib::Request& req, httplib::Response& res) {
    std::string view, head;
    int opacity = 50;
    const std::string why = view_params(req, view, head, opacity);
    if (!why.empty()) return send_json(res, 400, {{"error", why}});
    std::shared_ptr<const Snapshot> s;
    if (req.has_param("after")) {
      const std::string a = req.get_param_value("after");
      if (a.empty() || a.size() > 19 || !std::all_of(a.begin(), a.end(), [](char c) { return c >= '0' && c <= '9'; }))
        return send_json(res, 400, {{"error", "after must be a frame sequence number"}});
      s = wait_frame(std::stoull(a), std::chrono::milliseconds(2000));
    } else {
      s = snapshot();
    }
    if (!s) {
      res.status = 204;
      return;
    }
    frame_headers(res, *s);
    const auto jpg = jpeg(s, view, head, opacity);
    res.set_content(*jpg, "image/jpeg");
  });

  svr.Get(R"(/stream\.mjpg)", [this](const httplib::Request& req, httplib::Response& res) {
    std::string view, head;
    int opacity = 50;
    const std::string why = view_params(req, view, head, opacity);
    if (!why.empty()) return send_json(res, 400, {{"error", why}});
    if (++streams > opt.max_streams) {
      --streams;
      return send_json(res, 503, {{"error", "too many open streams"}});
    }
    auto slot = std::make_shared<StreamSlot>(streams);
    auto last = std::make_shared<uint64_t>(0);
    res.set_chunked_content_provider(
        "multipart/x-mixed-replace; boundary=t4tframe",
        [this, slot, last, view, head, opacity](size_t, httplib::DataSink& sink) {
          auto s = wait_frame(*last, std::chrono::milliseconds(1000));
          if (stopping) {
            sink.done();
            return true;
          }
          if (!s) return true;  // no new frame yet: called again
          *last = s->seq;
          const auto jpg = jpeg(s, view, head, opacity);
          const std::string head_part = "--t4tframe\r\nContent-Type: image/jpeg\r\nContent-Length: " +
                                        std::to_string(jpg->size()) + "\r\nX-Frame-Seq: " + std::to_string(s->seq) +
                                        "\r\n\r\n";
          return sink.write(head_part.data(), head_part.size()) && sink.write(jpg->data(), jpg->size()) &&
                 sink.write("\r\n", 2);
        });
  });

  svr.Get("/events", [this](const httplib::Request& req, httplib::Response& res) {
    if (++streams > opt.max_streams) {
      --streams;
      return send_json(res, 503, {{"error", "too many open streams"}});
    }
    struct State {
      uint64_t last_id = 0, frame_seq = 0, settings_version = 0;
      Clock::time_point stats_at{}, ping_at = Clock::now();
      bool first = true;
    };
    auto st = std::make_shared<State>();
    const std::string resume = req.get_header_value("Last-Event-ID");
    if (!resume.empty() && resume.size() < 19 && std::all_of(resume.begin(), resume.end(), [](char c) { return c >= '0' && c <= '9'; }))
      st->last_id = std::stoull(resume);
    else {
      std::lock_guard<std::mutex> lock(ev_mu);  // a new page: the last few events as a backlog
      st->last_id = events.size() > 20 ? events[events.size() - 21].id : (events.empty() ? 0 : events.front().id - 1);
    }
    auto slot = std::make_shared<StreamSlot>(streams);
    res.set_header("X-Accel-Buffering", "no");
    res.set_chunked_content_provider("text/event-stream", [this, slot, st](size_t, httplib::DataSink& sink) {
      std::string out;
      if (st->first) out += "retry: 2000\n\n", st->first = false;
      uint64_t version;
      {
        std::unique_lock<std::mutex> lock(ev_mu);
        ev_cv.wait_for(lock, std::chrono::milliseconds(250), [&] {
          return stopping.load() || (!events.empty() && events.back().id > st->last_id);
        });
        if (!events.empty() && events.front().id > st->last_id + 1)
          out += "event: gap\ndata: {\"missed\":" + std::to_string(events.front().id - st->last_id - 1) + "}\n\n";
        for (const Event& e : events)
          if (e.id > st->last_id) out += sse(e), st->last_id = e.id;
      }
      if (stopping) {
        if (!out.empty()) sink.write(out.data(), out.size());
        sink.done();
        return true;
      }
      {
        std::lock_guard<std::mutex> lock(set_mu);
        version = settings_version;
      }
      if (version != st->settings_version) {
        st->settings_version = version;
        out += "event: settings\ndata: " + settings_json().dump() + "\n\n";
      }
      const auto now = Clock::now();
      uint64_t fseq = 0;
      auto s = snapshot(&fseq);
      if (s && fseq != st->frame_seq && now - st->stats_at >= std::chrono::milliseconds(500)) {
        st->frame_seq = fseq, st->stats_at = now;
        out += "event: stats\ndata: " + stats_json(*s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n\n";
      }
      if (out.empty() && now - st->ping_at > std::chrono::seconds(10)) out = ": ping\n\n";
      if (out.empty()) return true;
      st->ping_at = now;
      return sink.write(out.data(), out.size());
    });
  });

  svr.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
    auto s = snapshot();
    nlohmann::ordered_json j;
    j["stats"] = s ? stats_json(*s) : nlohmann::json(nullptr);
    j["settings"] = settings_json();
    j["commands"] = std::vector<std::string>(std::begin(kCommands), std::end(kCommands));
    j["classes"] = class_legend();
    j["objects"] = object_names();
    j["commands_queued"] = commands_queued.load();
    send_json(res, 200, j);
  });

  svr.Post("/api/command", [this](const httplib::Request& req, httplib::Response& res) {
    nlohmann::json body;
    try {
      body = nlohmann::json::parse(req.body);
    } catch (const std::exception& e) {
      return send_json(res, 400, {{"error", std::string("bad JSON: ") + e.what()}});
    }
    if (!body.is_object() || !body.contains("command") || !body["command"].is_string())
      return send_json(res, 400, {{"error", "expected {\"command\": \"mute\"}"}});
    std::string cmd = body["command"].get<std::string>();
    if (cmd.size() > 100) return send_json(res, 400, {{"error", "command too long"}});
    for (char c : cmd)
      if (static_cast<unsigned char>(c) < 0x20) return send_json(res, 400, {{"error", "control characters in the command"}});
    const auto b = cmd.find_first_not_of(' '), e = cmd.find_last_not_of(' ');
    cmd = b == std::string::npos ? "" : cmd.substr(b, e - b + 1);
    const std::string why = check_command(cmd);
    if (!why.empty()) return send_json(res, 400, {{"error", why}});
    if (!commands) return send_json(res, 503, {{"error", "no pipeline to command"}});
    commands->push(ControlCommand{0, cmd, "web", ""});
    ++commands_queued;
    send_json(res, 202, {{"queued", cmd}});
  });

  svr.Get("/api/settings", [this](const httplib::Request&, httplib::Response& res) { send_json(res, 200, settings_json()); });
  svr.Get(R"(/api/settings\.yaml)", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Content-Disposition", "attachment; filename=\"assist.yaml\"");
    res.set_content(assist_settings_to_yaml(settings_now()), "application/yaml");
  });
  svr.Post("/api/settings", [this](const httplib::Request& req, httplib::Response& res) {
    nlohmann::json body;
    try {
      body = nlohmann::json::parse(req.body);
    } catch (const std::exception& e) {
      return send_json(res, 400, {{"error", std::string("bad JSON: ") + e.what()}});
    }
    std::string yaml;
    std::string why;
    try {
      why = change_settings(body, yaml);
    } catch (const std::exception& e) {
      why = e.what();
    }
    if (!why.empty()) return send_json(res, 400, {{"error", why}});
    if (!commands) return send_json(res, 503, {{"error", "no pipeline to change"}});
    commands->push(ControlCommand{0, "settings", "web", yaml});
    ++commands_queued;
    send_json(res, 202, {{"queued", "settings"}, {"yaml", yaml}});
  });
}

#endif  // T4T_HAVE_HTTPLIB

void WebServer::start() {
#ifndef T4T_HAVE_HTTPLIB
  throw Error("--serve: this t4t was built without cpp-httplib; install libcpp-httplib-dev (scripts/install_deps.sh) "
              "and rebuild");
#else
  Impl& m = *impl_;
  if (m.started) return;
  std::filesystem::path dir = m.opt.assets_dir.empty() ? web_assets_dir() : m.opt.assets_dir;
  const std::pair<const char*, const char*> names[] = {{"index.html", "text/html; charset=utf-8"},
                                                       {"app.js", "text/javascript; charset=utf-8"},
                                                       {"style.css", "text/css; charset=utf-8"}};
  for (const auto& [name, type] : names) {
    std::ifstream in(dir / name, std::ios::binary);
    if (!in) throw Error("--serve: cannot read the page's asset " + (dir / name).string());
    std::ostringstream ss;
    ss << in.rdbuf();
    m.assets[name] = {ss.str(), type};
  }
  m.routes();
  if (m.opt.port == 0) {
    m.bound_port = m.svr.bind_to_any_port(m.opt.host);
    if (m.bound_port <= 0) throw Error("--serve: cannot listen on " + m.opt.host + " (not an address of this machine?)");
  } else {
    if (!m.svr.bind_to_port(m.opt.host, m.opt.port))
      throw Error("--serve: cannot listen on " + m.opt.host + ":" + std::to_string(m.opt.port) +
                  " (in use, or not an address of this machine)");
    m.bound_port = m.opt.port;
  }
  m.started = true;
  m.thread = std::thread([&m] {
    if (!m.svr.listen_after_bind() && !m.stopping) spdlog::error("--serve: the web server stopped");
  });
  // stop() works only on a running server: wait until it listens
  for (int i = 0; i < 500 && !m.svr.is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(2));
#endif
}

void WebServer::stop() {
  Impl& m = *impl_;
  if (!m.started || m.stopping.exchange(true)) return;
  m.frame_cv.notify_all();
  m.ev_cv.notify_all();
#ifdef T4T_HAVE_HTTPLIB
  m.svr.stop();
#endif
  if (m.thread.joinable()) m.thread.join();
}

}  // namespace t4t
