// The capture thread: the inner source is read on its own thread and the newest frame wins, so the
// pipeline never works through a backlog; heartbeats say "nothing came" so that a stalled source
// is noticed (and announced) while it stalls.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "t4t/assist/source.h"

namespace t4t {

namespace {

using Clock = std::chrono::steady_clock;

class LatestFrameSource : public FrameSource {
 public:
  LatestFrameSource(std::unique_ptr<FrameSource> inner, bool pace, double heartbeat_s)
      : inner_(std::move(inner)), pace_(pace), heartbeat_s_(heartbeat_s > 0 ? heartbeat_s : 0.1) {
    has_depth_ = inner_->has_depth();
    has_masks_ = inner_->has_masks();
    depth_scale_ = inner_->depth_scale();
    describe_ = inner_->describe() + (pace_ ? " (played in real time, newest frame wins)" : " (newest frame wins)");
    start_ = Clock::now();
    worker_ = std::thread([this] { loop(); });
  }
  ~LatestFrameSource() override {
    stop_ = true;
    cv_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

  std::optional<Frame> next() override {
    std::unique_lock<std::mutex> lock(mu_);
    const bool got = cv_.wait_for(lock, std::chrono::duration<double>(heartbeat_s_),
                                  [this] { return slot_.has_value() || ended_; });
    if (got && slot_) {
      Frame f = std::move(*slot_);
      slot_.reset();
      f.dropped_before = replaced_;
      replaced_ = 0;
      last_t_ = f.t;
      return f;
    }
    if (ended_) return std::nullopt;
    Frame hb;
    hb.heartbeat = true;
    hb.index = -1;
    hb.name = "heartbeat";
    hb.t = now_locked();
    const double quiet = hb.t - (last_t_ ? *last_t_ : origin_t_.value_or(hb.t));
    hb.error = "no frame from the source for " + std::to_string(static_cast<int>(quiet * 1000)) + " ms";
    return hb;
  }
  bool has_depth() const override { return has_depth_; }
  bool has_masks() const override { return has_masks_; }
  bool has_timestamps() const override { return true; }
  double depth_scale() const override { return depth_scale_; }
  std::string describe() const override { return describe_; }
  std::optional<double> clock() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return now_locked();
  }

 private:
  // The source's time now: the inner source's own clock when it has one, else the first frame's
  // time plus the time since it was read.
  double now_locked() const {
    if (inner_clock_) return *inner_clock_ + std::chrono::duration<double>(Clock::now() - inner_clock_at_).count();
    const double since = std::chrono::duration<double>(Clock::now() - start_).count();
    return origin_t_.value_or(0) + since;
  }

  void loop() {
    while (!stop_) {
      std::optional<Frame> f;
      try {
        f = inner_->next();
      } catch (const std::exception& e) {  // a source must not throw for a frame; if one does, it is one bad frame
        f = Frame{};
        f->error = std::string("the source failed: ") + e.what();
        std::lock_guard<std::mutex> lock(mu_);
        f->t = now_locked();
      }
      if (!f) {
        std::lock_guard<std::mutex> lock(mu_);
        ended_ = true;
        cv_.notify_all();
        return;
      }
      const auto c = inner_->clock();
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (c) inner_clock_ = *c, inner_clock_at_ = Clock::now();
        if (!origin_t_ && !f->heartbeat) {
          origin_t_ = f->t;
          start_ = Clock::now();
        }
      }
      if (pace_ && !c && origin_t_) {
        // a recording: release the frame at its own time
        const double due = f->t - *origin_t_;
        while (!stop_) {
          const double now = std::chrono::duration<double>(Clock::now() - start_).count();
          if (now >= due) break;
          std::this_thread::sleep_for(std::chrono::duration<double>(std::min(0.02, due - now)));
        }
      }
      if (f->heartbeat) continue;  // our own heartbeats say the same
      std::lock_guard<std::mutex> lock(mu_);
      if (slot_) replaced_ += 1 + slot_->dropped_before;
      slot_ = std::move(*f);
      cv_.notify_all();
    }
  }

  std::unique_ptr<FrameSource> inner_;
  bool pace_;
  double heartbeat_s_;
  bool has_depth_ = false, has_masks_ = false;
  double depth_scale_ = 0;
  std::string describe_;

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::optional<Frame> slot_;
  int replaced_ = 0;
  bool ended_ = false;
  std::optional<double> origin_t_, last_t_, inner_clock_;
  Clock::time_point start_, inner_clock_at_;
  std::atomic<bool> stop_{false};
  std::thread worker_;
};

}  // namespace

std::unique_ptr<FrameSource> make_latest_frame_source(std::unique_ptr<FrameSource> inner, bool pace, double heartbeat_s) {
  return std::make_unique<LatestFrameSource>(std::move(inner), pace, heartbeat_s);
}

}  // namespace t4t
