// YAML settings in the reference (SegmenTron) layout: one table binds every accepted key to a field
// of Config with a typed parser, so unknown keys and wrong types are caught with the key's name.
#include "t4t/core/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"

namespace t4t {

namespace {

// A control character (a carriage return, a NUL, DEL, ...): refused in text values, shown as \xNN.
bool is_control(char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }

// Where a value came from, for error messages: "config 'file.yaml'" or "override 'KEY=VALUE'".
struct Origin {
  std::string source;
  std::string key;
  [[noreturn]] void fail(const std::string& expected, const YAML::Node& node) const {
    std::string got;
    if (node.IsScalar()) {
      got = "'";
      for (const char c : node.Scalar()) {
        if (is_control(c)) {
          static const char* hex = "0123456789abcdef";
          const auto u = static_cast<unsigned char>(c);
          got += std::string("\\x") + hex[u >> 4] + hex[u & 15];
        } else {
          got += c;
        }
      }
      got += "'";
    } else if (node.IsSequence()) {
      got = "a list";
    } else if (node.IsMap()) {
      got = "a mapping";
    } else {
      got = "nothing";
    }
    throw Error(source + ": key '" + key + "' expects " + expected + ", got " + got);
  }
};

bool is_none(const YAML::Node& n) {
  return !n || n.IsNull() || (n.IsScalar() && (n.Scalar() == "None" || n.Scalar() == "null" || n.Scalar() == "~"));
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

long long to_int(const std::string& text, bool* ok) {
  const std::string t = trim(text);
  size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(t, &used, 10);
  } catch (...) {
    *ok = false;
    return 0;
  }
  *ok = !t.empty() && used == t.size();
  return v;
}

double to_double(const std::string& text, bool* ok) {
  const std::string t = trim(text);
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(t, &used);
  } catch (...) {
    *ok = false;
    return 0;
  }
  *ok = !t.empty() && used == t.size();
  return v;
}

long long parse_int(const YAML::Node& n, const Origin& o) {
  bool ok = n.IsScalar();
  const long long v = ok ? to_int(n.Scalar(), &ok) : 0;
  if (!ok) o.fail("an integer", n);
  return v;
}

// NaN and infinities (".nan", "inf", 1e999) are never a setting: refused like text.
double parse_double(const YAML::Node& n, const Origin& o) {
  bool ok = n.IsScalar();
  const double v = ok ? to_double(n.Scalar(), &ok) : 0;
  if (!ok || !std::isfinite(v)) o.fail("a finite number", n);
  return v;
}

std::string lower_case(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool parse_bool(const YAML::Node& n, const Origin& o) {
  if (n.IsScalar()) {
    const std::string s = lower_case(n.Scalar());
    if (s == "true" || s == "yes" || s == "on" || s == "1") return true;
    if (s == "false" || s == "no" || s == "off" || s == "0") return false;
  }
  o.fail("True or False", n);
}

// A text value with a control character (a carriage return, a NUL, ...) is refused: it is no name
// or path anyone meant, and config_to_yaml could not write it so that it reads back the same.
void refuse_control_characters(const std::string& text, const Origin& o, const YAML::Node& n) {
  for (const char c : text)
    if (is_control(c))
      o.fail("text without control characters (found byte " + std::to_string(static_cast<unsigned char>(c)) + ")", n);
}

std::string parse_string(const YAML::Node& n, const Origin& o) {
  if (is_none(n)) return "";
  if (!n.IsScalar()) o.fail("a string", n);
  refuse_control_characters(n.Scalar(), o, n);
  return n.Scalar();
}

// Lists come as YAML sequences or, in the reference's files, as Python tuples in a string: "(512, 512)".
std::vector<std::string> list_items(const YAML::Node& n, const Origin& o, const std::string& expected) {
  std::vector<std::string> items;
  if (n.IsSequence()) {
    for (const auto& item : n) {
      if (!item.IsScalar()) o.fail(expected, n);
      refuse_control_characters(item.Scalar(), o, item);
      items.push_back(item.Scalar());
    }
    return items;
  }
  if (!n.IsScalar()) o.fail(expected, n);
  refuse_control_characters(n.Scalar(), o, n);
  std::string s = trim(n.Scalar());
  if (s.size() >= 2 && ((s.front() == '(' && s.back() == ')') || (s.front() == '[' && s.back() == ']')))
    s = s.substr(1, s.size() - 2);
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!trim(item).empty()) items.push_back(trim(item));
  return items;
}

std::vector<double> parse_doubles(const YAML::Node& n, const Origin& o) {
  std::vector<double> out;
  for (const auto& item : list_items(n, o, "a list of numbers")) {
    bool ok = false;
    out.push_back(to_double(item, &ok));
    if (!ok || !std::isfinite(out.back())) o.fail("a list of finite numbers", n);
  }
  return out;
}

std::array<float, 3> parse_float3(const YAML::Node& n, const Origin& o) {
  const auto v = parse_doubles(n, o);
  if (v.size() != 3) o.fail("a list of 3 numbers (R, G, B)", n);
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

ImageSize parse_size(const YAML::Node& n, const Origin& o, bool allow_none) {
  const std::string expected = std::string("a size: N or (H, W)") + (allow_none ? " or None" : "");
  if (is_none(n)) {
    if (!allow_none) o.fail(expected, n);
    return {};
  }
  std::vector<long long> v;
  for (const auto& item : list_items(n, o, expected)) {
    bool ok = false;
    v.push_back(to_int(item, &ok));
    if (!ok) o.fail(expected, n);
  }
  if (v.size() == 1) v.push_back(v[0]);
  if (v.size() != 2 || v[0] <= 0 || v[1] <= 0 || v[0] > 1 << 15 || v[1] > 1 << 15) o.fail(expected, n);
  return {static_cast<int>(v[0]), static_cast<int>(v[1])};
}

YAML::Node size_node(const ImageSize& s) {
  if (s.empty()) return YAML::Node("None");
  YAML::Node n(YAML::NodeType::Sequence);
  n.push_back(s.height);
  n.push_back(s.width);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

// Numbers as short text: 0.485f as 0.485 (not 0.485000014), 0.9 as 0.9.
YAML::Node number_node(double v, int digits = 15) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return YAML::Node(std::string(buf));
}
YAML::Node number_node(float v) { return number_node(static_cast<double>(v), 7); }

template <typename T>
YAML::Node list_node(const T& values) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (const auto& v : values) n.push_back(number_node(v));
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

YAML::Node bool_node(bool b) { return YAML::Node(b ? "True" : "False"); }

// One accepted key.
struct Binding {
  std::string key;
  bool has_effect = true;
  std::function<void(Config&, const YAML::Node&, const Origin&)> set;  // empty: accepted, ignored
  std::function<YAML::Node(const Config&)> get;                        // empty: not written out
};

// Keys under these sections (other models' settings in SegmenTron) are accepted and ignored.
const std::vector<std::string>& ignored_sections() {
  static const std::vector<std::string> s = {"MODEL.DANET",   "MODEL.DEEPLABV3_PLUS", "MODEL.UNET",
                                             "MODEL.OCNet",   "MODEL.ENCNET",         "MODEL.CCNET",
                                             "MODEL.CGNET",   "MODEL.POINTREND",      "MODEL.HRNET",
                                             "MODEL.TRANSLAB", "MODEL.TRANS4TRANS"};
  return s;
}

#define T4T_INT(KEY, FIELD, MIN)                                                                       \
  Binding {                                                                                            \
    KEY, true,                                                                                         \
        [](Config& c, const YAML::Node& n, const Origin& o) {                                          \
          const long long v = parse_int(n, o);                                                         \
          if (v < (MIN) || v > 2147483647LL) o.fail("an integer >= " + std::to_string(MIN), n);       \
          c.FIELD = static_cast<decltype(c.FIELD)>(v);                                                 \
        },                                                                                             \
        [](const Config& c) { return YAML::Node(c.FIELD); }                                            \
  }
// A number with its range: OK is a condition on v, EXPECTED says it in words ("a number > 0").
#define T4T_DOUBLE(KEY, FIELD, OK, EXPECTED)                                                           \
  Binding {                                                                                            \
    KEY, true,                                                                                         \
        [](Config& c, const YAML::Node& n, const Origin& o) {                                          \
          const double v = parse_double(n, o);                                                         \
          if (!(OK)) o.fail(EXPECTED, n);                                                              \
          c.FIELD = v;                                                                                 \
        },                                                                                             \
        [](const Config& c) { return number_node(c.FIELD); }                                           \
  }
#define T4T_BOOL(KEY, FIELD)                                                                           \
  Binding {                                                                                            \
    KEY, true, [](Config& c, const YAML::Node& n, const Origin& o) { c.FIELD = parse_bool(n, o); },    \
        [](const Config& c) { return bool_node(c.FIELD); }                                             \
  }
#define T4T_STRING(KEY, FIELD)                                                                         \
  Binding {                                                                                            \
    KEY, true, [](Config& c, const YAML::Node& n, const Origin& o) { c.FIELD = parse_string(n, o); },  \
        [](const Config& c) { return YAML::Node(c.FIELD); }                                            \
  }
#define T4T_IGNORED(KEY) \
  Binding { KEY, false, nullptr, nullptr }

std::vector<Binding> dataset_bindings(const std::string& section) {
  // DATASET and DATASET2 share keys; the second dataset uses only NAME and ROOT.
  std::vector<Binding> b;
  const bool first = section == "DATASET";
  auto field = [first](Config& c) -> DatasetConfig& { return first ? c.dataset : c.dataset2; };
  auto cfield = [first](const Config& c) -> const DatasetConfig& { return first ? c.dataset : c.dataset2; };
  b.push_back({section + ".NAME", true,
               [field](Config& c, const YAML::Node& n, const Origin& o) { field(c).name = parse_string(n, o); },
               [cfield](const Config& c) { return YAML::Node(cfield(c).name); }});
  b.push_back({section + ".ROOT", true,
               [field](Config& c, const YAML::Node& n, const Origin& o) { field(c).root = parse_string(n, o); },
               [cfield](const Config& c) { return YAML::Node(cfield(c).root); }});
  if (!first) {
    for (const char* k : {".MEAN", ".STD", ".WORKERS", ".IGNORE_INDEX", ".MODE", ".CONDITION", ".LABEL_MAPS_DIR",
                          ".AREA5_BOTH", ".NUM_CLASSES"})
      b.push_back(T4T_IGNORED(section + k));
    // a head whose dataset needs fewer images per step (e.g. one that has already learnt enough)
    b.push_back(T4T_INT("DATASET2.BATCH_SIZE", dataset2.batch_size, 0));
    return b;
  }
  b.push_back({"DATASET.MEAN", true,
               [](Config& c, const YAML::Node& n, const Origin& o) { c.dataset.mean = parse_float3(n, o); },
               [](const Config& c) { return list_node(c.dataset.mean); }});
  b.push_back({"DATASET.STD", true,
               [](Config& c, const YAML::Node& n, const Origin& o) {
                 c.dataset.std = parse_float3(n, o);
                 for (float s : c.dataset.std)
                   if (!(s > 0)) o.fail("3 positive numbers", n);
               },
               [](const Config& c) { return list_node(c.dataset.std); }});
  b.push_back(T4T_INT("DATASET.WORKERS", dataset.workers, 0));
  b.push_back(T4T_IGNORED("DATASET.IGNORE_INDEX"));
  b.push_back(T4T_IGNORED("DATASET.MODE"));
  b.push_back(T4T_STRING("DATASET.CONDITION", dataset.condition));
  b.push_back(T4T_STRING("DATASET.LABEL_MAPS_DIR", dataset.label_maps_dir));
  b.push_back(T4T_BOOL("DATASET.AREA5_BOTH", dataset.area5_both));
  b.push_back(T4T_INT("DATASET.NUM_CLASSES", dataset.num_classes, 0));
  return b;
}

const std::vector<Binding>& bindings() {
  static const std::vector<Binding> table = [] {
    std::vector<Binding> b;
    b.push_back({"SEED", true,
                 [](Config& c, const YAML::Node& n, const Origin& o) {
                   const long long v = parse_int(n, o);
                   if (v < 0) o.fail("a non-negative integer", n);
                   c.seed = static_cast<uint64_t>(v);
                 },
                 [](const Config& c) { return YAML::Node(c.seed); }});
    b.push_back(T4T_IGNORED("TIME_STAMP"));
    b.push_back(T4T_IGNORED("ROOT_PATH"));
    b.push_back(T4T_IGNORED("PHASE"));
    for (auto& x : dataset_bindings("DATASET")) b.push_back(std::move(x));
    for (auto& x : dataset_bindings("DATASET2")) b.push_back(std::move(x));
    // TRAIN
    b.push_back(T4T_INT("TRAIN.EPOCHS", train.epochs, 1));
    b.push_back(T4T_IGNORED("TRAIN.ITERS"));
    b.push_back(T4T_INT("TRAIN.BATCH_SIZE", train.batch_size, 1));
    b.push_back({"TRAIN.CROP_SIZE", true,
                 [](Config& c, const YAML::Node& n, const Origin& o) { c.train.crop_size = parse_size(n, o, false); },
                 [](const Config& c) { return size_node(c.train.crop_size); }});
    b.push_back(T4T_INT("TRAIN.BASE_SIZE", train.base_size, 1));
    b.push_back(T4T_STRING("TRAIN.MODEL_SAVE_DIR", train.model_save_dir));
    b.push_back(T4T_STRING("TRAIN.LOG_SAVE_DIR", train.log_save_dir));
    b.push_back(T4T_STRING("TRAIN.PRETRAINED_MODEL_PATH", train.pretrained_model_path));
    b.push_back(T4T_BOOL("TRAIN.BACKBONE_PRETRAINED", train.backbone_pretrained));
    b.push_back(T4T_STRING("TRAIN.BACKBONE_PRETRAINED_PATH", train.backbone_pretrained_path));
    b.push_back(T4T_STRING("TRAIN.RESUME_MODEL_PATH", train.resume_model_path));
    b.push_back(T4T_IGNORED("TRAIN.SYNC_BATCH_NORM"));
    b.push_back(T4T_INT("TRAIN.SNAPSHOT_EPOCH", train.snapshot_epoch, 1));
    b.push_back(T4T_IGNORED("TRAIN.APEX"));
    b.push_back(T4T_INT("TRAIN.LOG_ITER", train.log_iter, 1));
    // SOLVER
    b.push_back({"SOLVER.OPTIMIZER", true,
                 [](Config& c, const YAML::Node& n, const Origin& o) {
                   const std::string s = lower_case(parse_string(n, o));
                   if (s != "adamw" && s != "adam") o.fail("\"adamw\" or \"adam\" (the paper's optimiser)", n);
                   c.solver.optimizer = s;
                 },
                 [](const Config& c) { return YAML::Node(c.solver.optimizer); }});
    b.push_back(T4T_DOUBLE("SOLVER.LR", solver.lr, v > 0, "a learning rate > 0"));
    b.push_back(T4T_DOUBLE("SOLVER.EPSILON", solver.epsilon, v > 0, "a number > 0"));
    b.push_back(T4T_IGNORED("SOLVER.MOMENTUM"));
    b.push_back(T4T_DOUBLE("SOLVER.WEIGHT_DECAY", solver.weight_decay, v >= 0, "a number >= 0"));
    b.push_back(T4T_DOUBLE("SOLVER.DECODER_LR_FACTOR", solver.decoder_lr_factor, v > 0, "a factor > 0"));
    b.push_back({"SOLVER.LR_SCHEDULER", true,
                 [](Config& c, const YAML::Node& n, const Origin& o) {
                   const std::string s = parse_string(n, o);
                   if (s != "poly") o.fail("\"poly\" (the paper's schedule)", n);
                   c.solver.lr_scheduler = s;
                 },
                 [](const Config& c) { return YAML::Node(c.solver.lr_scheduler); }});
    b.push_back(T4T_DOUBLE("SOLVER.POLY.POWER", solver.poly_power, v >= 0, "a power >= 0"));
    b.push_back(T4T_IGNORED("SOLVER.STEP.GAMMA"));
    b.push_back(T4T_IGNORED("SOLVER.STEP.DECAY_EPOCH"));
    b.push_back(T4T_DOUBLE("SOLVER.WARMUP.EPOCHS", solver.warmup_epochs, v >= 0, "a number of epochs >= 0"));
    b.push_back(T4T_DOUBLE("SOLVER.WARMUP.FACTOR", solver.warmup_factor, v > 0 && v <= 1, "a factor in (0, 1]"));
    b.push_back({"SOLVER.WARMUP.METHOD", true,
                 [](Config& c, const YAML::Node& n, const Origin& o) {
                   const std::string s = parse_string(n, o);
                   if (s != "linear" && s != "constant") o.fail("\"linear\" or \"constant\"", n);
                   c.solver.warmup_method = s;
                 },
                 [](const Config& c) { return YAML::Node(c.solver.warmup_method); }});
    b.push_back(T4T_BOOL("SOLVER.OHEM", solver.ohem));
    b.push_back(T4T_DOUBLE("SOLVER.OHEM_THRESH", solver.ohem_thresh, v > 0 && v <= 1, "a probability in (0, 1]"));
    b.push_back(T4T_INT("SOLVER.OHEM_MIN_KEPT", solver.ohem_min_kept, 0));
    b.push_back(T4T_IGNORED("SOLVER.AUX"));
    b.push_back(T4T_IGNORED("SOLVER.AUX_WEIGHT"));
    b.push_back({"SOLVER.LOSS_NAME", true,
                 [](Config& c, const YAML::Node& n, const Origin& o) {
                   const std::string s = lower_case(parse_string(n, o));
                   if (!s.empty() && s != "lovasz")
                     o.fail("\"\" (cross-entropy) or \"lovasz\" (SegmenTron's focal and dice losses are not here)", n);
                   c.solver.loss_name = s;
                 },
                 [](const Config& c) { return YAML::Node(c.solver.loss_name); }});
    // TEST
    b.push_back(T4T_STRING("TEST.TEST_MODEL_PATH", test.test_model_path));
    b.push_back(T4T_INT("TEST.BATCH_SIZE", test.batch_size, 1));
    b.push_back({"TEST.CROP_SIZE", true,
                 [](Config& c, const YAML::Node& n, const Origin& o) { c.test.crop_size = parse_size(n, o, true); },
                 [](const Config& c) { return size_node(c.test.crop_size); }});
    b.push_back({"TEST.SCALES", true,
                 [](Config& c, const YAML::Node& n, const Origin& o) {
                   auto v = parse_doubles(n, o);
                   if (v.empty()) o.fail("a non-empty list of positive scales", n);
                   for (double s : v)
                     if (!(s > 0)) o.fail("a non-empty list of positive scales", n);
                   c.test.scales = v;
                 },
                 [](const Config& c) { return list_node(c.test.scales); }});
    b.push_back(T4T_BOOL("TEST.FLIP", test.flip));
    b.push_back(T4T_STRING("TEST.SPLIT", test.split));
    b.push_back(T4T_BOOL("TEST.ORIGINAL_RESOLUTION", test.original_resolution));
    b.push_back(T4T_IGNORED("VISUAL.OUTPUT_DIR"));
    // MODEL
    b.push_back(T4T_STRING("MODEL.MODEL_NAME", model.model_name));
    b.push_back(T4T_STRING("MODEL.BACKBONE", model.backbone));
    b.push_back(T4T_INT("MODEL.EMB_CHANNELS", model.emb_channels, 1));
    for (const char* k : {"MODEL.BACKBONE_SCALE", "MODEL.MULTI_LOSS_WEIGHT", "MODEL.DEFAULT_GROUP_NUMBER",
                          "MODEL.DEFAULT_EPSILON", "MODEL.BN_TYPE", "MODEL.BN_EPS_FOR_ENCODER",
                          "MODEL.BN_EPS_FOR_DECODER", "MODEL.OUTPUT_STRIDE", "MODEL.BN_MOMENTUM"})
      b.push_back(T4T_IGNORED(k));
    // AUG
    b.push_back(T4T_BOOL("AUG.MIRROR", aug.mirror));
    b.push_back({"AUG.CROP", true,
                 [](Config& c, const YAML::Node& n, const Origin& o) {
                   if (is_none(n))
                     c.aug.crop.reset();
                   else
                     c.aug.crop = parse_bool(n, o);
                 },
                 [](const Config& c) { return c.aug.crop ? bool_node(*c.aug.crop) : YAML::Node("None"); }});
    // photometric augmentation (t4t/data/corrupt.h); None = off
    auto aug_number = [](const char* key, double AugSection::*field, double max) {
      return Binding{key, true,
                     [field, max](Config& c, const YAML::Node& n, const Origin& o) {
                       const double v = is_none(n) ? 0.0 : parse_double(n, o);
                       if (!(v >= 0 && v <= max)) o.fail("a number in 0.." + number_node(max).Scalar() + " or None", n);
                       c.aug.*field = v;
                     },
                     [field](const Config& c) { return number_node(c.aug.*field); }};
    };
    b.push_back(aug_number("AUG.COLOR_JITTER", &AugSection::color_jitter, 1.0));
    b.push_back(aug_number("AUG.BLUR_PROB", &AugSection::blur_prob, 1.0));
    b.push_back(aug_number("AUG.BLUR_RADIUS", &AugSection::blur_radius, 50.0));
    b.push_back(aug_number("AUG.CORRUPT_PROB", &AugSection::corrupt_prob, 1.0));
    b.push_back(T4T_BOOL("AUG.CONDITION", aug.condition));
    b.push_back({"AUG.CORRUPT_MAX_SEVERITY", true,
                 [](Config& c, const YAML::Node& n, const Origin& o) {
                   const long long v = parse_int(n, o);
                   if (v < 1 || v > 5) o.fail("an integer in 1..5 (the corruption severities)", n);
                   c.aug.corrupt_max_severity = static_cast<int>(v);
                 },
                 [](const Config& c) { return YAML::Node(c.aug.corrupt_max_severity); }});
    b.push_back({"AUG.CORRUPT_NAMES", true,
                 [](Config& c, const YAML::Node& n, const Origin& o) {
                   c.aug.corrupt_names = is_none(n) ? std::vector<std::string>{}
                                                    : list_items(n, o, "a list of corruption names (see t4t robust --help)");
                 },
                 [](const Config& c) {
                   YAML::Node l(YAML::NodeType::Sequence);
                   for (const auto& s : c.aug.corrupt_names) l.push_back(s);
                   return l;
                 }});
    return b;
  }();
  return table;
}

#undef T4T_INT
#undef T4T_DOUBLE
#undef T4T_BOOL
#undef T4T_STRING
#undef T4T_IGNORED

const Binding* find_binding(const std::string& key) {
  for (const auto& b : bindings())
    if (b.key == key) return &b;
  return nullptr;
}

bool in_ignored_section(const std::string& key) {
  for (const auto& s : ignored_sections())
    if (key == s || key.rfind(s + ".", 0) == 0) return true;
  return false;
}

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (std::toupper(a[i - 1]) == std::toupper(b[j - 1]) ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

[[noreturn]] void unknown_key(const std::string& source, const std::string& key) {
  std::string best;
  size_t best_d = 4;
  for (const auto& b : bindings()) {
    const size_t d = edit_distance(key, b.key);
    if (d < best_d) best_d = d, best = b.key;
  }
  throw Error(source + ": unknown key '" + key + "'" + (best.empty() ? "" : " (did you mean '" + best + "'?)"));
}

void note_without_effect(Config& c, const std::string& key) {
  if (std::find(c.keys_without_effect.begin(), c.keys_without_effect.end(), key) == c.keys_without_effect.end())
    c.keys_without_effect.push_back(key);
}

void set_leaf(Config& c, const std::string& key, const YAML::Node& value, const std::string& source) {
  if (const Binding* b = find_binding(key)) {
    if (b->set)
      b->set(c, value, Origin{source, key});
    else
      note_without_effect(c, key);
    return;
  }
  if (in_ignored_section(key)) return note_without_effect(c, key);
  unknown_key(source, key);
}

void walk(Config& c, const YAML::Node& node, const std::string& prefix, const std::string& source) {
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) throw Error(source + ": keys must be names");
    const std::string key = prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar();
    const YAML::Node& value = kv.second;
    if (value.IsMap()) {
      if (in_ignored_section(key)) {
        note_without_effect(c, key);
        continue;
      }
      walk(c, value, key, source);
    } else {
      set_leaf(c, key, value, source);
    }
  }
}

YAML::Node parse_yaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(source + ": not valid YAML: " + e.what());
  }
}

