#include "t4t/kernels/linear.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <ATen/record_function.h>
#include <c10/core/GradMode.h>
#include <omp.h>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <cstring>
#include <type_traits>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>
#include <unordered_map>
#include <vector>

#if T4T_HAVE_DNNL
#include <oneapi/dnnl/dnnl.hpp>
#endif

#include "kernels/cpu.h"
#include "kernels/eltwise_bf16.h"
#include "t4t/kernels/tensor_cache.h"

namespace t4t::kernels {

namespace {

at::Tensor aten_epilogue(at::Tensor y, Epilogue e) {
  switch (e) {
    case Epilogue::None: return y;
    case Epilogue::Gelu: return at::gelu(y);
    case Epilogue::Hardswish: return at::hardswish(y);
  }
  return y;
}

[[maybe_unused]] bool env_enabled() {
  const char* v = std::getenv("T4T_LINEAR");
  return v == nullptr || *v == '\0' || std::strcmp(v, "onednn") == 0;
}

bool needs_grad(const at::Tensor& t) { return t.defined() && t.requires_grad(); }

// The fast path: CPU float32 or bfloat16, no autograd.
[[maybe_unused]] bool fast_path(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias) {
  if (!onednn_linear_enabled()) return false;
  // float32, or bfloat16 throughout (the bfloat16 mode: products in bfloat16, sums in float32)
  const at::ScalarType type = x.scalar_type();
  if (!x.device().is_cpu() || (type != at::kFloat && type != at::kBFloat16) || weight.scalar_type() != type) return false;
  if (bias.defined() && bias.scalar_type() != type) return false;
  if (weight.dim() != 2 || x.dim() < 1 || x.size(-1) != weight.size(1) || x.numel() == 0) return false;
  if (bias.defined() && (bias.dim() != 1 || bias.size(0) != weight.size(0))) return false;
  if (c10::GradMode::is_enabled() && (needs_grad(x) || needs_grad(weight) || needs_grad(bias))) return false;
  return true;
}

#if T4T_HAVE_DNNL
dnnl::engine& cpu_engine() {
  static dnnl::engine engine(dnnl::engine::kind::cpu, 0);
  return engine;
}

dnnl::stream& cpu_stream() {
  thread_local dnnl::stream stream(cpu_engine());
  return stream;
}

// Primitives are built once per shape (a few milliseconds each) and then reused. oneDNN fixes a
// primitive's thread split when it is built, so the calling thread's OpenMP thread count is part of
// every key: a head decoded on one thread of a team gets a primitive built for one thread.
struct MatmulKey {
  int64_t m, k, n;
  bool bias, sum;
  Epilogue epilogue;
  int threads;
  bool bf16;
  bool operator<(const MatmulKey& o) const {
    return std::tie(m, k, n, bias, sum, epilogue, threads, bf16) <
           std::tie(o.m, o.k, o.n, o.bias, o.sum, o.epilogue, o.threads, o.bf16);
  }
};

constexpr size_t kMaxCachedPrimitives = 1024;
std::mutex g_cache_mutex;
// A primitive with the size of the scratchpad each run needs (see execute_with_scratchpad).
// Every primitive is built with user_scratchpad().
template <class Primitive>
struct Prepared {
  Primitive primitive;
  dnnl::memory::desc scratchpad;
  template <class Desc>
  explicit Prepared(const Desc& pd) : primitive(pd), scratchpad(pd.scratchpad_desc()) {}
};
using PreparedMatmul = Prepared<dnnl::matmul>;
using PreparedGelu = Prepared<dnnl::eltwise_forward>;
// A product with the weight layout it chose: oneDNN's brgemm kernels want the weights in a blocked
// layout of their own, and given the plain one they repack it on every call (6-7% of a frame).
struct PreparedPackedMatmul : PreparedMatmul {
  dnnl::memory::desc weights;
  explicit PreparedPackedMatmul(const dnnl::matmul::primitive_desc& pd) : PreparedMatmul(pd), weights(pd.weights_desc()) {}
};

std::map<MatmulKey, std::shared_ptr<PreparedPackedMatmul>> g_matmuls;  // nullptr: oneDNN refused the shape
std::map<std::tuple<int64_t, int, bool>, std::shared_ptr<PreparedGelu>> g_gelus;  // (count, threads, bfloat16)
using PreparedLayerNorm = Prepared<dnnl::layer_normalization_forward>;
std::map<std::tuple<int64_t, int64_t, float, int, bool>, std::shared_ptr<PreparedLayerNorm>>
    g_layer_norms;  // rows, C, eps, threads, bfloat16

// The cached primitive for `key`, built by `make` on first use; nullptr when oneDNN refused it (the
// ATen path then takes that shape from now on).
template <class Primitive, class Key, class Make>
std::shared_ptr<Primitive> cached(std::map<Key, std::shared_ptr<Primitive>>& cache, const Key& key, Make make) {
  std::lock_guard<std::mutex> lock(g_cache_mutex);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  // images of ever new sizes (evaluation at original resolution) must not grow the cache forever
  if (cache.size() >= kMaxCachedPrimitives) cache.clear();
  std::shared_ptr<Primitive> p;
  try {
    p = std::make_shared<Primitive>(make());
  } catch (const dnnl::error&) {
    p = nullptr;
  }
  cache.emplace(key, p);
  return p;
}

dnnl::primitive_attr user_scratchpad() {
  dnnl::primitive_attr attr;
  attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
  return attr;
}

dnnl::memory::data_type data_type(bool bf16) { return bf16 ? dnnl::memory::data_type::bf16 : dnnl::memory::data_type::f32; }

std::shared_ptr<PreparedPackedMatmul> matmul_for(const MatmulKey& key) {
  return cached(g_matmuls, key, [&key] {
    using dt = dnnl::memory::data_type;
    using tag = dnnl::memory::format_tag;
    const dt type = data_type(key.bf16);
    const dnnl::memory::desc src({key.m, key.k}, type, tag::ab);
    const dnnl::memory::desc weights({key.k, key.n}, type, tag::any);  // packed from nn::Linear's [N, K] once
    const dnnl::memory::desc bias = key.bias ? dnnl::memory::desc({1, key.n}, type, tag::ab) : dnnl::memory::desc();
    const dnnl::memory::desc dst({key.m, key.n}, type, tag::ab);
    dnnl::post_ops ops;
    if (key.sum) ops.append_sum(1.0f);
    if (key.epilogue == Epilogue::Gelu) ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_gelu_erf, 0.0f, 0.0f);
    if (key.epilogue == Epilogue::Hardswish) ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_hardswish, 0.0f, 0.0f);
    dnnl::primitive_attr attr = user_scratchpad();
    attr.set_post_ops(ops);
    return PreparedPackedMatmul(
        dnnl::matmul::primitive_desc(dnnl::matmul::desc(src, weights, bias, dst), attr, cpu_engine()));
  });
}

