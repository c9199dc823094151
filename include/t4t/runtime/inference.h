#pragma once
// Running a model: build it from the zoo and a checkpoint, turn images into input tensors and
// logits into class maps.
#include <torch/torch.h>

#include <opencv2/core.hpp>
#include <map>
#include <string>

#include "t4t/checkpoint/checkpoint.h"
#include "t4t/model/trans4trans.h"

namespace t4t {

// Builds the model; loads `checkpoint` when given (strict: every key must match; the report is
// filled either way), else leaves random reference initialisation (seeded, deterministic).
// The model is moved to `device` and put in eval mode.
Trans4Trans build_model(const ModelConfig& config, const std::string& checkpoint, const torch::Device& device,
                        bool strict = true, LoadReport* report = nullptr);
// The same from weights already read (`source` names them in messages), for callers that read the
// checkpoint's state dict for something else first and need not read it twice.
Trans4Trans build_model(const ModelConfig& config, const StateDict& weights, const std::string& source,
                        const torch::Device& device, bool strict = true, LoadReport* report = nullptr);

// Loads an ImageNet-pretrained PVT checkpoint into the encoder. Those name the encoder's parameters
// without the "encoder." prefix and carry cls_token, norm.* and head.* (the classifier), which the
// segmentation model does not use: what matches is loaded, the rest is reported.
LoadReport load_pretrained_encoder(Trans4Trans& model, const std::string& checkpoint);

// BGR 8-bit image -> [1, 3, H, W] float32, resized bilinearly, RGB, ImageNet-normalised.
torch::Tensor image_to_input(const cv::Mat& bgr, int64_t height, int64_t width);

// [1, C, h, w] logits -> CV_8UC1 class ids at `size` (logits upsampled bilinearly with
// align_corners, as the model's own output upsampling, then arg-max).
cv::Mat logits_to_ids(const torch::Tensor& logits, const cv::Size& size);

// Colour overlay of a class map on the image (alpha blend with the palette).
cv::Mat overlay_ids(const cv::Mat& bgr, const cv::Mat& ids, const std::vector<cv::Vec3b>& palette_rgb, double alpha = 0.5);

// Parses "float32" / "bfloat16" / "int8" (or "fp32"/"bf16"); throws t4t::Error otherwise. The int8
// mode is torch::kChar: int8 products (t4t/model/int8.h), the rest in bfloat16 where the CPU has
// AVX512-BF16 (else float32).
torch::ScalarType parse_dtype(const std::string& name);
// The name parse_dtype reads for a precision: "float32", "bfloat16", "int8" (c10's name for any other).
std::string dtype_name(torch::ScalarType type);
// The type of a mode's activations (the model's tensors, its input). The int8 mode's: bfloat16 where
// the CPU computes it natively (cpu_has_bfloat16; T4T_NO_BF16=1 makes it float32), else float32.
torch::ScalarType activation_dtype(torch::ScalarType mode);
// Puts a model built in float32 into `mode`: bfloat16 converts it; int8 quantises its products with
// the input scales calibrated into `checkpoint` (t4t calibrate-int8), and throws t4t::Error naming
// the file when it holds none.
void to_precision(Trans4Trans& model, torch::ScalarType mode, const std::string& checkpoint);

// The calibrated int8 input scales a checkpoint holds (its top-level "int8_input_scales" entry: one
// float32 scalar per product, by the product weight's name); empty when it holds none.
std::map<std::string, float> read_int8_scales(const std::string& checkpoint);
// Writes `checkpoint` to `out` with `scales` as its "int8_input_scales" entry (the state dict and
// everything else it held unchanged; a bare state dict becomes {"state_dict": ..., "int8_input_scales": ...},
// which torch.load reads as any checkpoint). Atomic.
void write_int8_scales(const std::string& checkpoint, const std::string& out, const std::map<std::string, float>& scales);

// Whether this CPU multiplies int8 natively (AVX512-VNNI or AVX-VNNI; T4T_NO_VNNI=1: no).
bool cpu_has_int8();

// Whether this CPU computes bfloat16 products natively (AVX512-BF16). T4T_NO_BF16=1 in the
// environment makes it answer no, as on a CPU without them (the fallback's tests).
bool cpu_has_bfloat16();

// The precision a model runs in for --dtype `name` on `device`: parse_dtype's, except that bfloat16
// on a CPU without AVX512-BF16 (where oneDNN would emulate the products, slower than float32), and
// int8 on one without VNNI, run float32, said once on stderr.
torch::ScalarType inference_dtype(const std::string& name, const torch::Device& device);

// The CPUs this process may run on: its affinity mask (taskset, cgroup cpusets), else the hardware count.
int available_cpus();

// One intra-op thread per available CPU, unless OMP_NUM_THREADS says otherwise. Debian's libtorch
// can default to a single thread (it does on a 2-core VM), which halves the speed of every command.
void use_available_cpus();

// Keeps freed memory in the process for reuse instead of handing it back to the kernel after every
// free. glibc serves large blocks with fresh mmap'd pages and trims the heap top eagerly, so each
// training step, which allocates and frees hundreds of MB of activations, makes the kernel fault in
// and zero them again: a third of the CPU time went to the system, and a 256x256 step took twice as
// long. Raises the mmap threshold to glibc's maximum (32 MiB) and the trim threshold to 1 GiB.
// Leaves glibc as it is when the user set MALLOC_MMAP_THRESHOLD_, MALLOC_TRIM_THRESHOLD_,
// MALLOC_TOP_PAD_ or GLIBC_TUNABLES; returns whether it changed anything (false off glibc).
bool keep_freed_memory();

// Parses "cpu", "cuda", "cuda:1"; throws t4t::Error when unknown or not available in this build.
torch::Device parse_device(const std::string& name);

}  // namespace t4t
