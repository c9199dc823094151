#include "t4t/runtime/inference.h"

#include <opencv2/imgproc.hpp>
#include <sched.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <cstdlib>
#include <mutex>
#include <thread>

#include <spdlog/spdlog.h>

#include "t4t/core/error.h"
#include "t4t/kernels/attention.h"
#include "t4t/kernels/linear.h"
#include "t4t/model/int8.h"
#include "t4t/kernels/resize.h"

namespace t4t {

Trans4Trans build_model(const ModelConfig& config, const std::string& checkpoint, const torch::Device& device,
                        bool strict, LoadReport* report) {
  if (!checkpoint.empty()) return build_model(config, load_state_dict(checkpoint), checkpoint, device, strict, report);
  Trans4Trans model(config);
  initialize_weights(model, /*seed=*/0);
  model->to(device);
  model->eval();
  return model;
}

Trans4Trans build_model(const ModelConfig& config, const StateDict& weights, const std::string& source,
                        const torch::Device& device, bool strict, LoadReport* report) {
  Trans4Trans model(config);
  initialize_weights(model, /*seed=*/0);  // what a non-strict load leaves out
  LoadReport r = load_into(*model, weights, strict, source);
  if (report) *report = r;
  model->to(device);
  model->eval();
  return model;
}

LoadReport load_pretrained_encoder(Trans4Trans& model, const std::string& checkpoint) {
  const StateDict file = load_state_dict(checkpoint);
  StateDict prefixed;
  for (const auto& [k, t] : file.entries)
    prefixed.insert(k.rfind("encoder.", 0) == 0 ? k : "encoder." + k, t);
  LoadReport report = load_into(*model->encoder, [&] {
    StateDict enc;
    for (const auto& [k, t] : prefixed.entries) enc.insert(k.substr(8), t);
    return enc;
  }(), /*strict=*/false, checkpoint);
  // only encoder keys can be missing here; the decoders are trained from scratch
  for (auto& k : report.missing) k = "encoder." + k;
  if (report.loaded == 0)
    throw Error("'" + checkpoint + "' matches none of the " + model->config.encoder +
                " encoder's parameters: is it a PVT checkpoint of this size?");
  return report;
}

torch::Tensor image_to_input(const cv::Mat& bgr, int64_t height, int64_t width) {
  check(!bgr.empty() && bgr.type() == CV_8UC3, "expected an 8-bit colour image");
  cv::Mat resized, rgb;
  if (bgr.rows != height || bgr.cols != width)
    cv::resize(bgr, resized, cv::Size(static_cast<int>(width), static_cast<int>(height)), 0, 0, cv::INTER_LINEAR);
  else
    resized = bgr;
  cv::cvtColor(resized, rgb, cv::COLOR_BGR2RGB);
  torch::Tensor t = torch::from_blob(rgb.data, {height, width, 3}, torch::kUInt8)
                        .permute({2, 0, 1})
                        .to(torch::kFloat32)
                        .div_(255.0);
  const auto mean = torch::tensor({kImageMean[0], kImageMean[1], kImageMean[2]}).view({3, 1, 1});
  const auto std = torch::tensor({kImageStd[0], kImageStd[1], kImageStd[2]}).view({3, 1, 1});
  return ((t - mean) / std).unsqueeze(0).contiguous();
}

cv::Mat logits_to_ids(const torch::Tensor& logits, const cv::Size& size) {
  const torch::Tensor l = logits.detach().to(torch::kCPU, torch::kFloat32).contiguous();  // [C, h, w] or [1, C, h, w]
  const torch::Tensor ids = kernels::resize_bilinear_argmax(l, size.height, size.width, /*align_corners=*/true);
  cv::Mat out(size, CV_8UC1);
  std::memcpy(out.data, ids.data_ptr<uint8_t>(), static_cast<size_t>(size.area()));
  return out;
}

cv::Mat overlay_ids(const cv::Mat& bgr, const cv::Mat& ids, const std::vector<cv::Vec3b>& palette_rgb, double alpha) {
  cv::Mat colour(ids.size(), CV_8UC3);
  for (int y = 0; y < ids.rows; ++y)
    for (int x = 0; x < ids.cols; ++x) {
      const int id = ids.at<uint8_t>(y, x);
      const cv::Vec3b rgb = id < static_cast<int>(palette_rgb.size()) ? palette_rgb[id] : cv::Vec3b(255, 255, 255);
      colour.at<cv::Vec3b>(y, x) = cv::Vec3b(rgb[2], rgb[1], rgb[0]);
    }
  cv::Mat base = bgr;
  if (base.size() != ids.size()) cv::resize(bgr, base, ids.size());
  cv::Mat out;
  cv::addWeighted(base, 1.0 - alpha, colour, alpha, 0.0, out);
  return out;
}

torch::ScalarType parse_dtype(const std::string& name) {
  if (name == "float32" || name == "fp32" || name == "float") return torch::kFloat32;
  if (name == "bfloat16" || name == "bf16") return torch::kBFloat16;
  if (name == "int8") return torch::kChar;
  throw Error("--dtype: '" + name + "' is not supported; expected float32, bfloat16 or int8");
}

torch::ScalarType activation_dtype(torch::ScalarType mode) {
  if (mode != torch::kChar) return mode;
  return cpu_has_bfloat16() ? torch::kBFloat16 : torch::kFloat32;  // bfloat16: half the memory traffic
}

bool cpu_has_int8() { return kernels::cpu_has_int8_products(); }

namespace {
constexpr const char* kInt8ScalesKey = "int8_input_scales";
}

std::map<std::string, float> read_int8_scales(const std::string& checkpoint) {
  const pickle::ValuePtr root = read_torch_file(checkpoint);
  std::map<std::string, float> scales;
  const pickle::ValuePtr entry = root && root->kind == pickle::Kind::Dict ? root->get(kInt8ScalesKey) : nullptr;
  if (!entry) return scales;
  if (entry->kind != pickle::Kind::Dict)
    throw Error("'" + checkpoint + "': its " + kInt8ScalesKey + " entry is a " + entry->kind_name() + "; expected a dict of scalars");
  for (const auto& [k, v] : entry->dict) {
    if (k->kind != pickle::Kind::String || v->kind != pickle::Kind::Tensor || v->tensor.numel() != 1 ||
        !at::isFloatingType(v->tensor.scalar_type()))
      throw Error("'" + checkpoint + "': " + kInt8ScalesKey + " must map names to one floating scalar each; '" +
                  (k->kind == pickle::Kind::String ? k->s : k->kind_name()) + "' is not one");
    scales[k->s] = v->tensor.to(at::kFloat).item<float>();
  }
  return scales;
}

void write_int8_scales(const std::string& checkpoint, const std::string& out, const std::map<std::string, float>& scales) {
  pickle::ValuePtr root = read_torch_file(checkpoint);
  StateDict table;
  for (const auto& [name, scale] : scales) table.insert(name, at::full({}, scale, at::kFloat));
  if (state_dict_location(root, checkpoint).empty()) {  // a bare state dict: wrap it
    auto wrapped = pickle::Value::dictionary(false);
    wrapped->set("state_dict", root);
    root = wrapped;
  }
  root->set(kInt8ScalesKey, state_dict_value(table));
  write_torch_file(out, *root);
}

void to_precision(Trans4Trans& model, torch::ScalarType mode, const std::string& checkpoint) {
  if (mode == torch::kChar) {  // quantised from the float32 weights, before any conversion
    if (checkpoint.empty()) throw Error("--dtype int8 needs a checkpoint calibrated with t4t calibrate-int8");
    const std::map<std::string, float> scales = read_int8_scales(checkpoint);
    if (scales.empty())
      throw Error("'" + checkpoint + "' holds no int8 input scales: calibrate it first (t4t calibrate-int8 --checkpoint " +
                  checkpoint + " --dataset ... --data-root ... --split val --out CALIBRATED.pth)");
    std::vector<std::string> left;
    try {
      left = quantize_int8(model, scales);
    } catch (const Error& e) {
      throw Error("'" + checkpoint + "': " + e.what());
    }
    if (!left.empty())
      spdlog::warn("--dtype int8: '{}' has no input scales for {} patch embedding(s) ({}...; calibrated by an older t4t): "
                   "they run in {}; t4t calibrate-int8 again to run them in int8",
                   checkpoint, left.size(), left.front(), dtype_name(activation_dtype(mode)));
  }
  if (activation_dtype(mode) != torch::kFloat32) model->to(activation_dtype(mode));
}

std::string dtype_name(torch::ScalarType type) {
  if (type == torch::kFloat32) return "float32";
  if (type == torch::kBFloat16) return "bfloat16";
  if (type == torch::kChar) return "int8";
  return c10::toString(type);
}

bool cpu_has_bfloat16() {
  const char* off = std::getenv("T4T_NO_BF16");
  if (off != nullptr && *off != '\0' && std::string(off) != "0") return false;
  return kernels::attention_kernel_available(kernels::AttentionKernel::Avx512Bf16);
}

torch::ScalarType inference_dtype(const std::string& name, const torch::Device& device) {
  const torch::ScalarType type = parse_dtype(name);
  if (type == torch::kChar) {
    if (device.is_cpu() && cpu_has_int8()) return type;
    static std::once_flag said_int8;
    std::call_once(said_int8, [&device] {
      spdlog::warn(device.is_cpu() ? "--dtype int8: this CPU has no VNNI instructions, so int8 products would be slower "
                                     "than float32; running float32"
                                   : "--dtype int8 runs on the CPU only; running float32");
    });
    return torch::kFloat32;
  }
  if (type != torch::kBFloat16 || !device.is_cpu() || cpu_has_bfloat16()) return type;
  static std::once_flag said;
  std::call_once(said, [] {
    spdlog::warn("--dtype bfloat16: this CPU has no AVX512-BF16 instructions, so bfloat16 products would be emulated "
                 "and slower than float32; running float32");
  });
  return torch::kFloat32;
}

torch::Device parse_device(const std::string& name) {
  try {
    torch::Device d(name);
    if (d.is_cuda() && !torch::cuda::is_available())
      throw Error("--device " + name + ": this build of libtorch has no CUDA, or no GPU is present; use cpu");
    return d;
  } catch (const c10::Error&) {
    throw Error("--device: '" + name + "' is not a device (expected cpu, cuda or cuda:N)");
  }
}

int available_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
  return std::max(1u, std::thread::hardware_concurrency());
}

namespace {
// A variable the user set (to anything but the empty string) is their choice: leave that setting alone.
bool set_by_user(const char* name) {
  const char* env = std::getenv(name);
  return env != nullptr && *env != '\0';
}
}  // namespace

void use_available_cpus() {
  if (set_by_user("OMP_NUM_THREADS")) return;
  torch::set_num_threads(available_cpus());
}

bool keep_freed_memory() {
#if defined(__GLIBC__)
  for (const char* name : {"MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "MALLOC_TOP_PAD_", "GLIBC_TUNABLES"})
    if (set_by_user(name)) return false;
  constexpr int kMiB = 1 << 20;
  // setting any of these also turns off glibc's own threshold adjustment, which keeps trimming
  return mallopt(M_MMAP_THRESHOLD, 32 * kMiB) == 1 && mallopt(M_TRIM_THRESHOLD, 1024 * kMiB) == 1 &&
         mallopt(M_TOP_PAD, 256 * kMiB) == 1;
#else
  return false;
#endif
}

}  // namespace t4t