// Runs a cached primitive with a scratchpad of the calling thread's own. With the library's
// scratchpad, one primitive run from two threads at once (the heads decoded side by side) shares
// its buffers and computes garbage; a scratchpad per call makes concurrent runs safe.
template <class Primitive>
void execute_with_scratchpad(const Prepared<Primitive>& p, std::unordered_map<int, dnnl::memory>& args) {
  thread_local std::vector<uint8_t> buffer;
  const size_t bytes = p.scratchpad.get_size();
  if (buffer.size() < bytes + 64) buffer.resize(bytes + 64);
  void* aligned = reinterpret_cast<void*>((reinterpret_cast<uintptr_t>(buffer.data()) + 63) & ~uintptr_t{63});
  args.emplace(DNNL_ARG_SCRATCHPAD, dnnl::memory(p.scratchpad, cpu_engine(), aligned));
  p.primitive.execute(cpu_stream(), args);
  cpu_stream().wait();
}

// w [N, K] (a weight as nn::Linear stores it, of oneDNN type `type`) in the layout `desc` a primitive
// chose, packed once per weight tensor (and its version: in-place updates count) and layout, and kept
// while the weight lives; w itself where the layout is its own.
at::Tensor packed_weight(const at::Tensor& w, dnnl::memory::data_type type, const dnnl::memory::desc& desc) {
  const dnnl::memory::desc plain({w.size(1), w.size(0)}, type, dnnl::memory::format_tag::ba);
  if (desc == plain) return w;
  struct Entry {
    at::Tensor source;
    int64_t version;
    dnnl::memory::desc desc;
    at::Tensor packed;
  };
  static std::mutex mutex;
  static std::unordered_map<const c10::TensorImpl*, std::vector<Entry>> entries;
  std::lock_guard<std::mutex> lock(mutex);
  const auto it = entries.find(w.unsafeGetTensorImpl());
  if (it != entries.end())
    for (const Entry& e : it->second)
      if (e.version == tensor_version(w) && e.desc == desc) return e.packed;
  // drop the weights of models gone (the table holds the last reference) and older versions
  size_t count = 0;
  for (auto e = entries.begin(); e != entries.end();) {
    auto& list = e->second;
    list.erase(std::remove_if(list.begin(), list.end(),
                              [](const Entry& x) { return x.source.use_count() == 1 || x.version != tensor_version(x.source); }),
               list.end());
    count += list.size();
    e = list.empty() ? entries.erase(e) : std::next(e);
  }
  if (count >= kMaxCachedPrimitives) entries.clear();
  at::Tensor packed = at::empty({static_cast<int64_t>(desc.get_size())}, w.options().dtype(at::kByte));
  auto& eng = cpu_engine();
  const at::Tensor wc = w.contiguous();
  dnnl::memory from(plain, eng, wc.data_ptr()), to(desc, eng, packed.data_ptr());
  dnnl::reorder(from, to).execute(cpu_stream(), from, to);
  cpu_stream().wait();
  entries[w.unsafeGetTensorImpl()].push_back({w, tensor_version(w), desc, packed});
  return packed;
}

// dst = [dst +] epilogue(x W^T + b); false when oneDNN cannot run it (dst untouched then).
bool run_matmul(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias, Epilogue e, bool sum,
                at::Tensor& dst) {
  const int64_t k = weight.size(1), n = weight.size(0), m = x.numel() / k;
  const bool bf16 = x.scalar_type() == at::kBFloat16;
  auto prim = matmul_for({m, k, n, bias.defined(), sum, e, omp_get_max_threads(), bf16});
  if (!prim) return false;
  using dt = dnnl::memory::data_type;
  using tag = dnnl::memory::format_tag;
  const dt type = data_type(bf16);
  auto& eng = cpu_engine();
  const dnnl::memory src({{m, k}, type, tag::ab}, eng, x.data_ptr());
  const dnnl::memory w(prim->weights, eng, packed_weight(weight, type, prim->weights).data_ptr());
  const dnnl::memory out({{m, n}, type, tag::ab}, eng, dst.data_ptr());
  std::unordered_map<int, dnnl::memory> args{{DNNL_ARG_SRC, src}, {DNNL_ARG_WEIGHTS, w}, {DNNL_ARG_DST, out}};
  if (bias.defined()) args.emplace(DNNL_ARG_BIAS, dnnl::memory({{1, n}, type, tag::ab}, eng, bias.data_ptr()));
  execute_with_scratchpad(*prim, args);
  return true;
}

