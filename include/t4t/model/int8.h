#pragma once
// The int8 mode: the model's matrix products (every nn::Linear of the encoder and decoders, the
// spatial-reduction convolutions and the patch embeddings of stages 2-4, which are products over
// patches) run on int8 weights, quantised per output channel, and int8 inputs, quantised per tensor
// with a scale calibrated on real images (t4t calibrate-int8); the attention's products run in int8
// too, with scales taken at run time (kernels::attention_int8). Everything else (softmax, LayerNorm,
// the depthwise convolutions, the first patch embedding, resizing) stays in the model's floating type
// (t4t/runtime/inference.h's to_precision makes it bfloat16 where the CPU has AVX512-BF16).
//
// The quantised weights are kept beside the model, not in it: the model's parameters and state dict
// are unchanged, and a model leaves the int8 mode when its products are unregistered (or it dies).
#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "t4t/kernels/linear.h"
#include "t4t/model/trans4trans.h"

namespace t4t {

// One product in the int8 mode.
struct Int8Product {
  kernels::Int8Weight weight;  // in the order the layer multiplies it (patch convolutions: channels-last patches)
  float input_scale = 1.0f;    // x ~= q * input_scale
};

// The int8 product registered for this parameter (a Linear's or a patch convolution's weight), or null.
std::shared_ptr<const Int8Product> int8_product_for(const torch::Tensor& weight);

// The names of the parameters whose products the int8 mode quantises ("encoder.block1.0.attn.q.weight", ...).
std::vector<std::string> int8_product_names(const Trans4Trans& model);

// Registers every product of `model` for the int8 mode with the calibrated input scales (name ->
// max |input| / 127, as calibrate_int8 gives). Throws t4t::Error naming the first product without a
// scale, or a scale that is not a positive finite number, or a name that is no product of the model.
// The patch embeddings of stages 2-4 may have no scale (tables calibrated before they were products):
// they then stay in the model's floating type, and their names are returned.
std::vector<std::string> quantize_int8(Trans4Trans& model, const std::map<std::string, float>& input_scales);
// Drops the model's products from the int8 mode (it runs float32 again).
void unquantize_int8(Trans4Trans& model);

// Calibration: runs `images` ([1, 3, H, W] float32, normalised like every input) through the model in
// float32 and returns, per product, the input scale: the largest |input| it saw over all images, / 127;
// with `percentile` < 100, the largest over the images of each image's `percentile`-th percentile of
// |input| (the rarer larger values saturate, the common ones get finer steps). `progress(i)` is called
// after image i. Throws t4t::Error for no images or a percentile outside (0, 100].
std::map<std::string, float> calibrate_int8(Trans4Trans& model, const std::vector<torch::Tensor>& images,
                                            const std::function<void(size_t)>& progress = {},
                                            double percentile = 100.0);

// For the layers: records `x`'s largest |value| for `weight`'s product while a calibration runs.
void observe_product_input(const torch::Tensor& weight, const torch::Tensor& x);

}  // namespace t4t