constexpr const char* kBaseKey = "_BASE_";

// The _BASE_ files of one load: `chain`, those whose _BASE_ lists led here, outermost first (to name a
// cycle); `files`, how many were read in all (a file that names its base 1000 times, whose base names
// the next 1000 times, ... would read a million files without any cycle).
struct Includes {
  std::vector<std::filesystem::path> chain;
  int files = 0;
};
constexpr int kMaxBaseFiles = 256;

void apply_text(Config& config, const std::string& yaml_text, const std::string& source_name, Includes& including);

void apply_file(Config& config, const std::filesystem::path& file, Includes& including) {
  std::error_code ec;
  std::filesystem::path key = std::filesystem::weakly_canonical(file, ec);
  if (ec) key = file.lexically_normal();
  for (const auto& f : including.chain)
    if (f == key) {
      std::string chain;
      for (const auto& g : including.chain) chain += g.string() + " -> ";
      throw Error("config '" + file.string() + "': _BASE_ files include each other (" + chain + key.string() + ")");
    }
  if (++including.files > kMaxBaseFiles)
    throw Error("config '" + file.string() + "': more than " + std::to_string(kMaxBaseFiles) +
                " files read through _BASE_ for one config (a base named over and over?)");
  including.chain.push_back(key);
  apply_text(config, read_file(file), file.string(), including);
  including.chain.pop_back();
}