// The int8 product: s8 input x s8 weights (oneDNN adds the +128 shift and its compensation for a
// signed input), the int32 sums scaled per output channel (input scale x weight scale) into a
// float32 or bfloat16 output.
struct Int8MatmulKey {
  int64_t m, k, n;
  bool bias, sum;
  Epilogue epilogue;
  int threads;
  bool bf16;  // the output (and residual) in bfloat16
  // oneDNN 2's fast int8 kernels take the output scales when the primitive is built (with scales given
  // at run time it falls back to a slower gemm, or to its reference code for a bfloat16 output): a
  // primitive per weight's scales (the entry holds that tensor, so its address is not reused) and
  // input scale
  const c10::TensorImpl* weight_scale;
  int64_t weight_scale_version;
  float input_scale;
  bool operator<(const Int8MatmulKey& o) const {
    return std::tie(m, k, n, bias, sum, epilogue, threads, bf16, weight_scale, weight_scale_version, input_scale) <
           std::tie(o.m, o.k, o.n, o.bias, o.sum, o.epilogue, o.threads, o.bf16, o.weight_scale,
                    o.weight_scale_version, o.input_scale);
  }
};
// The int8 primitive with the weight layout it chose (oneDNN's blocked int8 kernels want the
// weights packed in its own layout, with the signed input's compensation beside them).
struct PreparedInt8Matmul : PreparedPackedMatmul {
  at::Tensor weight_scale;  // the key's: kept alive with the primitive
  PreparedInt8Matmul(const dnnl::matmul::primitive_desc& pd, at::Tensor scale)
      : PreparedPackedMatmul(pd), weight_scale(std::move(scale)) {}
};
std::map<Int8MatmulKey, std::shared_ptr<PreparedInt8Matmul>> g_int8_matmuls;

using PreparedReorder = Prepared<dnnl::reorder>;
std::map<std::tuple<int64_t, int, bool>, std::shared_ptr<PreparedReorder>> g_quantizers;  // (count, threads, bf16)

std::shared_ptr<PreparedInt8Matmul> int8_matmul_for(const Int8MatmulKey& key, const at::Tensor& weight_scale) {
  return cached(g_int8_matmuls, key, [&key, &weight_scale] {
    using dt = dnnl::memory::data_type;
    using tag = dnnl::memory::format_tag;
    const dnnl::memory::desc src({key.m, key.k}, dt::s8, tag::ab);
    const dnnl::memory::desc weights({key.k, key.n}, dt::s8, tag::any);  // packed from q [N, K] once
    const dnnl::memory::desc bias = key.bias ? dnnl::memory::desc({1, key.n}, dt::f32, tag::ab) : dnnl::memory::desc();
    const dnnl::memory::desc dst({key.m, key.n}, data_type(key.bf16), tag::ab);
    dnnl::post_ops ops;
    if (key.sum) ops.append_sum(1.0f);
    if (key.epilogue == Epilogue::Gelu) ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_gelu_erf, 0.0f, 0.0f);
    if (key.epilogue == Epilogue::Hardswish) ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_hardswish, 0.0f, 0.0f);
    dnnl::primitive_attr attr = user_scratchpad();
    const at::Tensor scales = (weight_scale.to(at::kFloat) * key.input_scale).contiguous();
    attr.set_output_scales(1 << 1, std::vector<float>(scales.data_ptr<float>(), scales.data_ptr<float>() + key.n));
    attr.set_post_ops(ops);
    return PreparedInt8Matmul(dnnl::matmul::primitive_desc(dnnl::matmul::desc(src, weights, bias, dst), attr, cpu_engine()),
                              weight_scale);
  });
}

std::shared_ptr<PreparedReorder> quantizer_for(int64_t count, bool bf16) {
  return cached(g_quantizers, std::make_tuple(count, omp_get_max_threads(), bf16), [count, bf16] {
    using dt = dnnl::memory::data_type;
    const dnnl::memory::desc from({count}, data_type(bf16), dnnl::memory::format_tag::a);
    const dnnl::memory::desc to({count}, dt::s8, dnnl::memory::format_tag::a);
    dnnl::primitive_attr attr = user_scratchpad();
    attr.set_output_scales(0, {DNNL_RUNTIME_F32_VAL});
    return PreparedReorder(dnnl::reorder::primitive_desc(cpu_engine(), from, cpu_engine(), to, attr));
  });
}

std::shared_ptr<PreparedGelu> gelu_for(int64_t count, bool bf16) {
  return cached(g_gelus, std::make_tuple(count, omp_get_max_threads(), bf16), [count, bf16] {
    const dnnl::memory::desc md({count}, data_type(bf16), dnnl::memory::format_tag::a);
    return PreparedGelu(dnnl::eltwise_forward::primitive_desc(
        dnnl::eltwise_forward::desc(dnnl::prop_kind::forward_inference, dnnl::algorithm::eltwise_gelu_erf, md, 0.0f,
                                    0.0f),
        user_scratchpad(), cpu_engine()));
  });
}

std::shared_ptr<PreparedLayerNorm> layer_norm_for(int64_t rows, int64_t channels, float eps, bool bf16) {
  return cached(g_layer_norms, std::make_tuple(rows, channels, eps, omp_get_max_threads(), bf16), [=] {
    const dnnl::memory::desc md({rows, channels}, data_type(bf16), dnnl::memory::format_tag::ab);
    return PreparedLayerNorm(dnnl::layer_normalization_forward::primitive_desc(
        dnnl::layer_normalization_forward::desc(dnnl::prop_kind::forward_inference, md, eps,
                                                dnnl::normalization_flags::use_scale | dnnl::normalization_flags::use_shift),
        user_scratchpad(), cpu_engine()));
  });
}
#endif

// `t` as float32: itself when it is float32, else a copy made once per tensor (and its version: in-place
// updates count) and kept while the tensor lives. The bfloat16 mode's LayerNorm scales and shifts
// were converted on every call (112 small copies a frame).
at::Tensor as_float_cached(const at::Tensor& t) {
  if (t.scalar_type() == at::kFloat) return t;
  static DerivedTensorCache cache;
  return cache.get(t, [](const at::Tensor& source) { return source.to(at::kFloat); });
}

