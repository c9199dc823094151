#pragma once
// ONNX export: a Trans4Trans model as an ONNX graph (opset 17), built node by node from the
// modules' own forward, with the weights as initializers, for deployment runtimes (ONNX Runtime,
// TensorRT, OpenVINO). One input "image" [batch, 3, H, W] (RGB, ImageNet-normalised, as
// image_to_input makes it); one output per head with the logits at the input size, the tensor
// t4t's segmenter takes the arg-max of. docs/export.md tells what each choice is for.
#include <cstdint>
#include <string>
#include <vector>

#include "t4t/model/trans4trans.h"

namespace t4t {

struct OnnxExportOptions {
  int64_t height = 512, width = 512;  // the input size of a static graph (multiples of 32)
  // Symbolic batch, height and width ("batch", "height", "width"): any batch, any multiple of 32 of at
  // least 64 per side. PVT v1's position embeddings are then resized inside the graph.
  bool dynamic = false;
};

struct OnnxExportSummary {
  std::vector<std::string> outputs;  // graph output names, one per head
  int64_t nodes = 0, initializers = 0;
  int64_t bytes = 0;                 // size of the serialised model
};

// The graph's output names: "transparency" and "general" for a dual-head model (the assistance
// system's order), "logits" for one head, "logits_1".. otherwise.
std::vector<std::string> onnx_output_names(const ModelConfig& config);

// Whether this build has the ONNX schema and checker (Debian's libonnx-dev).
bool onnx_export_available();

// The model as a serialised ONNX ModelProto, checked by onnx::checker (and shape inference).
// Throws t4t::Error for an unsupported size or module configuration, when the checker rejects the
// graph, or when the build has no libonnx-dev.
std::string export_onnx(Trans4Trans& model, const OnnxExportOptions& options, OnnxExportSummary* summary = nullptr);

// export_onnx written to `path` atomically (temporary file beside it, then renamed).
OnnxExportSummary write_onnx(Trans4Trans& model, const OnnxExportOptions& options, const std::string& path);

}  // namespace t4t
