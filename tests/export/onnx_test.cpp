// ONNX export checked by a real client: ONNX Runtime (onnxruntime-node, tests/onnx/ort.mjs) runs the
// exported graphs, and its logits match t4t's own forward within 1e-4 on both reference fixtures
// (and the PyTorch reference's stored outputs), on the shipped demo model with a real image through
// `t4t export`, and for dynamic graphs at other sizes and batches.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/export/onnx.h"
#include "t4t/runtime/inference.h"
#include "test_util.h"

using namespace t4t;

namespace {

const fs::path kSourceDir = T4T_SOURCE_DIR;
const fs::path kOrtScript = kSourceDir / "tests" / "onnx" / "ort.mjs";

// Why ONNX Runtime cannot run here, or "" when it can.
std::string ort_missing() {
  if (!onnx_export_available()) return "built without libonnx-dev";
  if (run_command("node --version") != 0) return "no node (apt-get install nodejs)";
  if (!fs::exists(kSourceDir / "tests" / "onnx" / "node_modules" / "onnxruntime-node"))
    return "onnxruntime-node is not installed (cd tests/onnx && npm ci --ignore-scripts)";
  return "";
}

#define SKIP_WITHOUT_ORT()                                         \
  do {                                                             \
    const std::string why = ort_missing();                         \
    if (!why.empty()) GTEST_SKIP() << "ONNX Runtime check: " << why; \
  } while (0)

std::string dims_text(c10::IntArrayRef d) {
  std::string s;
  for (size_t i = 0; i < d.size(); ++i) s += (i ? "x" : "") + std::to_string(d[i]);
  return s;
}

// ONNX Runtime's outputs for `input`, by output name.
std::map<std::string, torch::Tensor> run_ort(const fs::path& model, const torch::Tensor& input, const fs::path& dir) {
  const torch::Tensor x = input.contiguous();
  write_file_atomically(dir / "input.bin", std::string(static_cast<const char*>(x.data_ptr()), x.numel() * sizeof(float)));
  std::string out;
  const int rc = run_command("node " + kOrtScript.string() + " run " + model.string() + " " + (dir / "input.bin").string() +
                                 " " + dims_text(x.sizes()) + " " + (dir / "ort").string(),
                             &out);
  EXPECT_EQ(rc, 0) << out;
  std::map<std::string, torch::Tensor> results;
  if (rc != 0) return results;
  const auto shapes = nlohmann::json::parse(read_file(dir / "ort" / "outputs.json"));
  for (const auto& [name, dims] : shapes.items()) {
    const std::string bytes = read_file(dir / "ort" / (name + ".bin"));
    torch::Tensor t = torch::empty(dims.get<std::vector<int64_t>>(), torch::kFloat32);
    EXPECT_EQ(static_cast<size_t>(t.numel()) * sizeof(float), bytes.size()) << name;
    std::memcpy(t.data_ptr(), bytes.data(), std::min(bytes.size(), static_cast<size_t>(t.numel()) * sizeof(float)));
    results[name] = t;
  }
  return results;
}

// Exports `model` and checks ONNX Runtime's logits against t4t's forward on `input`.
void expect_ort_matches(Trans4Trans& model, const OnnxExportOptions& options, const torch::Tensor& input,
                        const std::vector<torch::Tensor>& reference = {}) {
  TempDir dir;
  const fs::path file = dir.path() / "model.onnx";
  const OnnxExportSummary summary = write_onnx(model, options, file.string());
  ASSERT_TRUE(fs::exists(file));
  EXPECT_EQ(static_cast<int64_t>(fs::file_size(file)), summary.bytes);
  EXPECT_EQ(summary.outputs, onnx_output_names(model->config));
  torch::InferenceMode guard;
  const ModelOutput ours = model->forward(input);
  const auto theirs = run_ort(file, input, dir.path());
  ASSERT_EQ(theirs.size(), ours.logits.size());
  for (size_t k = 0; k < ours.logits.size(); ++k) {
    const std::string& name = summary.outputs[k];
    ASSERT_TRUE(theirs.count(name)) << name;
    const torch::Tensor& t = theirs.at(name);
    ASSERT_EQ(t.sizes(), ours.logits[k].sizes()) << name;
    const double diff = (t - ours.logits[k]).abs().max().item<double>();
    std::cerr << model->config.describe() << " " << dims_text(input.sizes()) << (options.dynamic ? " dynamic" : "") << " "
              << name << ": max |ONNX Runtime - t4t| = " << diff << "\n";
    EXPECT_LE(diff, 1e-4) << name << " vs t4t";
    if (k < reference.size()) EXPECT_LE((t - reference[k]).abs().max().item<double>(), 1e-4) << name << " vs PyTorch";
    // logits that carry signal, and the arg-max (the class map) the same
    EXPECT_GT(t.abs().max().item<double>(), 1e-2) << name;
    EXPECT_EQ(t.argmax(1).ne(ours.logits[k].argmax(1)).sum().item<int64_t>(), 0) << name;
  }
}

Trans4Trans fixture_model(const std::string& encoder, std::vector<int> classes, const std::string& checkpoint) {
  ModelConfig config;
  config.encoder = encoder;
  config.classes = std::move(classes);
  return build_model(config, (reference_dir() / checkpoint).string(), torch::kCPU);
}

}  // namespace

TEST(OnnxExport, OutputNamesFollowTheHeads) {
  ModelConfig c;
  c.classes = {12, 13};
  EXPECT_EQ(onnx_output_names(c), (std::vector<std::string>{"transparency", "general"}));
  c.classes = {19};
  EXPECT_EQ(onnx_output_names(c), (std::vector<std::string>{"logits"}));
  c.classes = {2, 3, 4};
  EXPECT_EQ(onnx_output_names(c), (std::vector<std::string>{"logits_1", "logits_2", "logits_3"}));
}