// An int8 product's bias as oneDNN 2 adds it, before the output scale: bias / (weight scale x input
// scale) in float32, made once per bias, weight scale and input scale (it was three small ATen ops
// and their allocations on every call, 84 products a frame) and kept while the bias lives.
[[maybe_unused]] at::Tensor int8_bias_cached(const at::Tensor& bias, const at::Tensor& weight_scale, float input_scale) {
  static DerivedTensorCache cache(4096);
  return cache.get(
      bias,
      [&](const at::Tensor& source) { return source.to(at::kFloat).div(weight_scale * input_scale).contiguous(); },
      weight_scale, input_scale);
}

// x's shape with the last size replaced by n
[[maybe_unused]] std::vector<int64_t> output_shape(const at::Tensor& x, int64_t n) {
  std::vector<int64_t> shape(x.sizes().begin(), x.sizes().end());
  shape.back() = n;
  return shape;
}

}  // namespace

bool onednn_linear_enabled() {
#if T4T_HAVE_DNNL
  static const bool enabled = env_enabled();
  return enabled;
#else
  return false;
#endif
}

namespace {
// x's values in place by fn(begin pointer, count) over chunks on the ATen thread pool
template <class Fn>
void map_in_place_bf16(at::Tensor& x, Fn fn) {
  auto* p = reinterpret_cast<uint16_t*>(x.data_ptr());
  at::parallel_for(0, x.numel(), 1 << 14, [&](int64_t begin, int64_t end) { fn(p + begin, end - begin); });
}
// (T4T_LINEAR=aten turns these off too: every function here then takes the plain ATen formula)
bool bf16_in_place_ok(const at::Tensor& x) {
  return onednn_linear_enabled() && x.scalar_type() == at::kBFloat16 && x.device().is_cpu() && x.is_contiguous() &&
         x.numel() > 0 && !(c10::GradMode::is_enabled() && x.requires_grad()) && detail::cpu_has_avx512();
}
}  // namespace

at::Tensor linear(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias, Epilogue epilogue) {
  RECORD_FUNCTION("t4t::linear", std::vector<c10::IValue>({x, weight}));  // visible to the PyTorch profiler
#if T4T_HAVE_DNNL
  if (fast_path(x, weight, bias)) {
    const at::Tensor xc = x.contiguous(), wc = weight.contiguous();
    const at::Tensor bc = bias.defined() ? bias.contiguous() : bias;
    at::Tensor y = at::empty(output_shape(x, weight.size(0)), x.options());
    // bfloat16 with GELU: the product alone, then t4t's GELU over its bfloat16 result in place, where
    // the CPU has AVX-512. oneDNN's erf post-op cost as much as the product it follows (pvt_tiny's
    // stage-1 fc1, 4096x64 by 512, one thread: 1355 us fused, 664 without it); the pass over
    // bfloat16 takes 438 us (in float32 the two ways cost the same: 1948 and 1911 us).
    if (epilogue == Epilogue::Gelu && bf16_in_place_ok(y)) {
      if (run_matmul(xc, wc, bc, Epilogue::None, false, y)) {
        map_in_place_bf16(y, detail::gelu_bf16_avx512);
        return y;
      }
    } else if (run_matmul(xc, wc, bc, epilogue, false, y)) {
      return y;
    }
  }
#endif
  return aten_epilogue(at::linear(x, weight, bias), epilogue);
}

at::Tensor linear_residual(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias,
                           const at::Tensor& residual, bool reuse_residual) {
  RECORD_FUNCTION("t4t::linear_residual", std::vector<c10::IValue>({x, weight}));
#if T4T_HAVE_DNNL
  if (fast_path(x, weight, bias) && residual.defined() && residual.scalar_type() == x.scalar_type() &&
      residual.device().is_cpu() && !(c10::GradMode::is_enabled() && residual.requires_grad())) {
    if (residual.sizes().vec() == output_shape(x, weight.size(0))) {
      const at::Tensor xc = x.contiguous(), wc = weight.contiguous();
      const at::Tensor bc = bias.defined() ? bias.contiguous() : bias;
      at::Tensor out = reuse_residual && residual.is_contiguous() ? residual : residual.contiguous().clone();
      if (run_matmul(xc, wc, bc, Epilogue::None, true, out)) return out;
    }
  }
#endif
  return residual + at::linear(x, weight, bias);
}

at::Tensor layer_norm(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias, double eps) {
  RECORD_FUNCTION("t4t::layer_norm", std::vector<c10::IValue>({x}));
  const int64_t channels = x.dim() > 0 ? x.size(-1) : 0;
#if T4T_HAVE_DNNL
  const at::ScalarType type = x.scalar_type();
  const auto plain = [type](const at::Tensor& t) {
    return t.defined() && t.device().is_cpu() && t.scalar_type() == type && t.is_contiguous();
  };
  if (onednn_linear_enabled() && (type == at::kFloat || type == at::kBFloat16) && plain(x) && plain(weight) &&
      plain(bias) && x.numel() > 0 && weight.dim() == 1 && weight.size(0) == channels && bias.dim() == 1 &&
      bias.size(0) == channels &&
      !(c10::GradMode::is_enabled() && (x.requires_grad() || weight.requires_grad() || bias.requires_grad()))) {
    const bool bf16 = type == at::kBFloat16;
    if (bf16 && detail::cpu_has_avx512()) {
      at::Tensor y = at::empty_like(x);
      const at::Tensor scale = as_float_cached(weight), shift = as_float_cached(bias);
      const auto* in = reinterpret_cast<const uint16_t*>(x.data_ptr());
      auto* out = reinterpret_cast<uint16_t*>(y.data_ptr());
      const float* w = scale.data_ptr<float>();
      const float* b = shift.data_ptr<float>();
      at::parallel_for(0, x.numel() / channels, std::max<int64_t>(1, 8192 / channels), [&](int64_t begin, int64_t end) {
        detail::layer_norm_bf16_avx512(in + begin * channels, out + begin * channels, end - begin, channels, w, b,
                                       static_cast<float>(eps));
      });
      return y;
    }
    if (auto prim = layer_norm_for(x.numel() / channels, channels, static_cast<float>(eps), bf16)) {
      at::Tensor y = at::empty_like(x);
      using dt = dnnl::memory::data_type;
      using tag = dnnl::memory::format_tag;
      auto& eng = cpu_engine();
      const dnnl::memory::desc md({x.numel() / channels, channels}, data_type(bf16), tag::ab);
      // oneDNN's scale and shift are float32 whatever the data type
      const at::Tensor scale = as_float_cached(weight), shift = as_float_cached(bias);
      std::unordered_map<int, dnnl::memory> args{
          {DNNL_ARG_SRC, dnnl::memory(md, eng, x.data_ptr())},
          {DNNL_ARG_DST, dnnl::memory(md, eng, y.data_ptr())},
          {DNNL_ARG_SCALE, dnnl::memory({{channels}, dt::f32, tag::a}, eng, scale.data_ptr())},
          {DNNL_ARG_SHIFT, dnnl::memory({{channels}, dt::f32, tag::a}, eng, shift.data_ptr())}};
      execute_with_scratchpad(*prim, args);
      return y;
    }
  }
#endif
  return at::layer_norm(x, {channels}, weight, bias, eps);
}