// A file's _BASE_ (detectron2's key for YAML configs): one file name or a list, relative to the file
// that names it, applied in order before the file's own keys, so that a file states only what differs.
void apply_text(Config& config, const std::string& yaml_text, const std::string& source_name, Includes& including) {
  const std::string source = "config '" + source_name + "'";
  YAML::Node root = parse_yaml(yaml_text, source);
  if (!root || root.IsNull()) return;  // an empty file changes nothing
  if (!root.IsMap()) throw Error(source + ": expected a mapping of sections (DATASET, TRAIN, ...) at the top");
  if (const YAML::Node bases = root[kBaseKey]) {
    std::vector<std::string> names;
    if (bases.IsScalar()) names.push_back(bases.Scalar());
    else if (bases.IsSequence())
      for (const auto& b : bases) {
        if (!b.IsScalar()) throw Error(source + ": _BASE_ must be a file name or a list of file names");
        names.push_back(b.Scalar());
      }
    else throw Error(source + ": _BASE_ must be a file name or a list of file names");
    const std::filesystem::path dir = std::filesystem::path(source_name).parent_path();
    for (const auto& name : names) {
      if (name.empty()) throw Error(source + ": _BASE_ names an empty file name");
      const std::filesystem::path base = std::filesystem::path(name).is_absolute() ? std::filesystem::path(name) : dir / name;
      if (!std::filesystem::is_regular_file(base))
        throw Error(source + ": _BASE_ file '" + base.string() + "' does not exist (relative names are read from '" +
                    (dir.empty() ? std::string(".") : dir.string()) + "')");
      apply_file(config, base, including);
    }
    root.remove(kBaseKey);
  }
  walk(config, root, "", source);
  config.sources.push_back(source_name);
}

}  // namespace

