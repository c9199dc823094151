#pragma once
// Bilinear resizing of feature maps and logits, as F::interpolate(mode = bilinear) computes it.
//
// ATen's NCHW bilinear kernel recomputes the source indices and weights for every output element;
// here they are computed once per output row and column, and an upscaling interpolates each source
// row across once, then blends pairs of those rows, plane by plane in parallel; both passes in
// AVX-512 where the CPU has it (the same roundings as the plain loops: equal bit for bit).
// The result equals ATen's up to float rounding. bfloat16 maps (the bfloat16 mode) are read and written
// as bfloat16 with float sums. Other dtypes, devices, non-contiguous inputs and tensors that need
// gradients take ATen's path.
#include <ATen/core/Tensor.h>

namespace t4t::kernels {

// x: [N, C, H, W] -> [N, C, height, width]; returns x itself when the size is already right.
at::Tensor resize_bilinear(const at::Tensor& x, int64_t height, int64_t width, bool align_corners);
// The same with a float32 result whatever x's floating type (bfloat16 logits come out in float32,
// as their users read them: no bfloat16 rounding of the full-size planes, no conversion after).
at::Tensor resize_bilinear_float(const at::Tensor& x, int64_t height, int64_t width, bool align_corners);

// logits [C, H, W] or [1, C, H, W] -> uint8 class ids [height, width]: resize_bilinear, then arg-max
// over the classes (torch's rule: the first maximum, NaN counts as the maximum), fused so that the C
// full-size planes are never written (the step after every model forward in `t4t assist`/`segment`).
// Equal to the two steps bit for bit; 1 to 256 classes.
at::Tensor resize_bilinear_argmax(const at::Tensor& logits, int64_t height, int64_t width, bool align_corners);

namespace detail {
// Tests: whether an upscaling may take its AVX-512 passes (where the CPU has AVX-512; equal to the
// plain loops bit for bit); returns the previous setting.
bool set_vectorised_resize(bool allowed);
}  // namespace detail

}  // namespace t4t::kernels
