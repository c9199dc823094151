#include "t4t/assist/measures.h"

#include <algorithm>
#include <cctype>

#include <opencv2/imgproc.hpp>

#include "t4t/core/error.h"
#include "t4t/data/classes.h"

namespace t4t {

const char* third_name(int third) {
  static const char* names[kNumThirds] = {"left", "forward", "right"};
  return (third >= 0 && third < kNumThirds) ? names[third] : "?";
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

  for (int y = 0; y < H; ++y) {
    const uint8_t* trow = T.ptr<uint8_t>(y);
    const uint8_t* grow = G.ptr<uint8_t>(y);
    const float* drow = has_depth ? depth_m.ptr<float>(y) : nullptr;
    for (int third = 0; third < kNumThirds; ++third) {
      const int x0 = third * W / 3, x1 = (third + 1) * W / 3;
      if (x0 >= x1) continue;
      int ct = trow[x0], cg = grow[x0];
      int64_t n = 0, valid = 0;
      double dsum = 0;
      auto flush = [&] {
        Bin& bt = tbins[ct][third];
        bt.count += n, bt.valid += valid, bt.depth_sum += dsum;
        Bin& bg = gbins[cg][third];
        bg.count += n, bg.valid += valid, bg.depth_sum += dsum;
      };
      for (int x = x0; x < x1; ++x) {
        const int t = trow[x], g = grow[x];
        if (t != ct || g != cg) {
          flush();
          ct = t, cg = g, n = 0, valid = 0, dsum = 0;
        }
        ++n;
        if (drow) {
          const float d = drow[x];
          const bool ok = d > 0.f;  // 0 (and NaN) = no measurement
          valid += ok;
          dsum += ok ? d : 0.f;
        }
      }
      flush();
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
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
    int count = 0;
    for (int i = 1; i < n; ++i)
      if (stats.at<int>(i, cv::CC_STAT_AREA) >= min_pixels) ++count;
    m.instance_counts[key] = count;
  }
  return m;
}

}  // namespace t4t
