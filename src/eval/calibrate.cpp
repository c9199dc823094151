#include "t4t/eval/calibrate.h"

#include <cmath>
#include <limits>

#include "t4t/core/error.h"

namespace t4t {

LogitSamples::LogitSamples(int num_classes) : num_classes_(num_classes) {
  check(num_classes >= 1 && num_classes <= 1024, "logit samples need 1..1024 classes, got " + std::to_string(num_classes));
}

void LogitSamples::add_image(const float* logits, const int64_t* labels, int64_t pixels, int stride) {
  check(stride >= 1, "pixel stride must be >= 1, got " + std::to_string(stride));
  const int C = num_classes_;
  for (int64_t p = 0; p < pixels; p += stride)  // all or nothing: check before keeping any
    check(labels[p] < C, "label " + std::to_string(labels[p]) + " is outside 0.." + std::to_string(C - 1));
  for (int64_t p = 0; p < pixels; p += stride) {
    const int64_t l = labels[p];
    if (l < 0) continue;
    labels_.push_back(static_cast<int16_t>(l));
    for (int c = 0; c < C; ++c) logits_.push_back(logits[static_cast<int64_t>(c) * pixels + p]);
  }
}

ConfusionMatrix LogitSamples::confusion(const std::vector<double>& offsets) const {
  const int C = num_classes_;
  check(static_cast<int>(offsets.size()) == C,
        "offsets: " + std::to_string(offsets.size()) + " values for " + std::to_string(C) + " classes");
  ConfusionMatrix m(C);
  std::vector<int64_t>& counts = m.counts();
  for (int64_t p = 0; p < size(); ++p) {
    const float* l = logits(p);
    int best = 0;
    double best_value = l[0] + offsets[0];
    for (int c = 1; c < C; ++c) {
      const double v = l[c] + offsets[c];
      if (v > best_value) best_value = v, best = c;
    }
    ++counts[static_cast<size_t>(label(p)) * C + best];
  }
  return m;
}

namespace {

double mean_iou_of(const std::vector<int64_t>& counts, int C) {
  ConfusionMatrix m(C);
  m.counts() = counts;
  return m.mean_iou();
}

// The best offset for class `c` with the others fixed: candidate j is (j - zero) * step. Returns the
// candidate index and its mIoU; ties go to the candidate nearest the current one.
std::pair<int, double> best_offset_for_class(const LogitSamples& s, const std::vector<double>& offsets, int c,
                                             int candidates, int zero, double step, int current) {
  const int C = s.num_classes();
  const size_t CC = static_cast<size_t>(C) * C;
  // base: every pixel at its prediction for the lowest candidate; moves[j]: pixels that switch from
  // (label, other) to (label, c) once the offset reaches candidate j.
  std::vector<int64_t> base(CC, 0), moves(static_cast<size_t>(candidates) * CC, 0);
  const double lowest = (0 - zero) * step;
  for (int64_t p = 0; p < s.size(); ++p) {
    const float* l = s.logits(p);
    int other = -1;
    double other_value = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < C; ++k) {
      if (k == c) continue;
      const double v = l[k] + offsets[k];
      if (v > other_value) other_value = v, other = k;
    }
    const size_t row = static_cast<size_t>(s.label(p)) * C;
    if (other < 0) {  // a single class
      ++base[row + c];
      continue;
    }
    // pixel -> c when l[c] + t beats other_value (ties to the lower id): t > u, or t >= u when c < other
    const double u = other_value - l[c];
    auto wins = [&](double t) { return c < other ? l[c] + t >= other_value : l[c] + t > other_value; };
    if (wins(lowest)) {
      ++base[row + c];
      continue;
    }
    ++base[row + other];
    // first candidate that wins, if any: near (u - lowest) / step, checked exactly
    double jf = std::ceil((u - lowest) / step);
    if (!(jf < candidates + 1.0)) continue;
    int j = std::max(1, static_cast<int>(jf) - 1);
    while (j < candidates && !wins((j - zero) * step)) ++j;
    while (j > 1 && wins((j - 1 - zero) * step)) --j;
    if (j >= candidates) continue;
    moves[static_cast<size_t>(j) * CC + row + other] += 1;
  }
  int best = current;
  double best_miou = -1;
  std::vector<int64_t> counts = base;
  for (int j = 0; j < candidates; ++j) {
    const int64_t* mv = moves.data() + static_cast<size_t>(j) * CC;
    for (int label = 0; label < C; ++label)
      for (int k = 0; k < C; ++k) {
        const int64_t n = mv[static_cast<size_t>(label) * C + k];
        if (n == 0) continue;
        counts[static_cast<size_t>(label) * C + k] -= n;
        counts[static_cast<size_t>(label) * C + c] += n;
      }
    const double miou = mean_iou_of(counts, C);
    if (miou > best_miou + 1e-12 || (std::abs(miou - best_miou) <= 1e-12 && std::abs(j - current) < std::abs(best - current)))
      best_miou = miou, best = j;
  }
  return {best, best_miou};
}

}  // namespace

OffsetSearchResult search_class_offsets(const LogitSamples& samples, const OffsetSearchOptions& o) {
  check(samples.size() > 0, "no labelled pixels to calibrate on");
  check(o.step > 0 && std::isfinite(o.step), "offset step must be > 0, got " + std::to_string(o.step));
  check(o.max_offset >= 0 && o.max_offset <= 100, "maximum offset must be in 0..100, got " + std::to_string(o.max_offset));
  check(o.max_rounds >= 1, "at least one round is needed, got " + std::to_string(o.max_rounds));
  const int C = samples.num_classes();
  const int zero = static_cast<int>(std::floor(o.max_offset / o.step + 1e-9));
  const int candidates = 2 * zero + 1;
  std::vector<int> index(C, zero);  // each class's offset as a grid index
  auto offsets_of = [&] {
    std::vector<double> v(C);
    for (int c = 0; c < C; ++c) v[c] = (index[c] - zero) * o.step;
    return v;
  };
  OffsetSearchResult r;
  r.before = samples.confusion(offsets_of());
  r.miou_before = r.before.mean_iou();
  double current = r.miou_before;
  for (r.rounds = 1; r.rounds <= o.max_rounds; ++r.rounds) {
    bool changed = false;
    for (int c = 1; c < C; ++c) {
      const auto [j, miou] = best_offset_for_class(samples, offsets_of(), c, candidates, zero, o.step, index[c]);
      if (j != index[c] && miou > current + 1e-12) {
        index[c] = j;
        current = miou;
        changed = true;
      }
    }
    if (!changed) break;
  }
  r.rounds = std::min(r.rounds, o.max_rounds);
  r.offsets = offsets_of();
  r.after = samples.confusion(r.offsets);
  r.miou_after = r.after.mean_iou();
  return r;
}

}  // namespace t4t
