// Fault injection: a source wrapper that drops, stalls, blackens, strips depth from, loses and
// slows the frames of any source over given intervals of its time (tests, sim-bench --faults).
// (nohaptic, the rumble device failing, is the pipeline's: it wraps the haptic sink.)
#include <cmath>

#include <opencv2/core.hpp>

#include "t4t/assist/source.h"
#include "t4t/core/error.h"

namespace t4t {

namespace {

constexpr const char* kFaultForm =
    "KIND:FROM-TO[:ARG] with KIND drop, stall, gone, black, nodepth, slow or nohaptic and seconds FROM < TO (e.g. "
    "stall:2-3.5)";

double number(const std::string& s, const std::string& part) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.empty() || used != s.size() || !std::isfinite(v) || v < 0)
    throw Error("--faults: '" + s + "' in '" + part + "' is not a number of seconds >= 0; expected " + kFaultForm);
  return v;
}

class FaultInjectingSource : public FrameSource {
 public:
  FaultInjectingSource(std::unique_ptr<FrameSource> inner, std::vector<InjectedFault> plan)
      : inner_(std::move(inner)), plan_(std::move(plan)) {}

  std::optional<Frame> next() override {
    std::optional<Frame> f = inner_->next();
    if (!f || f->heartbeat) return f;
    if (!t0_) t0_ = f->t;
    const double rel = f->t - *t0_;
    for (const auto& p : plan_) {
      if (rel + 1e-9 < p.from_s || rel >= p.to_s) continue;
      if (p.kind == "stall") {
        Frame hb;
        hb.heartbeat = true;
        hb.index = -1;
        hb.name = "heartbeat";
        hb.t = f->t;
        hb.error = "no frame from the source (injected stall)";
        return hb;
      }
      if (p.kind == "gone" || (p.kind == "drop" && (drop_count_++ % 3 != 2))) {
        Frame bad;
        bad.index = f->index;
        bad.name = f->name;
        bad.t = f->t;
        bad.error = "frame " + f->name + " could not be read (injected " + p.kind + ")";
        return bad;
      }
      if (p.kind == "black") {
        cv::Size size = f->size();
        if (!f->bgr.empty()) size = f->bgr.size();
        if (size.area() > 0) f->bgr = cv::Mat::zeros(size, CV_8UC3);
      }
      if (p.kind == "nodepth" && !f->depth_m.empty()) {
        f->depth_m.release();
        f->depth_error = "frame " + f->name + ": no depth (injected)";
      }
      if (p.kind == "slow") f->injected_delay_ms += p.arg > 0 ? p.arg : 800;
    }
    return f;
  }
  bool has_depth() const override { return inner_->has_depth(); }
  bool has_masks() const override { return inner_->has_masks(); }
  bool has_timestamps() const override { return inner_->has_timestamps(); }
  double depth_scale() const override { return inner_->depth_scale(); }
  std::string describe() const override { return inner_->describe() + " with injected faults"; }
  int size() const override { return inner_->size(); }
  std::optional<double> clock() const override { return inner_->clock(); }

 private:
  std::unique_ptr<FrameSource> inner_;
  std::vector<InjectedFault> plan_;
  std::optional<double> t0_;
  int drop_count_ = 0;
};

}  // namespace

std::vector<InjectedFault> parse_fault_plan(const std::string& text) {
  std::vector<InjectedFault> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    start = comma == std::string::npos ? text.size() + 1 : comma + 1;
    if (part.empty()) continue;
    const size_t c1 = part.find(':');
    if (c1 == std::string::npos) throw Error("--faults: '" + part + "' has no interval; expected " + kFaultForm);
    InjectedFault f;
    f.kind = part.substr(0, c1);
    bool known = false;
    for (const char* k : {"drop", "stall", "gone", "black", "nodepth", "slow", "nohaptic"}) known |= f.kind == k;
    if (!known) throw Error("--faults: unknown fault kind '" + f.kind + "' in '" + part + "'; expected " + kFaultForm);
    std::string rest = part.substr(c1 + 1);
    const size_t c2 = rest.find(':');
    if (c2 != std::string::npos) {
      f.arg = number(rest.substr(c2 + 1), part);
      rest = rest.substr(0, c2);
    }
    const size_t dash = rest.find('-');
    if (dash == std::string::npos) throw Error("--faults: '" + part + "' has no FROM-TO interval; expected " + kFaultForm);
    f.from_s = number(rest.substr(0, dash), part);
    f.to_s = number(rest.substr(dash + 1), part);
    if (!(f.to_s > f.from_s)) throw Error("--faults: in '" + part + "' TO must be after FROM; expected " + kFaultForm);
    out.push_back(f);
  }
  if (out.empty()) throw Error("--faults: '" + text + "' names no fault; expected " + kFaultForm);
  return out;
}

std::unique_ptr<FrameSource> make_fault_injecting_source(std::unique_ptr<FrameSource> inner,
                                                         std::vector<InjectedFault> plan) {
  return std::make_unique<FaultInjectingSource>(std::move(inner), std::move(plan));
}

}  // namespace t4t