TEST(OnnxExport, RejectsSizesTheModelDoesNotTake) {
  if (!onnx_export_available()) GTEST_SKIP() << "built without libonnx-dev";
  Trans4Trans model = fixture_model("pvtv2_b1", {19}, "pvtv2_b1_single_e64_c19.pth");
  OnnxExportOptions o;
  o.height = 100;
  o.width = 128;
  try {
    export_onnx(model, o);
    FAIL() << "100x128 was exported";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("100x128"), std::string::npos) << e.what();
  }
}

TEST(OnnxExport, PvtTinyDualHeadFixtureMatchesOnnxRuntime) {
  SKIP_WITHOUT_ORT();
  Trans4Trans model = fixture_model("pvt_tiny", {12, 13}, "pvt_tiny_dual_e64_c12_c13.pth");
  const StateDict io = load_state_dict((reference_dir() / "pvt_tiny_dual_io_224x224.pth").string());
  OnnxExportOptions o;
  o.height = o.width = 224;
  expect_ort_matches(model, o, *io.find("input"), {*io.find("out1"), *io.find("out2")});
}

TEST(OnnxExport, PvtV2B1FixtureMatchesOnnxRuntime) {
  SKIP_WITHOUT_ORT();
  Trans4Trans model = fixture_model("pvtv2_b1", {19}, "pvtv2_b1_single_e64_c19.pth");
  const StateDict io = load_state_dict((reference_dir() / "pvtv2_b1_single_io_256x256.pth").string());
  OnnxExportOptions o;
  o.height = o.width = 256;
  expect_ort_matches(model, o, *io.find("input"), {*io.find("out1")});
}

TEST(OnnxExport, DynamicGraphsTakeOtherSizesAndBatches) {
  SKIP_WITHOUT_ORT();
  OnnxExportOptions o;
  o.dynamic = true;
  torch::manual_seed(3);
  // v1: the position embeddings are resized inside the graph (96x160: non-square stage grids)
  Trans4Trans tiny = fixture_model("pvt_tiny", {12, 13}, "pvt_tiny_dual_e64_c12_c13.pth");
  expect_ort_matches(tiny, o, torch::randn({2, 3, 96, 160}));
  // and at the stored grid's own size the resize is the identity
  expect_ort_matches(tiny, o, torch::randn({1, 3, 224, 224}));
  Trans4Trans b1 = fixture_model("pvtv2_b1", {19}, "pvtv2_b1_single_e64_c19.pth");
  expect_ort_matches(b1, o, torch::randn({2, 3, 128, 192}));
}

TEST(OnnxExport, DemoModelThroughTheCliMatchesOnnxRuntimeOnARealImage) {
  SKIP_WITHOUT_ORT();
  TempDir dir;
  const fs::path demo = kSourceDir / "models" / "demo" / "t4t_demo.pth";
  const fs::path file = dir.path() / "out" / "demo.onnx";
  std::string out;
  ASSERT_EQ(run_command((build_dir() / "t4t").string() + " export --checkpoint " + demo.string() + " --format onnx --out " +
                            file.string() + " --json",
                        &out),
            0)
      << out;
  // stdout: the summary as JSON (the size came from models/demo/size.txt)
  const auto j = nlohmann::json::parse(out.substr(out.find('{')));
  EXPECT_EQ(j["outputs"], (std::vector<std::string>{"transparency", "general"}));
  const std::vector<int> size = j["size"];
  ASSERT_EQ(size.size(), 2u);
  for (const auto& e : fs::directory_iterator(file.parent_path()))  // nothing left but the model
    EXPECT_EQ(e.path().filename(), "demo.onnx");

  ModelConfig config;
  config.encoder = j["model"];
  config.classes = {12, 13};
  Trans4Trans model = build_model(config, demo.string(), torch::kCPU);
  const cv::Mat image = cv::imread((kSourceDir / "assets" / "samples" / "glass_closeup_1.jpg").string());
  ASSERT_FALSE(image.empty());
  const torch::Tensor input = image_to_input(image, size[0], size[1]);
  torch::InferenceMode guard;
  const ModelOutput ours = model->forward(input);
  const auto theirs = run_ort(file, input, dir.path());
  ASSERT_EQ(theirs.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    const torch::Tensor& t = theirs.at(j["outputs"][k].get<std::string>());
    ASSERT_EQ(t.sizes(), ours.logits[k].sizes());
    const double diff = (t - ours.logits[k]).abs().max().item<double>();
    std::cerr << "demo model " << dims_text(input.sizes()) << " head " << k << ": max |ONNX Runtime - t4t| = " << diff << "\n";
    EXPECT_LE(diff, 1e-4) << "head " << k;
  }
}

TEST(OnnxExport, CliRejectsBadArguments) {
  const std::string bin = (build_dir() / "t4t").string();
  const std::string demo = (kSourceDir / "models" / "demo" / "t4t_demo.pth").string();
  TempDir dir;
  std::string out;
  EXPECT_NE(run_command(bin + " export --checkpoint " + demo + " --format tflite --out " + (dir.path() / "m").string(), &out), 0);
  EXPECT_NE(out.find("tflite"), std::string::npos) << out;
  EXPECT_NE(run_command(bin + " export --checkpoint " + demo + " --size 100x100 --out " + (dir.path() / "m.onnx").string(), &out), 0);
  EXPECT_NE(out.find("100x100"), std::string::npos) << out;
  EXPECT_NE(run_command(bin + " export --checkpoint " + (dir.path() / "missing.pth").string() + " --out " +
                            (dir.path() / "m.onnx").string(),
                        &out),
            0);
  EXPECT_NE(out.find("missing.pth"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir.path() / "m.onnx"));
}