Int8Weight quantize_weight_int8(const at::Tensor& weight) {
  if (weight.dim() != 2 || weight.numel() == 0 || !at::isFloatingType(weight.scalar_type()))
    throw std::invalid_argument("quantize_weight_int8: expected a floating weight [N, K], got " + c10::str(weight.sizes()));
  const at::Tensor w = weight.detach().to(at::kFloat).contiguous();
  at::Tensor scale = std::get<0>(w.abs().max(1)).div_(127.0f);
  scale.masked_fill_(scale == 0, 1.0f);
  const at::Tensor q = w.div(scale.unsqueeze(1)).round_().clamp_(-127, 127).to(at::kChar);
  return {q, scale};
}

#if defined(__x86_64__) && defined(__GNUC__)
// GCC 12's intrinsics headers trip -Wmaybe-uninitialized on their own undefined-vector idiom
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
namespace {
// bfloat16 -> int8 with AVX512 (oneDNN 2.6's reorder of bfloat16 to int8 runs at half the speed of
// its float32 one): 16 values a step, float32 products, round half to even, saturated.
__attribute__((target("avx512f,avx512bw"))) void quantize_bf16_avx512(const uint16_t* x, int8_t* q, int64_t n,
                                                                     float inverse) {
  const __m512 s = _mm512_set1_ps(inverse);
  int64_t i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m512i bits = _mm512_slli_epi32(_mm512_cvtepu16_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(x + i))), 16);
    const __m512 v = _mm512_mul_ps(_mm512_castsi512_ps(bits), s);
    const __m512i r = _mm512_cvt_roundps_epi32(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(q + i), _mm512_cvtsepi32_epi8(r));
  }
  for (; i < n; ++i) {
    uint32_t b = static_cast<uint32_t>(x[i]) << 16;
    float f;
    std::memcpy(&f, &b, 4);
    const float r = std::nearbyint(f * inverse);
    q[i] = static_cast<int8_t>(std::min(127.0f, std::max(-128.0f, r)));
  }
}
}  // namespace
#endif

at::Tensor quantize_int8(const at::Tensor& x, float scale) {
  if (!(scale > 0.0f) || !std::isfinite(scale))
    throw std::invalid_argument("quantize_int8: the scale must be a positive finite number, got " + std::to_string(scale));
  const bool bf16 = x.scalar_type() == at::kBFloat16;
  const at::Tensor xf = (bf16 ? x : x.to(at::kFloat)).contiguous();
#if defined(__x86_64__) && defined(__GNUC__)
  if (bf16 && xf.device().is_cpu() && detail::cpu_has_avx512()) {
    at::Tensor q = at::empty(xf.sizes(), xf.options().dtype(at::kChar));
    const auto* in = reinterpret_cast<const uint16_t*>(xf.data_ptr());
    auto* out = reinterpret_cast<int8_t*>(q.data_ptr());
    const int64_t n = xf.numel();
    const float inverse = 1.0f / scale;
    at::parallel_for(0, n, 1 << 16, [&](int64_t begin, int64_t end) {
      quantize_bf16_avx512(in + begin, out + begin, end - begin, inverse);
    });
    return q;
  }
#endif
#if T4T_HAVE_DNNL
  if (onednn_linear_enabled() && xf.device().is_cpu() && xf.numel() > 0) {
    if (auto prim = quantizer_for(xf.numel(), bf16)) {
      at::Tensor q = at::empty(xf.sizes(), xf.options().dtype(at::kChar));
      const float inverse = 1.0f / scale;
      using dt = dnnl::memory::data_type;
      using tag = dnnl::memory::format_tag;
      auto& eng = cpu_engine();
      std::unordered_map<int, dnnl::memory> args{
          {DNNL_ARG_FROM, dnnl::memory({{xf.numel()}, data_type(bf16), tag::a}, eng, xf.data_ptr())},
          {DNNL_ARG_TO, dnnl::memory({{xf.numel()}, dt::s8, tag::a}, eng, q.data_ptr())},
          {DNNL_ARG_ATTR_OUTPUT_SCALES, dnnl::memory({{1}, dt::f32, tag::a}, eng, const_cast<float*>(&inverse))}};
      execute_with_scratchpad(*prim, args);
      return q;
    }
  }
#endif
  // rounding half to even and saturating, as oneDNN's reorder does
  return xf.to(at::kFloat).mul(1.0f / scale).round_().clamp_(-128, 127).to(at::kChar);
}

