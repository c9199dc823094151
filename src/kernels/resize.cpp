#include "t4t/kernels/resize.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <ATen/record_function.h>
#include <c10/core/GradMode.h>

#include <algorithm>
#include <vector>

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

}  // namespace

at::Tensor resize_bilinear(const at::Tensor& x, int64_t height, int64_t width, bool align_corners) {
  RECORD_FUNCTION("t4t::resize_bilinear", std::vector<c10::IValue>());
  check(x.dim() == 4, "bilinear resizing needs [N, C, H, W], got " + std::to_string(x.dim()) + " dimensions");
  check(height > 0 && width > 0, "bilinear resizing to " + std::to_string(height) + "x" + std::to_string(width));
  if (x.size(2) == height && x.size(3) == width) return x;
  const bool fast = x.device().is_cpu() && x.scalar_type() == at::kFloat && x.is_contiguous() && x.numel() > 0 &&
                    !(c10::GradMode::is_enabled() && x.requires_grad());
  if (!fast) return at::upsample_bilinear2d(x, {height, width}, align_corners);
  const int64_t planes = x.size(0) * x.size(1), H = x.size(2), W = x.size(3);
  const std::vector<Tap> rows = taps(H, height, align_corners), cols = taps(W, width, align_corners);
  at::Tensor out = at::empty({x.size(0), x.size(1), height, width}, x.options());
  const float* in = x.data_ptr<float>();
  float* o = out.data_ptr<float>();
  if (H <= 2 * height) {
    // Upscaling (the logits): each source row is interpolated across once into a plane buffer,
    // then every output row is a blend of two such rows, a loop the compiler vectorises.
    at::parallel_for(0, planes, 1, [&](int64_t begin, int64_t end) {
      std::vector<float> across(static_cast<size_t>(H * width));
      for (int64_t plane = begin; plane < end; ++plane) {
        for (int64_t y = 0; y < H; ++y) {
          const float* src = in + (plane * H + y) * W;
          float* dst = across.data() + y * width;
          for (int64_t c = 0; c < width; ++c) {
            const Tap& tx = cols[static_cast<size_t>(c)];
            dst[c] = tx.w0 * src[tx.i0] + tx.w1 * src[tx.i1];
          }
        }
        for (int64_t y = 0; y < height; ++y) {
          const Tap& ty = rows[static_cast<size_t>(y)];
          const float* r0 = across.data() + ty.i0 * width;
          const float* r1 = across.data() + ty.i1 * width;
          float* dst = o + (plane * height + y) * width;
          const float w0 = ty.w0, w1 = ty.w1;
          for (int64_t c = 0; c < width; ++c) dst[c] = w0 * r0[c] + w1 * r1[c];
        }
      }
    });
    return out;
  }
  // Downscaling: one task = one output row of one plane, from its two source rows
  at::parallel_for(0, planes * height, std::max<int64_t>(1, 16384 / std::max<int64_t>(width, 1)),
                   [&](int64_t begin, int64_t end) {
                     for (int64_t r = begin; r < end; ++r) {
                       const int64_t plane = r / height, y = r % height;
                       const Tap& ty = rows[static_cast<size_t>(y)];
                       const float* r0 = in + (plane * H + ty.i0) * W;
                       const float* r1 = in + (plane * H + ty.i1) * W;
                       float* dst = o + r * width;
                       for (int64_t c = 0; c < width; ++c) {
                         const Tap& tx = cols[static_cast<size_t>(c)];
                         dst[c] = ty.w0 * (tx.w0 * r0[tx.i0] + tx.w1 * r0[tx.i1]) +
                                  ty.w1 * (tx.w0 * r1[tx.i0] + tx.w1 * r1[tx.i1]);
                       }
                     }
                   });
  return out;
}

}  // namespace t4t::kernels
