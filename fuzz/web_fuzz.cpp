// libFuzzer target: HTTP requests to the phone page's server (src/assist/web/server.cpp), through
// a real socket: cpp-httplib's request parser and every route of ours (token check, rate limit,
// /api/command and /api/settings bodies, view parameters of /frame.jpg, the streams). The server
// runs in this process (so the sanitizers watch it) with one frame, event and settings fed in. An
// input is the raw bytes of one connection; "TOKEN" in them stands for the server's token. Every
// request must be answered or the connection closed; the server must keep serving.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <opencv2/core.hpp>

#include "fuzz_util.h"
#include "t4t/assist/web.h"
#include "t4t/core/error.h"

using namespace t4t;

namespace {
CommandQueue* g_queue = nullptr;
WebServer* g_server = nullptr;

int connect_to(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) fuzz::bug("socket");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) fuzz::bug("the server no longer accepts connections");
  timeval tv{0, 300 * 1000};  // a stream never ends by itself: 300 ms of it is enough
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  return fd;
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  WebServerOptions o;
  o.token = "0123456789abcdef0123456789abcdef";
  o.max_requests_per_s = 1e9;  // the fuzzer is one client sending as fast as it can
  o.write_timeout_s = 1;
  o.threads = 4;
  g_queue = new CommandQueue;
  g_server = new WebServer(o, g_queue);
  g_server->start();
  Frame f;
  f.index = 3;
  f.t = 0.3;
  f.bgr = cv::Mat(48, 64, CV_8UC3, cv::Scalar(40, 90, 140));
  f.depth_m = cv::Mat(48, 64, CV_32FC1, cv::Scalar(1.5f));
  FrameSegmentation m{cv::Mat(48, 64, CV_8UC1, cv::Scalar(1)), cv::Mat(48, 64, CV_8UC1, cv::Scalar(8))};
  FrameMeasures measures;
  measures.walkable = {0.1, 0.5, 0.2};
  g_server->on_frame(f, m, measures, "glass door, ahead", {{"fps", 10.0}, {"frames", 4}});
  g_server->on_event({{"t", 0.3}, {"event", "message"}, {"text", "glass door, ahead"}});
  g_server->on_settings(AssistSettings{});
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  for (size_t at; (at = bytes.find("TOKEN")) != std::string::npos;) bytes.replace(at, 5, g_server->token());
  const int fd = connect_to(g_server->port());
  size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<size_t>(n);
  }
  ::shutdown(fd, SHUT_WR);
  char buf[65536];
  size_t got = 0;
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0 || (got += static_cast<size_t>(n)) > (1u << 22)) break;
  }
  ::close(fd);
  g_queue->drain();
  return 0;
}