namespace {

// The int8 product of xq (int8 [..., K], x ~= xq * input_scale) with w, the result (and the residual)
// of type `type`, shaped `shape`.
at::Tensor int8_product(const at::Tensor& xq, const Int8Weight& w, float input_scale, const at::Tensor& bias,
                        Epilogue epilogue, const at::Tensor& residual, bool reuse_residual, at::ScalarType type,
                        const std::vector<int64_t>& shape) {
  const int64_t n = w.q.size(0), k = w.q.size(1);
  const bool bf16 = type == at::kBFloat16;
  const bool with_residual = residual.defined();
#if T4T_HAVE_DNNL
  if (onednn_linear_enabled() && xq.device().is_cpu() && xq.numel() > 0 &&
      (!bias.defined() || bias.numel() == n)) {
    const int64_t m = xq.numel() / k;
    const Int8MatmulKey key{m, k, n, bias.defined(), with_residual, epilogue, omp_get_max_threads(), bf16,
                            w.scale.unsafeGetTensorImpl(), w.scale._version(), input_scale};
    if (auto prim = int8_matmul_for(key, w.scale)) {
      at::Tensor out = !with_residual ? at::empty(shape, xq.options().dtype(type))
                       : reuse_residual && residual.is_contiguous() ? residual
                                                                    : residual.contiguous().clone();
      // oneDNN 2's int8 matmul adds the bias before the output scale: dst = scale (sum + bias)
      const at::Tensor wq = w.q.contiguous();
      const at::Tensor xc = xq.contiguous();
      const at::Tensor bc = bias.defined() ? int8_bias_cached(bias, w.scale, input_scale) : bias;
      using dt = dnnl::memory::data_type;
      using tag = dnnl::memory::format_tag;
      auto& eng = cpu_engine();
      std::unordered_map<int, dnnl::memory> args{
          {DNNL_ARG_SRC, dnnl::memory({{m, k}, dt::s8, tag::ab}, eng, xc.data_ptr())},
          {DNNL_ARG_WEIGHTS,
           dnnl::memory(prim->weights, eng, packed_weight(wq, dnnl::memory::data_type::s8, prim->weights).data_ptr())},
          {DNNL_ARG_DST, dnnl::memory({{m, n}, data_type(bf16), tag::ab}, eng, out.data_ptr())}};
      if (bc.defined()) args.emplace(DNNL_ARG_BIAS, dnnl::memory({{1, n}, dt::f32, tag::ab}, eng, bc.data_ptr()));
      execute_with_scratchpad(*prim, args);
      return out;
    }
  }
#endif
  // the same integer products in float: exact while K * 127 * 128 stays under 2^24, close beyond;
  // an int32 sum times input scale x weight scale is the float product
  at::Tensor y = at::linear(xq.to(at::kFloat), w.q.to(at::kFloat)).mul_(w.scale * input_scale);
  if (bias.defined()) y.add_(bias.to(at::kFloat));
  y = aten_epilogue(y, epilogue);
  if (with_residual) y.add_(residual.to(at::kFloat));
  return y.to(type);
}

}  // namespace

at::Tensor linear_int8(const at::Tensor& x, const Int8Weight& w, float input_scale, const at::Tensor& bias,
                       Epilogue epilogue, const at::Tensor& residual, bool reuse_residual) {
  RECORD_FUNCTION("t4t::linear_int8", std::vector<c10::IValue>({x, w.q}));
  const int64_t n = w.q.size(0), k = w.q.size(1);
  const at::ScalarType type = x.scalar_type();
  if (x.dim() < 1 || x.size(-1) != k || (type != at::kFloat && type != at::kBFloat16))
    throw std::invalid_argument("linear_int8: expected a float32 or bfloat16 input [..., " + std::to_string(k) +
                                "], got " + c10::str(x.sizes()) + " " + c10::toString(type));
  const std::vector<int64_t> shape = output_shape(x, n);
  if (residual.defined() && (residual.sizes().vec() != shape || residual.scalar_type() != type))
    throw std::invalid_argument("linear_int8: the residual must be " + std::string(c10::toString(type)) + " " +
                                c10::str(at::IntArrayRef(shape)));
  const at::Tensor xq = quantize_int8(x, input_scale);  // [..., K] int8
  return int8_product(xq, w, input_scale, bias, epilogue, residual, reuse_residual, type, shape);
}

at::Tensor linear_int8_quantized(const at::Tensor& xq, const Int8Weight& w, float input_scale, const at::Tensor& bias,
                                 at::ScalarType out_type, Epilogue epilogue, const at::Tensor& residual,
                                 bool reuse_residual) {
  RECORD_FUNCTION("t4t::linear_int8", std::vector<c10::IValue>({xq, w.q}));
  const int64_t n = w.q.size(0), k = w.q.size(1);
  if (xq.dim() < 1 || xq.size(-1) != k || xq.scalar_type() != at::kChar)
    throw std::invalid_argument("linear_int8_quantized: expected an int8 input [..., " + std::to_string(k) + "], got " +
                                c10::str(xq.sizes()) + " " + c10::toString(xq.scalar_type()));
  if (out_type != at::kFloat && out_type != at::kBFloat16)
    throw std::invalid_argument(std::string("linear_int8_quantized: the result is float32 or bfloat16, not ") +
                                c10::toString(out_type));
  if (!(input_scale > 0.0f) || !std::isfinite(input_scale))
    throw std::invalid_argument("linear_int8_quantized: the input scale must be a positive finite number, got " +
                                std::to_string(input_scale));
  const std::vector<int64_t> shape = output_shape(xq, n);
  if (residual.defined() && (residual.sizes().vec() != shape || residual.scalar_type() != out_type))
    throw std::invalid_argument("linear_int8_quantized: the residual must be " + std::string(c10::toString(out_type)) +
                                " " + c10::str(at::IntArrayRef(shape)));
  return int8_product(xq, w, input_scale, bias, epilogue, residual, reuse_residual, out_type, shape);
}

