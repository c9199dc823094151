#include "t4t/model/int8.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <unordered_map>

#include "t4t/core/error.h"

namespace t4t {

namespace {

// weight's TensorImpl -> its product. Each entry holds the weight itself, so an address cannot be
// reused by another tensor while its entry lives; entries only this table still refers to are dropped.
struct Registry {
  std::mutex mutex;
  std::unordered_map<const c10::TensorImpl*, std::pair<torch::Tensor, std::shared_ptr<const Int8Product>>> products;
};
Registry& registry() {
  static Registry r;
  return r;
}

struct Calibration {
  std::atomic<bool> active{false};
  double percentile = 100.0;
  std::mutex mutex;
  std::unordered_map<const c10::TensorImpl*, float> max_abs;
};
Calibration& calibration() {
  static Calibration c;
  return c;
}

// The products: every nn::Linear, every spatial-reduction convolution that runs as a product over
// channels-last patches (is_patch_conv; the "sr" of an attention, whose input is tokens), and the
// patch embeddings whose input is tokens (stages 2-4: their patches gathered in int8). The patch
// embeddings are optional: checkpoints calibrated before they were products have no scales for them.
struct ProductParam {
  std::string name;
  torch::Tensor param;  // the module's parameter (the registry's key)
  bool patch_conv;      // multiplied as channels_last_patch_matrix(param), else as param itself
  bool optional;        // may have no scale: then it stays in the model's floating type
};

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// "...patch_embedK.proj" for K = 2, 3, 4 (patch_embed1 reads the image)
bool token_patch_embedding(const std::string& name) {
  for (const char* k : {"patch_embed2.proj", "patch_embed3.proj", "patch_embed4.proj"})
    if (ends_with(name, std::string(".") + k) || name == k) return true;
  return false;
}

std::vector<ProductParam> products_of(const Trans4Trans& model) {
  std::vector<ProductParam> out;
  for (const auto& item : model->named_modules("", /*include_self=*/false)) {
    const std::string& name = item.key();
    const auto& module = item.value();
    if (auto* lin = module->as<torch::nn::LinearImpl>()) {
      out.push_back({name + ".weight", lin->weight, false, false});
    } else if (auto* conv = module->as<torch::nn::Conv2dImpl>()) {
      if (ends_with(name, ".sr") && is_patch_conv(*conv)) out.push_back({name + ".weight", conv->weight, true, false});
      else if (token_patch_embedding(name) && conv->options.groups() == 1)
        out.push_back({name + ".weight", conv->weight, true, true});
    }
  }
  return out;
}

}  // namespace

std::shared_ptr<const Int8Product> int8_product_for(const torch::Tensor& weight) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (r.products.empty()) return nullptr;
  const auto it = r.products.find(weight.unsafeGetTensorImpl());
  return it == r.products.end() ? nullptr : it->second.second;
}

std::vector<std::string> int8_product_names(const Trans4Trans& model) {
  std::vector<std::string> names;
  for (const auto& p : products_of(model)) names.push_back(p.name);
  return names;
}

std::vector<std::string> quantize_int8(Trans4Trans& model, const std::map<std::string, float>& input_scales) {
  const std::vector<ProductParam> products = products_of(model);
  std::map<std::string, const ProductParam*> by_name;
  for (const auto& p : products) by_name[p.name] = &p;
  for (const auto& [name, scale] : input_scales) {
    if (!by_name.count(name)) throw Error("int8 scales: '" + name + "' is no matrix product of this " + model->config.describe() + " model");
    if (!(scale > 0.0f) || !std::isfinite(scale))
      throw Error("int8 scales: '" + name + "' has input scale " + std::to_string(scale) + "; expected a positive finite number");
  }
  std::vector<std::pair<torch::Tensor, std::shared_ptr<const Int8Product>>> made;
  std::vector<std::string> left;
  torch::NoGradGuard no_grad;
  for (const auto& p : products) {
    const auto it = input_scales.find(p.name);
    if (it == input_scales.end() && p.optional) {
      left.push_back(p.name);
      continue;
    }
    if (it == input_scales.end())
      throw Error("int8 scales: none for '" + p.name + "' (calibrate this checkpoint with t4t calibrate-int8)");
    auto product = std::make_shared<Int8Product>();
    product->weight = kernels::quantize_weight_int8(p.patch_conv ? channels_last_patch_matrix(p.param) : p.param);
    product->input_scale = it->second;
    made.emplace_back(p.param, std::move(product));
  }
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (auto e = r.products.begin(); e != r.products.end();)
    e = e->second.first.use_count() == 1 ? r.products.erase(e) : std::next(e);
  for (const auto& p : products) r.products.erase(p.param.unsafeGetTensorImpl());  // a product left out stays float
  for (auto& [param, product] : made) r.products[param.unsafeGetTensorImpl()] = {param, product};
  return left;
}

void unquantize_int8(Trans4Trans& model) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& p : products_of(model)) r.products.erase(p.param.unsafeGetTensorImpl());
}

void observe_product_input(const torch::Tensor& weight, const torch::Tensor& x) {
  Calibration& c = calibration();
  if (!c.active.load(std::memory_order_relaxed)) return;
  float m = 0.0f;
  if (x.numel() > 0) {
    const torch::Tensor a = x.detach().abs().flatten().to(torch::kFloat);
    if (c.percentile >= 100.0) {
      m = a.max().item<float>();
    } else {  // the k-th smallest |x|: the values above it will saturate
      const int64_t k = std::clamp<int64_t>(static_cast<int64_t>(std::ceil(c.percentile / 100.0 * a.numel())), 1, a.numel());
      m = std::get<0>(a.kthvalue(k)).item<float>();
    }
  }
  std::lock_guard<std::mutex> lock(c.mutex);
  float& slot = c.max_abs[weight.unsafeGetTensorImpl()];
  if (std::isfinite(m)) slot = std::max(slot, m);
}

std::map<std::string, float> calibrate_int8(Trans4Trans& model, const std::vector<torch::Tensor>& images,
                                            const std::function<void(size_t)>& progress, double percentile) {
  check(!images.empty(), "int8 calibration needs at least one image");
  check(percentile > 0.0 && percentile <= 100.0,
        "int8 calibration: the percentile must be in (0, 100], got " + std::to_string(percentile));
  Calibration& c = calibration();
  check(!c.active.exchange(true), "an int8 calibration is already running in this process");
  struct Done {
    Calibration& c;
    ~Done() {
      c.active = false;
      std::lock_guard<std::mutex> lock(c.mutex);
      c.max_abs.clear();
    }
  } done{c};
  {
    std::lock_guard<std::mutex> lock(c.mutex);
    c.max_abs.clear();
    c.percentile = percentile;
  }
  unquantize_int8(model);  // calibrate the float32 products
  model->eval();
  torch::InferenceMode guard;
  for (size_t i = 0; i < images.size(); ++i) {
    model->forward(images[i].to(torch::kFloat));
    if (progress) progress(i);
  }
  std::map<std::string, float> scales;
  std::lock_guard<std::mutex> lock(c.mutex);
  for (const auto& p : products_of(model)) {
    const auto it = c.max_abs.find(p.param.unsafeGetTensorImpl());
    if (it == c.max_abs.end()) throw Error("int8 calibration: the product '" + p.name + "' never ran");
    scales[p.name] = it->second > 0.0f ? it->second / 127.0f : 1.0f;
  }
  return scales;
}

}  // namespace t4t
