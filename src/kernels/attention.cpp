// Attention dispatch: argument checks, the reference path, the choice of the fused kernel.
#include "t4t/kernels/attention.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <ATen/record_function.h>
#include <c10/core/GradMode.h>

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <sstream>

#include "kernels/attention_internal.h"
#include "kernels/cpu.h"
#include "t4t/core/error.h"

namespace t4t::kernels {
namespace detail {

#ifndef _OPENMP
namespace {

// ATen's parallel_for is a header template whose OpenMP pragmas only take effect in files
// compiled with -fopenmp; without it, it runs serially. Then this file calls the entry point that
// `#pragma omp parallel` compiles to, in the OpenMP runtime libtorch itself loaded (libgomp), so
// the kernels share torch's warm thread pool. Looked up at run time: libtorch links it, we don't.
using GompParallel = void (*)(void (*)(void*), void*, unsigned, unsigned);
using OmpInt = int (*)();

struct OpenMpRuntime {
  GompParallel parallel = nullptr;
  OmpInt thread_num = nullptr;
  OmpInt num_threads = nullptr;
  OpenMpRuntime() {
    parallel = reinterpret_cast<GompParallel>(::dlsym(RTLD_DEFAULT, "GOMP_parallel"));
    thread_num = reinterpret_cast<OmpInt>(::dlsym(RTLD_DEFAULT, "omp_get_thread_num"));
    num_threads = reinterpret_cast<OmpInt>(::dlsym(RTLD_DEFAULT, "omp_get_num_threads"));
    if (!thread_num || !num_threads) parallel = nullptr;
  }
};

const OpenMpRuntime& openmp() {
  static const OpenMpRuntime runtime;
  return runtime;
}

struct ParallelJob {
  int64_t n;
  const std::function<void(int64_t, int64_t)>* fn;
  std::mutex mutex;
  std::exception_ptr error;
};

void run_chunk(void* data) {
  auto* job = static_cast<ParallelJob*>(data);
  const int64_t threads = openmp().num_threads(), tid = openmp().thread_num();
  const int64_t chunk = (job->n + threads - 1) / threads;
  const int64_t begin = tid * chunk, end = std::min(job->n, begin + chunk);
  if (begin >= end) return;
  try {
    (*job->fn)(begin, end);
  } catch (...) {
    std::lock_guard<std::mutex> lock(job->mutex);
    if (!job->error) job->error = std::current_exception();
  }
}

}  // namespace
#endif

void parallel_tasks(int64_t n, const std::function<void(int64_t, int64_t)>& fn) {
  if (n <= 0) return;
#ifdef _OPENMP
  at::parallel_for(0, n, 1, [&](int64_t begin, int64_t end) { fn(begin, end); });
#else
  const int64_t threads = std::min<int64_t>(at::get_num_threads(), n);
  if (threads <= 1 || at::in_parallel_region() || !openmp().parallel) {
    fn(0, n);
    return;
  }
  ParallelJob job;
  job.n = n;
  job.fn = &fn;
  openmp().parallel(&run_chunk, &job, static_cast<unsigned>(threads), 0);
  if (job.error) std::rethrow_exception(job.error);
#endif
}

bool cpu_has_avx512() {
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
                          __builtin_cpu_supports("fma");
  return yes;
}

}  // namespace detail

namespace {

std::string shape_of(const at::Tensor& t) {
  std::ostringstream s;
  s << t.sizes();
  return s.str();
}

// Checks shapes, dtypes and devices; returns nothing, throws t4t::Error naming the problem.
void check_arguments(const at::Tensor& q, const at::Tensor& kv, int64_t heads) {
  check(q.defined() && kv.defined(), "attention: q and kv must be defined tensors");
  check(q.dim() == 3, "attention: q must be [B, N, C], got " + shape_of(q));
  check(kv.dim() == 3, "attention: kv must be [B, M, 2C], got " + shape_of(kv));
  check(heads > 0, "attention: heads must be positive, got " + std::to_string(heads));
  const int64_t c = q.size(2);
  check(c > 0 && c % heads == 0, "attention: the channels of q (" + std::to_string(c) +
                                     ") must be a positive multiple of heads (" +
                                     std::to_string(heads) + ")");
  check(kv.size(0) == q.size(0), "attention: q " + shape_of(q) + " and kv " + shape_of(kv) +
                                     " must have the same batch size");
  check(kv.size(2) == 2 * c, "attention: kv must have 2C = " + std::to_string(2 * c) +
                                 " channels (keys then values) for q " + shape_of(q) + ", got " +
                                 shape_of(kv));
  check(kv.size(1) > 0, "attention: kv has no tokens: " + shape_of(kv));
  check(q.scalar_type() == kv.scalar_type(),
        std::string("attention: q and kv must have the same dtype, got ") +
            c10::toString(q.scalar_type()) + " and " + c10::toString(kv.scalar_type()));
  check(at::isFloatingType(q.scalar_type()),
        std::string("attention: q and kv must be floating point, got ") +
            c10::toString(q.scalar_type()));
  check(q.device() == kv.device(), "attention: q and kv must be on the same device");
}

bool fused_dtype(const at::Tensor& t) {
  return t.scalar_type() == at::kFloat || t.scalar_type() == at::kBFloat16;
}

bool cpu_has_avx2() {
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

bool cpu_has_avx512_bf16() { return detail::cpu_has_avx512() && __builtin_cpu_supports("avx512bf16"); }

// The int8 kernel computes a task that its bound does not suit with the bfloat16 kernel: it needs both.
bool cpu_has_avx512_vnni() { return cpu_has_avx512_bf16() && __builtin_cpu_supports("avx512vnni"); }

constexpr AttentionKernel kAllKernels[] = {
    AttentionKernel::Reference, AttentionKernel::Scalar, AttentionKernel::Avx2,
    AttentionKernel::Avx512, AttentionKernel::Avx512Bf16, AttentionKernel::Avx512Vnni};

const char* requirement(AttentionKernel kernel) {
  switch (kernel) {
    case AttentionKernel::Avx2: return "AVX2 and FMA";
    case AttentionKernel::Avx512: return "AVX-512 (F, BW, DQ, VL)";
    case AttentionKernel::Avx512Bf16: return "AVX-512 (F, BW, DQ, VL) and AVX512-BF16";
    case AttentionKernel::Avx512Vnni: return "AVX-512 (F, BW, DQ, VL), AVX512-BF16 and AVX512-VNNI";
    default: return "nothing";
  }
}

// The kernel forced by T4T_ATTENTION_KERNEL, or false when it is unset, empty or "auto".
bool forced_kernel(AttentionKernel* kernel) {
  const char* env = std::getenv("T4T_ATTENTION_KERNEL");
  if (!env || !*env || std::string(env) == "auto") return false;
  try {
    *kernel = parse_attention_kernel(env);
  } catch (const Error& e) {
    throw Error(std::string("T4T_ATTENTION_KERNEL: ") + e.what());
  }
  return true;
}

void require_available(AttentionKernel kernel) {
  if (attention_kernel_available(kernel)) return;
  throw Error(std::string("attention kernel '") + name(kernel) + "' needs " + requirement(kernel) +
              ", which this CPU does not have (best available: " + name(best_attention_kernel()) +
              ")");
}

at::Tensor run_fused(AttentionKernel kernel, const at::Tensor& q, const at::Tensor& kv,
                     int64_t heads, double scale) {
  check(q.device().is_cpu(), std::string("attention kernel '") + name(kernel) +
                                 "' runs on the CPU only, the tensors are on " +
                                 q.device().str());
  check(fused_dtype(q), std::string("attention kernel '") + name(kernel) +
                            "' takes float32 or bfloat16, got " + c10::toString(q.scalar_type()));
  at::NoGradGuard no_grad;
  // bfloat16 tensors: the bf16 kernel reads and writes them as they are; the float32 kernels
  // get float32 copies, rounded back once at the end
  const bool bf16 = q.scalar_type() == at::kBFloat16;
  const bool native_bf16 =
      bf16 && (kernel == AttentionKernel::Avx512Bf16 || kernel == AttentionKernel::Avx512Vnni);
  at::Tensor qf = bf16 && !native_bf16 ? q.to(at::kFloat) : q;
  at::Tensor kvf = bf16 && !native_bf16 ? kv.to(at::kFloat) : kv;
  // the kernels walk rows by stride but need the channels contiguous
  if (qf.stride(2) != 1) qf = qf.contiguous();
  if (kvf.stride(2) != 1) kvf = kvf.contiguous();
  const int64_t b = q.size(0), n = q.size(1), c = q.size(2), m = kv.size(1);
  at::Tensor out = at::empty({b, n, c}, qf.options());

  detail::AttentionProblem p;
  if (native_bf16) {
    p.q_bf16 = reinterpret_cast<const uint16_t*>(qf.data_ptr<at::BFloat16>());
    p.kv_bf16 = reinterpret_cast<const uint16_t*>(kvf.data_ptr<at::BFloat16>());
    p.out_bf16 = reinterpret_cast<uint16_t*>(out.data_ptr<at::BFloat16>());
  } else {
    p.q = qf.data_ptr<float>();
    p.kv = kvf.data_ptr<float>();
    p.out = out.data_ptr<float>();
  }
  p.q_batch_stride = qf.stride(0);
  p.q_row_stride = qf.stride(1);
  p.kv_batch_stride = kvf.stride(0);
  p.kv_row_stride = kvf.stride(1);
  p.out_batch_stride = out.stride(0);
  p.out_row_stride = out.stride(1);
  p.batch = b;
  p.queries = n;
  p.keys = m;
  p.heads = heads;
  p.head_dim = c / heads;
  p.scale = static_cast<float>(scale);
  switch (kernel) {
    case AttentionKernel::Scalar: detail::attention_scalar_f32(p); break;
    case AttentionKernel::Avx2: detail::attention_avx2_f32(p); break;
    case AttentionKernel::Avx512: detail::attention_avx512_f32(p); break;
    case AttentionKernel::Avx512Bf16: detail::attention_avx512_bf16(p); break;
    case AttentionKernel::Avx512Vnni: detail::attention_avx512_vnni(p); break;
    case AttentionKernel::Reference: break;  // handled by the caller
  }
  return bf16 && !native_bf16 ? out.to(at::kBFloat16) : out;
}

}  // namespace

const char* name(AttentionKernel kernel) {
  switch (kernel) {
    case AttentionKernel::Reference: return "reference";
    case AttentionKernel::Scalar: return "scalar";
    case AttentionKernel::Avx2: return "avx2";
    case AttentionKernel::Avx512: return "avx512";
    case AttentionKernel::Avx512Bf16: return "avx512_bf16";
    case AttentionKernel::Avx512Vnni: return "avx512_vnni";
  }
  return "unknown";
}

AttentionKernel parse_attention_kernel(const std::string& text) {
  for (AttentionKernel k : kAllKernels)
    if (text == name(k)) return k;
  throw Error("unknown attention kernel '" + text +
              "', expected one of: reference, scalar, avx2, avx512, avx512_bf16, avx512_vnni");
}

bool attention_kernel_available(AttentionKernel kernel) {
  switch (kernel) {
    case AttentionKernel::Reference:
    case AttentionKernel::Scalar: return true;
    case AttentionKernel::Avx2: return cpu_has_avx2();
    case AttentionKernel::Avx512: return detail::cpu_has_avx512();
    case AttentionKernel::Avx512Bf16: return cpu_has_avx512_bf16();
    case AttentionKernel::Avx512Vnni: return cpu_has_avx512_vnni();
  }
  return false;
}

AttentionKernel best_attention_kernel() {
  static const AttentionKernel best = detail::cpu_has_avx512() ? AttentionKernel::Avx512
                                      : cpu_has_avx2() ? AttentionKernel::Avx2
                                                       : AttentionKernel::Scalar;
  return best;
}

AttentionKernel selected_attention_kernel(at::ScalarType dtype) {
  AttentionKernel kernel;
  if (!forced_kernel(&kernel)) {
    if (dtype == at::kBFloat16 && cpu_has_avx512_bf16()) return AttentionKernel::Avx512Bf16;
    return best_attention_kernel();
  }
  require_available(kernel);
  return kernel;
}

at::Tensor attention_reference(const at::Tensor& q, const at::Tensor& kv, int64_t heads,
                               double scale) {
  check_arguments(q, kv, heads);
  const int64_t b = q.size(0), n = q.size(1), c = q.size(2), m = kv.size(1), d = c / heads;
  const at::Tensor qh = (q * scale).reshape({b, n, heads, d}).transpose(1, 2);  // [B, h, N, d]
  const at::Tensor kvh = kv.reshape({b, m, 2, heads, d}).permute({2, 0, 3, 1, 4});  // [2,B,h,M,d]
  const at::Tensor probs = at::matmul(qh, kvh[0].transpose(-2, -1)).softmax(-1);
  return at::matmul(probs, kvh[1]).transpose(1, 2).reshape({b, n, c});
}

at::Tensor attention_with(AttentionKernel kernel, const at::Tensor& q, const at::Tensor& kv,
                          int64_t heads, double scale) {
  check_arguments(q, kv, heads);
  if (kernel == AttentionKernel::Reference) return attention_reference(q, kv, heads, scale);
  require_available(kernel);
  return run_fused(kernel, q, kv, heads, scale);
}

namespace {
// Whether a fused kernel may take these (checked) tensors: on the CPU, float32 or bfloat16, no gradient.
bool fused_applies(const at::Tensor& q, const at::Tensor& kv) {
  const bool needs_grad = c10::GradMode::is_enabled() && (q.requires_grad() || kv.requires_grad());
  return q.device().is_cpu() && fused_dtype(q) && !needs_grad;
}

at::Tensor attention_checked(const at::Tensor& q, const at::Tensor& kv, int64_t heads, double scale) {
  const AttentionKernel kernel = selected_attention_kernel(q.scalar_type());
  if (kernel == AttentionKernel::Reference || !fused_applies(q, kv)) return attention_reference(q, kv, heads, scale);
  return run_fused(kernel, q, kv, heads, scale);
}
}  // namespace

at::Tensor attention(const at::Tensor& q, const at::Tensor& kv, int64_t heads, double scale) {
  RECORD_FUNCTION("t4t::attention", std::vector<c10::IValue>({q, kv}));  // visible to the PyTorch profiler
  check_arguments(q, kv, heads);
  return attention_checked(q, kv, heads, scale);
}

at::Tensor attention_int8(const at::Tensor& q, const at::Tensor& kv, int64_t heads, double scale) {
  RECORD_FUNCTION("t4t::attention_int8", std::vector<c10::IValue>({q, kv}));
  check_arguments(q, kv, heads);
  AttentionKernel forced;
  if (forced_kernel(&forced) || !cpu_has_avx512_vnni() || !fused_applies(q, kv))
    return attention_checked(q, kv, heads, scale);
  return run_fused(AttentionKernel::Avx512Vnni, q, kv, heads, scale);
}

}  // namespace t4t::kernels