at::Tensor gather_patches(const at::Tensor& x, int64_t kernel, int64_t stride, int64_t padding) {
  const at::ScalarType type = x.scalar_type();
  if (x.dim() != 4 || !x.device().is_cpu() || (type != at::kChar && type != at::kBFloat16 && type != at::kFloat))
    throw std::invalid_argument("gather_patches: expected a CPU int8, bfloat16 or float32 grid [B, H, W, C], got " +
                                c10::str(x.sizes()) + " " + c10::toString(type));
  if (kernel < 1 || stride < 1 || padding < 0)
    throw std::invalid_argument("gather_patches: kernel " + std::to_string(kernel) + ", stride " +
                                std::to_string(stride) + ", padding " + std::to_string(padding) +
                                ": expected kernel and stride >= 1, padding >= 0");
  const at::Tensor xc = x.contiguous();
  const int64_t B = xc.size(0), H = xc.size(1), W = xc.size(2), C = xc.size(3);
  if (H + 2 * padding < kernel || W + 2 * padding < kernel)
    throw std::invalid_argument("gather_patches: a " + std::to_string(H) + "x" + std::to_string(W) +
                                " grid padded by " + std::to_string(padding) + " is smaller than the kernel " +
                                std::to_string(kernel));
  const int64_t Ho = (H + 2 * padding - kernel) / stride + 1, Wo = (W + 2 * padding - kernel) / stride + 1;
  at::Tensor out = at::empty({B, Ho * Wo, kernel * kernel * C}, xc.options());
  const auto* in = static_cast<const uint8_t*>(xc.data_ptr());
  auto* dst = static_cast<uint8_t*>(out.data_ptr());
  const int64_t bytes = C * static_cast<int64_t>(xc.element_size());  // one tap: a pixel's channels
  const int64_t row = kernel * kernel * bytes;
  if (stride == kernel && padding == 0) {
    // non-overlapping patches (the spatial reductions, pvt v1's patch embeddings): a patch row's
    // kernel taps are adjacent pixels, so each is one run of kernel * C values
    const int64_t run = kernel * bytes;
    at::parallel_for(0, B * Ho, 1, [&](int64_t begin, int64_t end) {
      for (int64_t bo = begin; bo < end; ++bo) {
        const int64_t b = bo / Ho, oy = bo % Ho;
        for (int64_t ky = 0; ky < kernel; ++ky) {
          const uint8_t* src = in + ((b * H + oy * kernel + ky) * W) * bytes;
          uint8_t* d = dst + bo * Wo * row + ky * run;
          for (int64_t ox = 0; ox < Wo; ++ox) std::memcpy(d + ox * row, src + ox * run, static_cast<size_t>(run));
        }
      }
    });
    return out;
  }
  at::parallel_for(0, B * Ho, 1, [&](int64_t begin, int64_t end) {
    for (int64_t bo = begin; bo < end; ++bo) {
      const int64_t b = bo / Ho, oy = bo % Ho;
      for (int64_t ox = 0; ox < Wo; ++ox) {
        uint8_t* patch = dst + (bo * Wo + ox) * row;
        for (int64_t ky = 0; ky < kernel; ++ky) {
          const int64_t iy = oy * stride + ky - padding;
          for (int64_t kx = 0; kx < kernel; ++kx) {
            const int64_t ix = ox * stride + kx - padding;
            uint8_t* tap = patch + (ky * kernel + kx) * bytes;
            if (iy < 0 || iy >= H || ix < 0 || ix >= W) std::memset(tap, 0, bytes);  // 0 in all three types
            else std::memcpy(tap, in + ((b * H + iy) * W + ix) * bytes, bytes);
          }
        }
      }
    }
  });
  return out;
}

at::Tensor gather_patches_nchw(const at::Tensor& x, int64_t kernel) {
  const at::ScalarType type = x.scalar_type();
  if (x.dim() != 4 || !x.device().is_cpu() || (type != at::kChar && type != at::kBFloat16 && type != at::kFloat))
    throw std::invalid_argument("gather_patches_nchw: expected a CPU int8, bfloat16 or float32 image [B, C, H, W], got " +
                                c10::str(x.sizes()) + " " + c10::toString(type));
  if (kernel < 1 || kernel > x.size(2) || kernel > x.size(3))
    throw std::invalid_argument("gather_patches_nchw: kernel " + std::to_string(kernel) + " for a " +
                                std::to_string(x.size(2)) + "x" + std::to_string(x.size(3)) +
                                " image: expected 1 to the smaller side");
  const at::Tensor xc = x.contiguous();
  const int64_t B = xc.size(0), C = xc.size(1), H = xc.size(2), W = xc.size(3);
  const int64_t Ho = H / kernel, Wo = W / kernel;
  at::Tensor out = at::empty({B, Ho * Wo, C * kernel * kernel}, xc.options());
  const auto* in = static_cast<const uint8_t*>(xc.data_ptr());
  auto* dst = static_cast<uint8_t*>(out.data_ptr());
  const int64_t element = static_cast<int64_t>(xc.element_size());
  const int64_t run = kernel * element;  // one patch row: kernel values, contiguous in both
  const int64_t patch = C * kernel * run;
  // the copy of one patch row, of a size known at compile time where it is a common one (inlined
  // moves instead of a call per run)
  const auto rows = [&](auto fixed) {
    constexpr int64_t kFixed = decltype(fixed)::value;
    at::parallel_for(0, B * Ho, 1, [&](int64_t begin, int64_t end) {
      for (int64_t bo = begin; bo < end; ++bo) {
        const int64_t b = bo / Ho, oy = bo % Ho;
        uint8_t* row_of_patches = dst + bo * Wo * patch;
        for (int64_t c = 0; c < C; ++c)
          for (int64_t ky = 0; ky < kernel; ++ky) {
            const uint8_t* src = in + (((b * C + c) * H) + oy * kernel + ky) * W * element;
            uint8_t* d = row_of_patches + (c * kernel + ky) * run;
            for (int64_t ox = 0; ox < Wo; ++ox)
              std::memcpy(d + ox * patch, src + ox * run, static_cast<size_t>(kFixed > 0 ? kFixed : run));
          }
      }
    });
  };
  if (run == 8) rows(std::integral_constant<int64_t, 8>());         // bfloat16, kernel 4
  else if (run == 16) rows(std::integral_constant<int64_t, 16>());  // float32, kernel 4
  else rows(std::integral_constant<int64_t, 0>());
  return out;
}

