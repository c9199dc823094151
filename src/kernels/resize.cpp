#include "t4t/kernels/resize.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <ATen/record_function.h>
#include <c10/core/GradMode.h>

#include <algorithm>
#include <atomic>
#include <type_traits>
#include <vector>

#include <immintrin.h>

#include "kernels/cpu.h"
#include "t4t/core/error.h"

namespace t4t::kernels {

namespace {

// Source index and weights along one axis, by ATen's rules (area_pixel_compute_source_index).
struct Tap {
  int64_t i0, i1;
  float w0, w1;
};

std::vector<Tap> taps(int64_t in, int64_t out, bool align_corners) {
  std::vector<Tap> t(static_cast<size_t>(out));
  // in double, as ATen's CPU kernel computes the scale and source position
  const double scale = align_corners ? (out > 1 ? static_cast<double>(in - 1) / static_cast<double>(out - 1) : 0.0)
                                     : static_cast<double>(in) / static_cast<double>(out);
  for (int64_t o = 0; o < out; ++o) {
    double src = align_corners ? scale * static_cast<double>(o) : scale * (static_cast<double>(o) + 0.5) - 0.5;
    if (src < 0) src = 0;
    const auto i0 = static_cast<int64_t>(src);
    const auto w1 = static_cast<float>(src - static_cast<double>(i0));
    t[static_cast<size_t>(o)] = {i0, i0 + (i0 < in - 1 ? 1 : 0), 1.0f - w1, w1};
  }
  return t;
}

// One plane's source rows interpolated across to `width` columns: [H, W] -> [H, width], in float
template <class T>
void interpolate_across(const T* plane, int64_t H, int64_t W, const std::vector<Tap>& cols, float* dst) {
  const auto width = static_cast<int64_t>(cols.size());
  for (int64_t y = 0; y < H; ++y) {
    const T* src = plane + y * W;
    float* row = dst + y * width;
    for (int64_t c = 0; c < width; ++c) {
      const Tap& tx = cols[static_cast<size_t>(c)];
      row[c] = tx.w0 * static_cast<float>(src[tx.i0]) + tx.w1 * static_cast<float>(src[tx.i1]);
    }
  }
}

std::atomic<bool> g_vectorised{true};

// AVX-512 forms of the upscaling's two passes: the same float operations in the same order as the
// plain loops (w0 a, w1 b, then their sum; no fused multiply-add), so the results are equal bit for
// bit whichever runs. Across: each 16 output columns read a window of 32 source columns starting at
// the first one's left tap (an upscaling's 16 columns span at most 17), two in-register permutes
// pick each column's two taps from it.
struct AcrossPlan {
  std::vector<int32_t> start;   // per 16 columns: the window's first source column
  std::vector<int32_t> index;   // per 16 columns: 16 left, then 16 right taps, relative to start
  std::vector<float> weight;    // per 16 columns: 16 left, then 16 right weights
};

// The plan for `cols` (a row of W source columns); empty where some 16 columns span 32 or more.
AcrossPlan plan_across(const std::vector<Tap>& cols) {
  AcrossPlan p;
  const auto width = static_cast<int64_t>(cols.size());
  const int64_t vectors = (width + 15) / 16;
  p.start.resize(static_cast<size_t>(vectors));
  p.index.resize(static_cast<size_t>(32 * vectors));
  p.weight.resize(static_cast<size_t>(32 * vectors));
  for (int64_t v = 0; v < vectors; ++v) {
    const int64_t start = cols[static_cast<size_t>(16 * v)].i0;
    int32_t* index = p.index.data() + 32 * v;
    float* weight = p.weight.data() + 32 * v;
    for (int64_t j = 0; j < 16; ++j) {
      const Tap& t = cols[static_cast<size_t>(std::min(16 * v + j, width - 1))];  // the tail repeats the last
      if (t.i0 < start || t.i1 - start >= 32) return {};
      index[j] = static_cast<int32_t>(t.i0 - start);
      index[16 + j] = static_cast<int32_t>(t.i1 - start);
      weight[j] = t.w0;
      weight[16 + j] = t.w1;
    }
    p.start[static_cast<size_t>(v)] = static_cast<int32_t>(start);
  }
  return p;
}

#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,avx512dq,avx512vl")
// GCC 12 warns about the deliberately undefined registers inside its own rounding intrinsics
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

// w0 a + w1 b rounded as the plain loops round it: two products, then their sum. (GCC would fuse
// the intrinsics' plain vector products and sum into one multiply-add; the explicitly rounded forms
// are instructions of their own.)
inline __m512 blend(__m512 w0, __m512 a, __m512 w1, __m512 b) {
  constexpr int kRound = _MM_FROUND_CUR_DIRECTION;
  return _mm512_add_round_ps(_mm512_mul_round_ps(w0, a, kRound), _mm512_mul_round_ps(w1, b, kRound), kRound);
}

__mmask16 first_lanes(int64_t n) {
  return n >= 16 ? static_cast<__mmask16>(0xffff) : static_cast<__mmask16>((1u << std::max<int64_t>(n, 0)) - 1);
}

// interpolate_across with a plan: [H, W] float rows -> [H, width]
void interpolate_across_avx512(const float* plane, int64_t H, int64_t W, const AcrossPlan& p, int64_t width,
                               float* dst) {
  const auto vectors = static_cast<int64_t>(p.start.size());
  for (int64_t y = 0; y < H; ++y) {
    const float* src = plane + y * W;
    float* row = dst + y * width;
    for (int64_t v = 0; v < vectors; ++v) {
      const int64_t start = p.start[static_cast<size_t>(v)];
      const __m512 lo = _mm512_maskz_loadu_ps(first_lanes(W - start), src + start);
      const __m512 hi = _mm512_maskz_loadu_ps(first_lanes(W - start - 16), src + start + 16);
      const int32_t* index = p.index.data() + 32 * v;
      const float* weight = p.weight.data() + 32 * v;
      const __m512 a = _mm512_permutex2var_ps(lo, _mm512_loadu_si512(index), hi);
      const __m512 b = _mm512_permutex2var_ps(lo, _mm512_loadu_si512(index + 16), hi);
      const __m512 sum = blend(_mm512_loadu_ps(weight), a, _mm512_loadu_ps(weight + 16), b);
      _mm512_mask_storeu_ps(row + 16 * v, first_lanes(width - 16 * v), sum);
    }
  }
}

// dst[c] = w0 r0[c] + w1 r1[c], c < n
void blend_rows_avx512(const float* r0, const float* r1, float w0, float w1, float* dst, int64_t n) {
  const __m512 a = _mm512_set1_ps(w0), b = _mm512_set1_ps(w1);
  for (int64_t c = 0; c < n; c += 16) {
    const __mmask16 m = first_lanes(n - c);
    _mm512_mask_storeu_ps(dst + c, m, blend(a, _mm512_maskz_loadu_ps(m, r0 + c), b, _mm512_maskz_loadu_ps(m, r1 + c)));
  }
}

// One output row of resize_bilinear_argmax: for 16 columns at a time, the blend of every class's two
// rows (planes `plane` floats apart) and the running arg-max kept in registers, as uint8 ids.
void blend_argmax_row_avx512(const float* r0, const float* r1, int64_t plane, int64_t classes, float w0, float w1,
                             uint8_t* dst, int64_t n) {
  const __m512 a = _mm512_set1_ps(w0), b = _mm512_set1_ps(w1);
  for (int64_t c = 0; c < n; c += 16) {
    const __mmask16 m = first_lanes(n - c);
    __m512 best = blend(a, _mm512_maskz_loadu_ps(m, r0 + c), b, _mm512_maskz_loadu_ps(m, r1 + c));
    __m512i arg = _mm512_setzero_si512();
    for (int64_t k = 1; k < classes; ++k) {
      const __m512 v = blend(a, _mm512_maskz_loadu_ps(m, r0 + k * plane + c), b, _mm512_maskz_loadu_ps(m, r1 + k * plane + c));
      // torch's arg-max: the first maximum wins, and a NaN counts as the maximum
      const __mmask16 take = _mm512_cmp_ps_mask(v, best, _CMP_GT_OQ) |
                             (_mm512_cmp_ps_mask(v, v, _CMP_UNORD_Q) & _mm512_cmp_ps_mask(best, best, _CMP_ORD_Q));
      best = _mm512_mask_mov_ps(best, take, v);
      arg = _mm512_mask_mov_epi32(arg, take, _mm512_set1_epi32(static_cast<int32_t>(k)));
    }
    _mm_mask_storeu_epi8(dst + c, m, _mm512_cvtepi32_epi8(arg));
  }
}

#pragma GCC diagnostic pop
#pragma GCC pop_options

// The upscaling's across pass by the plan where the CPU has AVX-512 and the plan exists, else plainly
void across(const float* plane, int64_t H, int64_t W, const std::vector<Tap>& cols, const AcrossPlan& plan,
            float* dst) {
  if (!plan.start.empty()) interpolate_across_avx512(plane, H, W, plan, static_cast<int64_t>(cols.size()), dst);
  else interpolate_across(plane, H, W, cols, dst);
}

// The plan where the vectorised passes apply (an empty one otherwise)
AcrossPlan plan_for(const std::vector<Tap>& cols) {
  return g_vectorised.load() && detail::cpu_has_avx512() ? plan_across(cols) : AcrossPlan{};
}

// The resize of `planes` planes [H, W] -> [height, width]. Sums in float whatever T is (float or
// bfloat16: the bfloat16 mode's decoder maps, rounded once when written as U).
template <class T, class U>
void resize_planes(const T* in, U* o, int64_t planes, int64_t H, int64_t W, int64_t height, int64_t width,
                   const std::vector<Tap>& rows, const std::vector<Tap>& cols) {
  if (H <= 2 * height) {
    // Upscaling (the logits): each source row is interpolated across once into a plane buffer,
    // then every output row is a blend of two such rows (both passes in AVX-512 where planned).
    const AcrossPlan plan = plan_for(cols);
    at::parallel_for(0, planes, 1, [&](int64_t begin, int64_t end) {
      std::vector<float> across_rows(static_cast<size_t>(H * width));
      // a bfloat16 plane is widened once, so that the taps read plain floats
      std::vector<float> source(std::is_same_v<T, float> ? 0 : static_cast<size_t>(H * W));
      for (int64_t plane = begin; plane < end; ++plane) {
        if constexpr (std::is_same_v<T, float>) {
          across(in + plane * H * W, H, W, cols, plan, across_rows.data());
        } else {
          const T* p = in + plane * H * W;
          for (int64_t i = 0; i < H * W; ++i) source[static_cast<size_t>(i)] = static_cast<float>(p[i]);
          across(source.data(), H, W, cols, plan, across_rows.data());
        }
        for (int64_t y = 0; y < height; ++y) {
          const Tap& ty = rows[static_cast<size_t>(y)];
          const float* r0 = across_rows.data() + ty.i0 * width;
          const float* r1 = across_rows.data() + ty.i1 * width;
          U* dst = o + (plane * height + y) * width;
          const float w0 = ty.w0, w1 = ty.w1;
          if constexpr (std::is_same_v<U, float>) {
            if (!plan.start.empty()) {
              blend_rows_avx512(r0, r1, w0, w1, dst, width);
              continue;
            }
          }
          for (int64_t c = 0; c < width; ++c) dst[c] = static_cast<U>(w0 * r0[c] + w1 * r1[c]);
        }
      }
    });
    return;
  }
  // Downscaling: one task = one output row of one plane, from its two source rows
  at::parallel_for(0, planes * height, std::max<int64_t>(1, 16384 / std::max<int64_t>(width, 1)),
                   [&](int64_t begin, int64_t end) {
                     for (int64_t r = begin; r < end; ++r) {
                       const int64_t plane = r / height, y = r % height;
                       const Tap& ty = rows[static_cast<size_t>(y)];
                       const T* r0 = in + (plane * H + ty.i0) * W;
                       const T* r1 = in + (plane * H + ty.i1) * W;
                       U* dst = o + r * width;
                       for (int64_t c = 0; c < width; ++c) {
                         const Tap& tx = cols[static_cast<size_t>(c)];
                         dst[c] = static_cast<U>(
                             ty.w0 * (tx.w0 * static_cast<float>(r0[tx.i0]) + tx.w1 * static_cast<float>(r0[tx.i1])) +
                             ty.w1 * (tx.w0 * static_cast<float>(r1[tx.i0]) + tx.w1 * static_cast<float>(r1[tx.i1])));
                       }
                     }
                   });
}

}  // namespace

namespace {
at::Tensor resize(const at::Tensor& x, int64_t height, int64_t width, bool align_corners, bool float_out) {
  RECORD_FUNCTION("t4t::resize_bilinear", std::vector<c10::IValue>({x}));
  check(x.dim() == 4, "bilinear resizing needs [N, C, H, W], got " + std::to_string(x.dim()) + " dimensions");
  check(height > 0 && width > 0, "bilinear resizing to " + std::to_string(height) + "x" + std::to_string(width));
  const at::ScalarType type = x.scalar_type();
  if (x.size(2) == height && x.size(3) == width) return float_out ? x.to(at::kFloat) : x;
  const bool fast = x.device().is_cpu() && (type == at::kFloat || type == at::kBFloat16) && x.is_contiguous() &&
                    x.numel() > 0 && !(c10::GradMode::is_enabled() && x.requires_grad());
  if (!fast) return at::upsample_bilinear2d(float_out ? x.to(at::kFloat) : x, {height, width}, align_corners);
  const int64_t planes = x.size(0) * x.size(1), H = x.size(2), W = x.size(3);
  const std::vector<Tap> rows = taps(H, height, align_corners), cols = taps(W, width, align_corners);
  at::Tensor out = at::empty({x.size(0), x.size(1), height, width}, x.options().dtype(float_out ? at::kFloat : type));
  if (type == at::kFloat)
    resize_planes(x.data_ptr<float>(), out.data_ptr<float>(), planes, H, W, height, width, rows, cols);
  else if (float_out)
    resize_planes(x.data_ptr<at::BFloat16>(), out.data_ptr<float>(), planes, H, W, height, width, rows, cols);
  else
    resize_planes(x.data_ptr<at::BFloat16>(), out.data_ptr<at::BFloat16>(), planes, H, W, height, width, rows, cols);
  return out;
}
}  // namespace

at::Tensor resize_bilinear(const at::Tensor& x, int64_t height, int64_t width, bool align_corners) {
  return resize(x, height, width, align_corners, false);
}

at::Tensor resize_bilinear_float(const at::Tensor& x, int64_t height, int64_t width, bool align_corners) {
  return resize(x, height, width, align_corners, true);
}

at::Tensor resize_bilinear_argmax(const at::Tensor& logits, int64_t height, int64_t width, bool align_corners) {
  RECORD_FUNCTION("t4t::resize_bilinear_argmax", std::vector<c10::IValue>({logits}));
  check(logits.dim() == 3 || (logits.dim() == 4 && logits.size(0) == 1),
        "arg-max of resized logits needs [C, H, W] or [1, C, H, W], got " + std::to_string(logits.dim()) +
            " dimensions" + (logits.dim() == 4 ? " with a batch of " + std::to_string(logits.size(0)) : ""));
  check(height > 0 && width > 0, "bilinear resizing to " + std::to_string(height) + "x" + std::to_string(width));
  const at::Tensor x = logits.dim() == 3 ? logits.unsqueeze(0) : logits;
  const int64_t C = x.size(1), H = x.size(2), W = x.size(3);
  check(C >= 1 && C <= 256, "arg-max into 8-bit class ids needs 1 to 256 classes, got " + std::to_string(C));
  const auto reference = [&] {
    return resize_bilinear(x, height, width, align_corners).argmax(1).squeeze(0).to(at::kByte).contiguous();
  };
  // The fused loop covers the upscaling branch of resize_bilinear (the logits' case); everything
  // else is resized, then reduced, as before.
  const bool fast = x.device().is_cpu() && x.scalar_type() == at::kFloat && x.is_contiguous() && H > 0 && W > 0 &&
                    H <= 2 * height && !(H == height && W == width);
  if (!fast) return reference();
  const std::vector<Tap> rows = taps(H, height, align_corners), cols = taps(W, width, align_corners);
  const float* in = x.data_ptr<float>();
  // Each source row interpolated across once, for every class (as resize_bilinear does per plane)
  std::vector<float> across_rows(static_cast<size_t>(C * H * width));
  const AcrossPlan plan = plan_for(cols);
  at::parallel_for(0, C, 1, [&](int64_t begin, int64_t end) {
    for (int64_t plane = begin; plane < end; ++plane)
      across(in + plane * H * W, H, W, cols, plan, across_rows.data() + plane * H * width);
  });
  at::Tensor ids = at::empty({height, width}, x.options().dtype(at::kByte));
  uint8_t* out = ids.data_ptr<uint8_t>();
  // Per output row: the same blend of two rows as resize_bilinear (bit for bit), class after class,
  // keeping the running maximum instead of writing C full-size planes and reducing them again.
  at::parallel_for(0, height, std::max<int64_t>(1, 4096 / std::max<int64_t>(width, 1)), [&](int64_t begin, int64_t end) {
    // the plain loop's running maxima (the vectorised one keeps them in registers)
    const size_t plain = plan.start.empty() ? static_cast<size_t>(width) : 0;
    std::vector<float> best(plain);
    std::vector<int32_t> arg(plain);
    for (int64_t y = begin; y < end; ++y) {
      const Tap& ty = rows[static_cast<size_t>(y)];
      const float w0 = ty.w0, w1 = ty.w1;
      if (!plan.start.empty()) {
        blend_argmax_row_avx512(across_rows.data() + ty.i0 * width, across_rows.data() + ty.i1 * width, H * width, C,
                                w0, w1, out + y * width, width);
        continue;
      }
      for (int64_t k = 0; k < C; ++k) {
        const float* r0 = across_rows.data() + (k * H + ty.i0) * width;
        const float* r1 = across_rows.data() + (k * H + ty.i1) * width;
        float* b = best.data();
        int32_t* a = arg.data();
        if (k == 0) {
          for (int64_t c = 0; c < width; ++c) {
            b[c] = w0 * r0[c] + w1 * r1[c];
            a[c] = 0;
          }
          continue;
        }
        const auto kk = static_cast<int32_t>(k);
        for (int64_t c = 0; c < width; ++c) {
          const float v = w0 * r0[c] + w1 * r1[c];
          // torch's arg-max: the first maximum wins, and a NaN counts as the maximum
          const bool take = v > b[c] || (v != v && b[c] == b[c]);
          b[c] = take ? v : b[c];
          a[c] = take ? kk : a[c];
        }
      }
      uint8_t* dst = out + y * width;
      for (int64_t c = 0; c < width; ++c) dst[c] = static_cast<uint8_t>(arg[static_cast<size_t>(c)]);
    }
  });
  return ids;
}

namespace detail {
bool set_vectorised_resize(bool allowed) { return g_vectorised.exchange(allowed); }
}  // namespace detail

}  // namespace t4t::kernels