void apply_config_text(Config& config, const std::string& yaml_text, const std::string& source_name) {
  Includes including;
  apply_text(config, yaml_text, source_name, including);
}

void apply_config_file(Config& config, const std::filesystem::path& file) {
  Includes including;
  apply_file(config, file, including);
}

void set_config_value(Config& config, const std::string& key, const std::string& value_yaml,
                      const std::string& source) {
  const std::string k = trim(key);
  if (k.empty()) throw Error(source + ": empty key");
  YAML::Node value = parse_yaml(value_yaml.empty() ? "''" : value_yaml, source);
  if (value.IsMap()) {  // "MODEL={BACKBONE: pvt_small}"
    YAML::Node wrapped;
    wrapped[k] = value;
    walk(config, wrapped, "", source);
  } else {
    set_leaf(config, k, value, source);
  }
  config.sources.push_back(source);
}

void apply_override(Config& config, const std::string& key_equals_value) {
  const auto eq = key_equals_value.find('=');
  if (eq == std::string::npos)
    throw Error("override '" + key_equals_value + "': expected KEY=VALUE, e.g. SOLVER.LR=0.0002");
  set_config_value(config, key_equals_value.substr(0, eq), key_equals_value.substr(eq + 1),
                   "override '" + key_equals_value + "'");
}

