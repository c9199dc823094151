#include "t4t/assist/measures.h"

#include <algorithm>
#include <cctype>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "t4t/core/error.h"
#include "t4t/data/classes.h"

namespace t4t {

const char* third_name(int third) {
  static const char* names[kNumThirds] = {"left", "forward", "right"};
  return (third >= 0 && third < kNumThirds) ? names[third] : "?";
}

const char* position_name(int third) {
  static const char* names[kNumThirds] = {"left", "ahead", "right"};
  return third >= 0 && third < kNumThirds ? names[third] : "ahead";
}

bool is_transparent_stuff(int id) { return id == kTransWindow || id == kTransGlassDoor || id == kTransGlassWall; }
bool is_transparent_thing(int id) { return id > 0 && id < kTransClasses && !is_transparent_stuff(id); }

bool is_object_key(int key) {
  if (key < 0 || key >= kNumClassKeys) return false;
  if (key < kTransClasses) return is_transparent_thing(key);
  return key - kTransClasses != kGeneralFloor;
}

std::string class_key_name(int key) {
  check(key >= 0 && key < kNumClassKeys, "class key " + std::to_string(key) + " is out of range 0..24");
  if (key < kTransClasses) {
    if (key == kTransWindow) return "glass window";  // the spec's spoken name for Trans10K's window
    return class_set("trans10k").class_names[key];
  }
  return class_set("stanford2d3d").class_names[key - kTransClasses];
}

static std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

int find_object_key(const std::string& name) {
  const std::string want = lower(name);
  for (int k = 0; k < kNumClassKeys; ++k)
    if (is_object_key(k) && class_key_name(k) == want) return k;
  return -1;
}

std::vector<std::string> object_names() {
  std::vector<std::string> out;
  for (int k = 0; k < kNumClassKeys; ++k)
    if (is_object_key(k)) out.push_back(class_key_name(k));
  return out;
}

double FrameMeasures::stuff_ratio(int trans_id) const {
  double r = 0;
  for (int i = 0; i < kNumThirds; ++i) r += cells[trans_key(trans_id)][i].area;
  return r;
}

double FrameMeasures::stuff_in_third(int third) const {
  // cells hold fractions of the whole image; a third holds about a third of the pixels
  const int x0 = third * width / 3, x1 = (third + 1) * width / 3;
  const double third_share = width > 0 ? static_cast<double>(x1 - x0) / width : 0;
  if (third_share <= 0) return 0;
  double a = 0;
  for (int id : kTransStuffIds) a += cells[trans_key(id)][third].area;
  return a / third_share;
}

namespace {
// Sum and count of the valid (> 0) depth values of a run. Eight independent float lanes let the
// compiler vectorise it (a single accumulator is one long dependency chain); a run is at most a
// third of a row, so float sums lose nothing that matters.
inline void sum_valid_depth(const float* d, int n, double& sum, int64_t& valid) {
  float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int cnt[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int i = 0;
  for (; i + 8 <= n; i += 8)
    for (int k = 0; k < 8; ++k) {
      const float v = d[i + k];
      const bool ok = v > 0.f;  // 0 (and NaN) = no measurement
      acc[k] += ok ? v : 0.f;
      cnt[k] += ok;
    }
  float tail = 0;
  int tail_n = 0;
  for (; i < n; ++i) {
    const bool ok = d[i] > 0.f;
    tail += ok ? d[i] : 0.f;
    tail_n += ok;
  }
  double s = tail;
  int64_t c = tail_n;
  for (int k = 0; k < 8; ++k) s += acc[k], c += cnt[k];
  sum = s;
  valid = c;
}
}  // namespace

FrameMeasures measure_frame(const FrameSegmentation& masks, const cv::Mat& depth_m, bool exclude_path,
                            const std::vector<int>& count_keys, double count_min_area) {
  const cv::Mat& T = masks.transparency;
  const cv::Mat& G = masks.general;
  check(!T.empty() && !G.empty(), "measure_frame: both masks are needed (transparency and general)");
  check(T.type() == CV_8UC1 && G.type() == CV_8UC1, "measure_frame: masks must be 8-bit class-id maps");
  check(T.size() == G.size(), "measure_frame: transparency mask is " + std::to_string(T.cols) + "x" +
                                  std::to_string(T.rows) + " but general mask is " + std::to_string(G.cols) + "x" +
                                  std::to_string(G.rows));
  const bool has_depth = !depth_m.empty();
  if (has_depth) {
    check(depth_m.type() == CV_32FC1, "measure_frame: depth must be CV_32F metres");
    check(depth_m.size() == T.size(), "measure_frame: depth is " + std::to_string(depth_m.cols) + "x" +
                                          std::to_string(depth_m.rows) + " but the masks are " +
                                          std::to_string(T.cols) + "x" + std::to_string(T.rows));
  }
  const int W = T.cols, H = T.rows;

  // Histograms over (class id, third): pixel count, depth sum, valid-depth count. Indexing by the
  // full byte range keeps the pixel loop free of range checks; ids a head cannot produce are
  // dropped afterwards. Segmentation maps come in long runs of one (t, g) pair, so runs are summed
  // in registers and flushed on change: one pass, few memory writes.
  struct Bin {
    int64_t count = 0, valid = 0;
    double depth_sum = 0;
  };
  static thread_local std::array<std::array<Bin, kNumThirds>, 256> tbins, gbins;
  for (auto& a : tbins) a.fill(Bin{});
  for (auto& a : gbins) a.fill(Bin{});

  std::array<int, kNumThirds> runs_last_row{};
  for (int y = 0; y < H; ++y) {
    const uint8_t* trow = T.ptr<uint8_t>(y);
    const uint8_t* grow = G.ptr<uint8_t>(y);
    const float* drow = has_depth ? depth_m.ptr<float>(y) : nullptr;
    for (int third = 0; third < kNumThirds; ++third) {
      const int x0 = third * W / 3, x1 = (third + 1) * W / 3;
      if (runs_last_row[third] * 4 > x1 - x0) {
        // Fragmented row (noise, fine texture): runs would mispredict at every pixel, so add each
        // pixel straight into its bins, without branches, and count the runs for the next row.
        int runs = 0, pt = -1, pg = -1;
        for (int x = x0; x < x1; ++x) {
          const int t = trow[x], g = grow[x];
          runs += (t != pt) | (g != pg);
          pt = t, pg = g;
          const float d = drow ? drow[x] : 0.f;
          const bool ok = d > 0.f;
          const float dv = ok ? d : 0.f;
          Bin& bt = tbins[t][third];
          Bin& bg = gbins[g][third];
          ++bt.count, bt.valid += ok, bt.depth_sum += dv;
          ++bg.count, bg.valid += ok, bg.depth_sum += dv;
        }
        runs_last_row[third] = runs;
        continue;
      }
      int runs = 0;
      int start = x0;
      while (start < x1) {
        ++runs;
        const uint8_t t = trow[start], g = grow[start];
        int end = start + 1;
        // runs are long in real masks: compare 8 pixels of both maps at a time
        const uint64_t tt = 0x0101010101010101ULL * t, gg = 0x0101010101010101ULL * g;
        while (end + 8 <= x1) {
          uint64_t a, b;
          std::memcpy(&a, trow + end, 8);
          std::memcpy(&b, grow + end, 8);
          if (a != tt || b != gg) break;
          end += 8;
        }
        while (end < x1 && trow[end] == t && grow[end] == g) ++end;
        double dsum = 0;
        int64_t valid = 0;
        if (drow) {
          if (end - start >= 8) {
            sum_valid_depth(drow + start, end - start, dsum, valid);
          } else {  // short runs (edges, noisy masks): no setup cost
            float s = 0;
            int c = 0;
            for (int x = start; x < end; ++x) {
              const bool ok = drow[x] > 0.f;
              s += ok ? drow[x] : 0.f;
              c += ok;
            }
            dsum = s, valid = c;
          }
        }
        Bin& bt = tbins[t][third];
        bt.count += end - start, bt.valid += valid, bt.depth_sum += dsum;
        Bin& bg = gbins[g][third];
        bg.count += end - start, bg.valid += valid, bg.depth_sum += dsum;
        start = end;
      }
      runs_last_row[third] = runs;
    }
  }

  FrameMeasures m;
  m.width = W, m.height = H, m.has_depth = has_depth;
  const double all = static_cast<double>(W) * H;
  for (int third = 0; third < kNumThirds; ++third) {
    const int x0 = third * W / 3, x1 = (third + 1) * W / 3;
    const double third_pixels = static_cast<double>(x1 - x0) * H;
    m.walkable[third] = third_pixels > 0 ? gbins[kGeneralFloor][third].count / third_pixels : 0;
    auto fill = [&](FrameMeasures::Cell& c, const Bin& b) {
      c.area = all > 0 ? b.count / all : 0;
      c.valid_pixels = static_cast<int>(b.valid);
      c.depth_m = b.valid > 0 ? b.depth_sum / b.valid : 0;
    };
    for (int id = 0; id < kTransClasses; ++id) fill(m.cells[trans_key(id)][third], tbins[id][third]);
    for (int id = 0; id < kGeneralClasses; ++id) fill(m.cells[general_key(id)][third], gbins[id][third]);
  }
  if (has_depth) {
    int64_t valid = 0;
    double sum = 0;
    for (int g = 0; g < 256; ++g) {
      if (exclude_path && g == kGeneralFloor) continue;
      for (int third = 0; third < kNumThirds; ++third) valid += gbins[g][third].valid, sum += gbins[g][third].depth_sum;
    }
    m.obstacle_valid_pixels = static_cast<int>(valid);
    if (valid > 0) m.obstacle_depth_m = sum / valid;
  }

  // Instances only for the classes a pending count request names (connected components are the
  // one costly step here, so they run only then).
  const int min_pixels = std::max(1, static_cast<int>(count_min_area * all));
  for (int key : count_keys) {
    if (!is_object_key(key)) continue;
    cv::Mat binary = key < kTransClasses ? (T == key) : (G == (key - kTransClasses));
    // Instances are counted at no more than 320 columns (nearest-neighbour): objects above the
    // minimum area survive, and a 512x512 frame costs a quarter.
    int factor = 1;
    while (W / (factor * 2) >= 320 / 2 && W / factor > 320) factor *= 2;
    if (factor > 1) cv::resize(binary, binary, cv::Size(W / factor, H / factor), 0, 0, cv::INTER_NEAREST);
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
    const int min_small = std::max(1, min_pixels / (factor * factor));
    int count = 0;
    for (int i = 1; i < n; ++i)
      if (stats.at<int>(i, cv::CC_STAT_AREA) >= min_small) ++count;
    m.instance_counts[key] = count;
  }
  return m;
}

}  // namespace t4t