bool cpu_has_int8_products() {
  const char* off = std::getenv("T4T_NO_VNNI");
  if (off != nullptr && *off != '\0' && std::string(off) != "0") return false;
#if T4T_HAVE_DNNL
  const dnnl::cpu_isa isa = dnnl::get_effective_cpu_isa();
  return isa == dnnl::cpu_isa::avx512_core_vnni || isa == dnnl::cpu_isa::avx512_core_bf16 ||
         isa == dnnl::cpu_isa::avx512_core_amx || isa == dnnl::cpu_isa::avx2_vnni;
#else
  return false;
#endif
}

at::Tensor depthwise_conv3x3(const at::Tensor& x, const at::Tensor& weight, const at::Tensor& bias, int64_t H,
                             int64_t W, Epilogue act, float quantize_step) {
  RECORD_FUNCTION("t4t::depthwise_conv3x3", std::vector<c10::IValue>({x, weight}));
  if (quantize_step != 0.0f && !(quantize_step > 0.0f && std::isfinite(quantize_step)))
    throw std::invalid_argument("depthwise_conv3x3: the quantisation step must be a positive finite number, got " +
                                std::to_string(quantize_step));
  if (x.dim() != 3 || x.size(1) != H * W || weight.dim() != 4 || weight.size(0) != x.size(2) || weight.size(1) != 1 ||
      weight.size(2) != 3 || weight.size(3) != 3 || (bias.defined() && bias.numel() != x.size(2)))
    throw std::invalid_argument("depthwise_conv3x3: expected tokens [B, H*W, C] with H*W = " + std::to_string(H * W) +
                                ", a weight [C, 1, 3, 3] and a bias [C], got " + c10::str(x.sizes()) + ", " +
                                c10::str(weight.sizes()) + (bias.defined() ? ", " + c10::str(bias.sizes()) : ""));
  const int64_t B = x.size(0), C = x.size(2);
  if (bf16_in_place_ok(x) && !(c10::GradMode::is_enabled() && weight.requires_grad())) {
    static DerivedTensorCache taps;
    // [C, 1, 3, 3] -> [9, C] float32: one vector of 16 channels per tap
    const at::Tensor w = taps.get(weight, [](const at::Tensor& source) {
      return source.to(at::kFloat).reshape({source.size(0), 9}).t().contiguous();
    });
    const at::Tensor b = bias.defined() ? as_float_cached(bias).contiguous() : at::Tensor();
    const bool quantise = quantize_step > 0.0f;
    at::Tensor y = quantise ? at::empty(x.sizes(), x.options().dtype(at::kChar)) : at::empty_like(x);
    const auto* in = reinterpret_cast<const uint16_t*>(x.data_ptr());
    auto* out = quantise ? nullptr : reinterpret_cast<uint16_t*>(y.data_ptr());
    auto* out8 = quantise ? reinterpret_cast<int8_t*>(y.data_ptr()) : nullptr;
    const int code = act == Epilogue::Gelu ? 1 : act == Epilogue::Hardswish ? 2 : 0;
    const float* wp = w.data_ptr<float>();
    const float* bp = b.defined() ? b.data_ptr<float>() : nullptr;
    // tasks: rows of one image each (at least 16K values a task)
    const int64_t grain = std::max<int64_t>(1, 16384 / std::max<int64_t>(W * C, 1));
    at::parallel_for(0, B * H, grain, [&](int64_t begin, int64_t end) {
      for (int64_t r = begin; r < end;) {
        const int64_t image = r / H, last = std::min(end, (image + 1) * H);
        detail::dwconv3x3_bf16_avx512(in + image * H * W * C, out ? out + image * H * W * C : nullptr, H, W, C, wp,
                                      bp, code, r - image * H, last - image * H,
                                      out8 ? out8 + image * H * W * C : nullptr, quantize_step);
        r = last;
      }
    });
    return y;
  }
  const at::Tensor grid = x.reshape({B, H, W, C}).permute({0, 3, 1, 2});
  at::Tensor y = at::conv2d(grid, weight, bias, {1, 1}, {1, 1}, {1, 1}, C).permute({0, 2, 3, 1}).reshape({B, H * W, C});
  if (act == Epilogue::Gelu) y = at::gelu(y);
  else if (act == Epilogue::Hardswish) y = at::hardswish(y);
  if (quantize_step > 0.0f) return quantize_int8(y, quantize_step);
  return y.contiguous();
}

at::Tensor hardswish_(at::Tensor x) {
  RECORD_FUNCTION("t4t::hardswish_", std::vector<c10::IValue>({x}));
  if (bf16_in_place_ok(x)) {
    map_in_place_bf16(x, detail::hardswish_bf16_avx512);
    return x;
  }
  return at::hardswish_(x);
}

at::Tensor gelu(at::Tensor x) {
  RECORD_FUNCTION("t4t::gelu", std::vector<c10::IValue>({x}));
  if (bf16_in_place_ok(x)) {
    map_in_place_bf16(x, detail::gelu_bf16_avx512);
    return x;
  }
#if T4T_HAVE_DNNL
  const bool bf16 = x.scalar_type() == at::kBFloat16;
  if (onednn_linear_enabled() && x.device().is_cpu() && (x.scalar_type() == at::kFloat || bf16) && x.is_contiguous() &&
      x.numel() > 0 && !(c10::GradMode::is_enabled() && x.requires_grad())) {
    if (auto prim = gelu_for(x.numel(), bf16)) {
      const dnnl::memory m({{x.numel()}, data_type(bf16), dnnl::memory::format_tag::a}, cpu_engine(), x.data_ptr());
      std::unordered_map<int, dnnl::memory> args{{DNNL_ARG_SRC, m}, {DNNL_ARG_DST, m}};
      execute_with_scratchpad(*prim, args);
      return x;
    }
  }
#endif
  return at::gelu(x);
}

}  // namespace t4t::kernels