void apply_overrides(Config& config, const std::vector<std::string>& key_equals_values) {
  for (const auto& kv : key_equals_values) apply_override(config, kv);
}

void apply_overrides(Config& config, const std::map<std::string, std::string>& values) {
  for (const auto& [k, v] : values) set_config_value(config, k, v, "override '" + k + "=" + v + "'");
}

Config load_config(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  Config c;
  if (!file.empty()) apply_config_file(c, file);
  apply_overrides(c, overrides);
  return c;
}

std::string config_to_yaml(const Config& config) {
  YAML::Node root(YAML::NodeType::Map);  // a typed root: copies of it share the node
  for (const auto& b : bindings()) {
    if (!b.get) continue;
    if (b.key.rfind("DATASET2.", 0) == 0 && config.dataset2.empty()) continue;
    std::vector<std::string> parts;
    std::stringstream ss(b.key);
    for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
    YAML::Node n = root;
    for (size_t i = 0; i + 1 < parts.size(); ++i) n.reset(n[parts[i]]);
    n[parts.back()] = b.get(config);
  }
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

std::vector<std::string> config_keys() {
  std::vector<std::string> keys;
  for (const auto& b : bindings()) keys.push_back(b.key);
  for (const auto& s : ignored_sections()) keys.push_back(s + ".*");
  return keys;
}

std::vector<std::string> config_keys_without_effect() {
  std::vector<std::string> keys;
  for (const auto& b : bindings())
    if (!b.has_effect) keys.push_back(b.key);
  for (const auto& s : ignored_sections()) keys.push_back(s + ".*");
  return keys;
}

std::string model_architecture(const Config& config) {
  std::string b = lower_case(config.model.backbone);
  for (const char* prefix : {"mit_b", "pvt_v2_b", "pvtv2_b"})
    if (b.rfind(prefix, 0) == 0) b = "pvtv2_b" + b.substr(std::string(prefix).size());
  for (const char* known : {"pvt_tiny", "pvt_small", "pvt_medium", "pvtv2_b1", "pvtv2_b2", "pvtv2_b3"})
    if (b == known) return b;
  throw Error("MODEL.BACKBONE '" + config.model.backbone +
              "' is not a known encoder; expected pvt_tiny, pvt_small, pvt_medium, mit_b1/pvtv2_b1, mit_b2/pvtv2_b2 "
              "or mit_b3/pvtv2_b3");
}

bool is_dual_head(const Config& config) {
  std::string m = config.model.model_name;
  std::transform(m.begin(), m.end(), m.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return !config.dataset2.empty() || (m.size() >= 6 && m.compare(m.size() - 6, 6, "_JOINT") == 0);
}

bool uses_scale_crop(const Config& config) {
  if (config.aug.crop) return *config.aug.crop;
  const std::string n = lower_case(config.dataset.name);
  // the driving datasets (training.md): Cityscapes, ACDC and their union
  return n.rfind("cityscape", 0) == 0 || n.rfind("acdc", 0) == 0 || n == "joint_cs_acdc" || n == "dadaseg" ||
         n == "dada";
}

double decoder_learning_rate(const Config& config) { return config.solver.lr * config.solver.decoder_lr_factor; }

}  // namespace t4t
