// ONNX export: the graph is written node by node in the order the modules' plain forward runs
// (src/model/layers.cpp, pvt.cpp, tpm.cpp), so each node maps to a line there. Exact rewrites that
// a deployment runtime would otherwise have to find itself are made here, each noted where it is:
// the attention scale folded into q, kv split into k and v, encoder features kept as tokens for the
// decoders, and the decoder's 1x1 prediction applied before its upsampling (as t4t's own inference).
#include "t4t/export/onnx.h"

#include <torch/torch.h>

#include <cmath>
#include <map>
#include <set>
#include <unordered_map>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"

#ifdef T4T_HAVE_ONNX
#include <onnx/checker.h>
#include <onnx/defs/schema.h>
#include <onnx/onnx_pb.h>
#include <onnx/shape_inference/implementation.h>
#endif

namespace t4t {

std::vector<std::string> onnx_output_names(const ModelConfig& config) {
  if (config.classes.size() == 2) return {"transparency", "general"};
  if (config.classes.size() == 1) return {"logits"};
  std::vector<std::string> names;
  for (size_t k = 0; k < config.classes.size(); ++k) names.push_back("logits_" + std::to_string(k + 1));
  return names;
}

#ifdef T4T_HAVE_ONNX

bool onnx_export_available() { return true; }

namespace {

constexpr int kOpset = 17;  // LayerNormalization needs 17; ONNX Runtime, TensorRT 8.6+ and OpenVINO read it

// A grid's spatial size: numbers in a static graph, an int64 [2] tensor (H, W) in a dynamic one.
struct Grid {
  int64_t h = 0, w = 0;
  std::string hw;  // dynamic: the value's name
};

// Tokens [B, H*W, C] with the grid they lay on.
struct Tokens {
  std::string value;
  Grid grid;
};

void set_attr(onnx::NodeProto& n, const std::string& name, int64_t v) {
  auto* a = n.add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto::INT);
  a->set_i(v);
}
void set_attr(onnx::NodeProto& n, const std::string& name, float v) {
  auto* a = n.add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto::FLOAT);
  a->set_f(v);
}
void set_attr(onnx::NodeProto& n, const std::string& name, const std::vector<int64_t>& v) {
  auto* a = n.add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto::INTS);
  for (int64_t x : v) a->add_ints(x);
}
void set_attr(onnx::NodeProto& n, const std::string& name, const std::string& v) {
  auto* a = n.add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto::STRING);
  a->set_s(v);
}

void set_tensor_type(onnx::ValueInfoProto& v, const std::string& name, const std::vector<std::string>& symbols,
                     const std::vector<int64_t>& dims) {
  v.set_name(name);
  auto* t = v.mutable_type()->mutable_tensor_type();
  t->set_elem_type(onnx::TensorProto::FLOAT);
  auto* shape = t->mutable_shape();
  for (size_t i = 0; i < dims.size(); ++i) {
    auto* d = shape->add_dim();
    if (!symbols[i].empty()) d->set_dim_param(symbols[i]);
    else d->set_dim_value(dims[i]);
  }
}

// Nodes, initializers and constants of one graph, with unique value names.
class GraphBuilder {
 public:
  explicit GraphBuilder(onnx::GraphProto& graph) : graph_(graph) {}

  // A node whose one output is named after `scope` and the op; returns it for its attributes.
  onnx::NodeProto& node(const std::string& op, const std::vector<std::string>& inputs, const std::string& scope) {
    onnx::NodeProto* n = graph_.add_node();
    n->set_op_type(op);
    const std::string name = scope + "/" + op + "_" + std::to_string(counter_++);
    n->set_name(name);
    for (const auto& i : inputs) n->add_input(i);
    n->add_output(name);
    return *n;
  }
  std::string op(const std::string& type, const std::vector<std::string>& inputs, const std::string& scope) {
    return node(type, inputs, scope).output(0);
  }

  // A float32 initializer named `name` (unique: a second tensor under one name is an exporter bug).
  std::string weight(const std::string& name, const torch::Tensor& t) {
    if (!names_.insert(name).second) throw Error("ONNX export: initializer '" + name + "' written twice");
    const torch::Tensor c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
    onnx::TensorProto* p = graph_.add_initializer();
    p->set_name(name);
    p->set_data_type(onnx::TensorProto::FLOAT);
    for (int64_t d : c.sizes()) p->add_dims(d);
    p->set_raw_data(std::string(static_cast<const char*>(c.data_ptr()), c.numel() * sizeof(float)));
    return name;
  }

  // A 1-D int64 constant (shapes, sizes), one initializer per distinct value.
  std::string ints(const std::vector<int64_t>& v) {
    auto it = ints_.find(v);
    if (it != ints_.end()) return it->second;
    std::string name = "const_i64";
    for (int64_t x : v) name += "_" + (x < 0 ? "m" + std::to_string(-x) : std::to_string(x));
    onnx::TensorProto* p = graph_.add_initializer();
    p->set_name(name);
    p->set_data_type(onnx::TensorProto::INT64);
    p->add_dims(static_cast<int64_t>(v.size()));
    p->set_raw_data(std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(int64_t)));
    names_.insert(name);
    return ints_[v] = name;
  }

  // A float32 scalar constant, one per distinct value.
  std::string scalar(float v, const std::string& name) {
    auto it = scalars_.find(v);
    if (it != scalars_.end()) return it->second;
    onnx::TensorProto* p = graph_.add_initializer();
    p->set_name(name);
    p->set_data_type(onnx::TensorProto::FLOAT);
    p->set_raw_data(std::string(reinterpret_cast<const char*>(&v), sizeof(float)));
    names_.insert(name);
    return scalars_[v] = name;
  }

 private:
  onnx::GraphProto& graph_;
  int64_t counter_ = 0;
  std::set<std::string> names_;
  std::map<std::vector<int64_t>, std::string> ints_;
  std::map<float, std::string> scalars_;
};

// Emits the modules of one model into a graph.
class Exporter {
 public:
  Exporter(GraphBuilder& g, const Trans4TransImpl& model, bool dynamic) : g_(g), dynamic_(dynamic) {
    for (const auto& p : model.named_parameters()) names_[p.value().unsafeGetTensorImpl()] = p.key();
  }

  // The state-dict key of a parameter.
  std::string key(const torch::Tensor& t) const {
    const auto it = names_.find(t.unsafeGetTensorImpl());
    if (it == names_.end()) throw Error("ONNX export: a tensor that is not a parameter of the model");
    return it->second;
  }
  // The module path of a parameter ("encoder.block1.0.attn.q"), `up` levels higher with up > 0.
  std::string scope_of(const torch::Tensor& t, int up = 0) const {
    std::string k = key(t);
    for (int i = 0; i <= up; ++i) k = k.substr(0, k.rfind('.'));
    return k;
  }

  // x W^T + b with W [out, in] (a Linear's layout), as MatMul with W^T stored and Add.
  std::string matmul_add(const std::string& x, const torch::Tensor& w, const torch::Tensor& b, const std::string& scope,
                         const std::string& suffix = "") {
    std::string y = g_.op("MatMul", {x, g_.weight(scope + ".weight_t" + suffix, w.t())}, scope);
    if (b.defined()) y = g_.op("Add", {y, g_.weight(scope + ".bias" + suffix, b)}, scope);
    return y;
  }
  std::string linear(const torch::nn::Linear& l, const std::string& x) {
    return matmul_add(x, l->weight, l->options.bias() ? l->bias : torch::Tensor(), scope_of(l->weight));
  }

  std::string layer_norm(const torch::nn::LayerNorm& ln, const std::string& x) {
    const auto& o = ln->options;
    if (!o.elementwise_affine() || o.normalized_shape().size() != 1)
      throw Error("ONNX export: only LayerNorms over the last axis with weight and bias are supported");
    const std::string scope = scope_of(ln->weight);
    onnx::NodeProto& n =
        g_.node("LayerNormalization", {x, g_.weight(key(ln->weight), ln->weight), g_.weight(key(ln->bias), ln->bias)}, scope);
    set_attr(n, "axis", int64_t{-1});
    set_attr(n, "epsilon", static_cast<float>(o.eps()));
    return n.output(0);
  }

  // Conv2d on a grid; `out`, when given, receives the output grid's size.
  std::string conv(const torch::nn::Conv2d& c, const std::string& x, const Grid& in, Grid* out = nullptr) {
    const auto& o = c->options;
    const auto* padding = c10::get_if<torch::ExpandingArray<2>>(&o.padding());
    if (padding == nullptr) throw Error("ONNX export: a convolution with 'same'/'valid' padding is not supported");
    const int64_t kh = (*o.kernel_size())[0], kw = (*o.kernel_size())[1], sh = (*o.stride())[0], sw = (*o.stride())[1];
    const int64_t ph = (**padding)[0], pw = (**padding)[1], dh = (*o.dilation())[0], dw = (*o.dilation())[1];
    const std::string scope = scope_of(c->weight);
    std::vector<std::string> inputs{x, g_.weight(key(c->weight), c->weight)};
    if (o.bias()) inputs.push_back(g_.weight(key(c->bias), c->bias));
    onnx::NodeProto& n = g_.node("Conv", inputs, scope);
    set_attr(n, "kernel_shape", std::vector<int64_t>{kh, kw});
    set_attr(n, "strides", std::vector<int64_t>{sh, sw});
    set_attr(n, "pads", std::vector<int64_t>{ph, pw, ph, pw});
    set_attr(n, "dilations", std::vector<int64_t>{dh, dw});
    set_attr(n, "group", static_cast<int64_t>(o.groups()));
    const std::string y = n.output(0);
    if (out && dynamic_) {
      out->hw = spatial_size(y, scope);
    } else if (out) {
      out->h = (in.h + 2 * ph - dh * (kh - 1) - 1) / sh + 1;
      out->w = (in.w + 2 * pw - dw * (kw - 1) - 1) / sw + 1;
    }
    return y;
  }

  // [H, W] of a [B, C, H, W] value.
  std::string spatial_size(const std::string& x, const std::string& scope) {
    onnx::NodeProto& n = g_.node("Shape", {x}, scope);
    set_attr(n, "start", int64_t{2});
    set_attr(n, "end", int64_t{4});
    return n.output(0);
  }

  std::string transpose(const std::string& x, const std::vector<int64_t>& perm, const std::string& scope) {
    onnx::NodeProto& n = g_.node("Transpose", {x}, scope);
    set_attr(n, "perm", perm);
    return n.output(0);
  }
  std::string reshape(const std::string& x, const std::string& shape, const std::string& scope) {
    return g_.op("Reshape", {x, shape}, scope);
  }

  // [B, C, H, W] -> [B, H*W, C] (grid_to_tokens)
  std::string to_tokens(const std::string& grid, const std::string& scope) {
    return transpose(reshape(grid, g_.ints({0, 0, -1}), scope), {0, 2, 1}, scope);
  }
  // `prefix` followed by the grid's H, W: a constant, or a Concat in a dynamic graph
  std::string to_grid_shape(const std::vector<int64_t>& prefix, const Grid& grid, const std::string& scope) {
    if (!dynamic_) {
      std::vector<int64_t> s = prefix;
      s.push_back(grid.h);
      s.push_back(grid.w);
      return g_.ints(s);
    }
    onnx::NodeProto& n = g_.node("Concat", {g_.ints(prefix), grid.hw}, scope);
    set_attr(n, "axis", int64_t{0});
    return n.output(0);
  }
  // [B, H*W, C] -> [B, C, H, W] (tokens_to_grid)
  std::string tokens_to_grid(const std::string& tokens, const Grid& grid, const std::string& scope) {
    return reshape(transpose(tokens, {0, 2, 1}, scope), to_grid_shape({0, 0}, grid, scope), scope);
  }

  // Bilinear resizing of [B, C, h, w] to the grid's size, as kernels::resize_bilinear (align_corners).
  std::string resize_to(const std::string& x, int64_t channels, const Grid& grid, const std::string& scope,
                        const std::string& output = "") {
    onnx::NodeProto& n = g_.node("Resize", {x, "", "", resize_sizes(x, channels, grid, scope)}, scope);
    set_attr(n, "mode", std::string("linear"));
    set_attr(n, "coordinate_transformation_mode", std::string("align_corners"));
    if (!output.empty()) n.set_output(0, output);
    return n.output(0);
  }

  // [B, channels] of x followed by the grid's H, W
  std::string resize_sizes(const std::string& x, int64_t channels, const Grid& grid, const std::string& scope) {
    if (!dynamic_) return g_.ints({1, channels, grid.h, grid.w});
    onnx::NodeProto& s = g_.node("Shape", {x}, scope);
    set_attr(s, "start", int64_t{0});
    set_attr(s, "end", int64_t{2});
    onnx::NodeProto& c = g_.node("Concat", {s.output(0), grid.hw}, scope);
    set_attr(c, "axis", int64_t{0});
    return c.output(0);
  }

  std::string gelu(const std::string& x, const std::string& scope) {  // exact (erf), as torch::gelu
    // the pattern ONNX Runtime fuses into one Gelu
    const std::string e = g_.op("Erf", {g_.op("Div", {x, g_.scalar(static_cast<float>(std::sqrt(2.0)), "const_sqrt2")}, scope)}, scope);
    const std::string y = g_.op("Mul", {x, g_.op("Add", {e, g_.scalar(1.0f, "const_one")}, scope)}, scope);
    return g_.op("Mul", {y, g_.scalar(0.5f, "const_half")}, scope);
  }

  // AttentionImpl::forward (the reference formula of kernels::attention_reference).
  std::string attention(const AttentionImpl& a, const std::string& x, const Grid& grid) {
    const std::string scope = scope_of(a.q->weight, 1);
    const torch::Tensor& wq = a.q->weight;
    const int64_t C = wq.size(0), h = a.heads, d = C / h;
    // the scale folded into q's weight and bias: (x Wq^T + b) s = x (s Wq)^T + s b
    const float s = static_cast<float>(a.scale);
    const std::string qscope = scope_of(a.q->weight);
    std::string q = g_.op("MatMul", {x, g_.weight(qscope + ".weight_t_scaled", wq.t() * s)}, qscope);
    if (a.q->options.bias()) q = g_.op("Add", {q, g_.weight(qscope + ".bias_scaled", a.q->bias * s)}, qscope);
    std::string source = x;
    if (a.sr_ratio > 1) {
      source = layer_norm(a.norm, to_tokens(conv(a.sr, tokens_to_grid(x, grid, scope), grid), scope));
    }
    // kv [B, M, 2C] holds k then v (each with the heads interleaved): two products instead of a split
    const std::string kvscope = scope_of(a.kv->weight);
    const torch::Tensor& wkv = a.kv->weight;
    const bool kv_bias = a.kv->options.bias();
    const std::string k = matmul_add(source, wkv.slice(0, 0, C), kv_bias ? a.kv->bias.slice(0, 0, C) : torch::Tensor(), kvscope, "_k");
    const std::string v = matmul_add(source, wkv.slice(0, C), kv_bias ? a.kv->bias.slice(0, C) : torch::Tensor(), kvscope, "_v");
    const std::string heads = g_.ints({0, 0, h, d});
    const std::string qh = transpose(reshape(q, heads, scope), {0, 2, 1, 3}, scope);  // [B, h, N, d]
    const std::string kh = transpose(reshape(k, heads, scope), {0, 2, 3, 1}, scope);  // [B, h, d, M]
    const std::string vh = transpose(reshape(v, heads, scope), {0, 2, 1, 3}, scope);  // [B, h, M, d]
    onnx::NodeProto& sm = g_.node("Softmax", {g_.op("MatMul", {qh, kh}, scope)}, scope);
    set_attr(sm, "axis", int64_t{-1});
    const std::string o = g_.op("MatMul", {sm.output(0), vh}, scope);
    return linear(a.proj, reshape(transpose(o, {0, 2, 1, 3}, scope), g_.ints({0, 0, C}), scope));
  }

  // MlpImpl::forward: fc1 -> [dwconv] -> activation -> fc2
  std::string mlp(const MlpImpl& m, const std::string& x, const Grid& grid) {
    const std::string scope = scope_of(m.fc1->weight, 1);
    std::string h = linear(m.fc1, x);
    if (m.dwconv) {
      h = to_tokens(conv(m.dwconv, tokens_to_grid(h, grid, scope), grid), scope);
    }
    h = m.act == Activation::Gelu ? gelu(h, scope) : g_.op("HardSwish", {h}, scope);
    return linear(m.fc2, h);
  }

  std::string residual_blocks(const torch::nn::LayerNorm& norm1, const AttentionImpl& attn, const torch::nn::LayerNorm& norm2,
                              const MlpImpl& m, std::string x, const Grid& grid) {
    x = g_.op("Add", {x, attention(attn, layer_norm(norm1, x), grid)}, scope_of(norm1->weight));
    return g_.op("Add", {x, mlp(m, layer_norm(norm2, x), grid)}, scope_of(norm2->weight));
  }

  // PvtEncoderImpl::forward: the four stages' outputs as tokens (the decoders' TpmStage reads tokens).
  std::vector<Tokens> encoder(const PvtEncoderImpl& e, const std::string& image, const Grid& input) {
    std::vector<Tokens> features;
    std::string grid_value = image;
    Grid grid = input;
    for (int k = 0; k < 4; ++k) {
      const PatchEmbedImpl& pe = *e.patch_embed[k];
      const std::string scope = scope_of(pe.proj->weight);
      Grid out;
      std::string t = layer_norm(pe.norm, to_tokens(conv(pe.proj, grid_value, grid, &out), scope));
      if (e.spec.version == 1) t = g_.op("Add", {t, position_embedding(e, k, out)}, key(e.pos_embed[k]));
      for (const auto& blk : *e.block[k]) {
        const BlockImpl& b = *blk->as<BlockImpl>();
        t = residual_blocks(b.norm1, *b.attn, b.norm2, *b.mlp, t, out);
      }
      if (e.spec.version == 2) t = layer_norm(e.norm[k], t);
      features.push_back({t, out});
      if (k < 3) grid_value = tokens_to_grid(t, out, scope);
      grid = out;
    }
    return features;
  }

  // PvtEncoderImpl::position_embedding: the stored grid resized to the stage's grid. A static graph
  // holds t4t's own result; a dynamic one resizes inside the graph (bilinear, half-pixel centres:
  // F::interpolate with align_corners=false), which is the identity at the stored grid's size.
  std::string position_embedding(const PvtEncoderImpl& e, int stage, const Grid& grid) {
    const std::string base = key(e.pos_embed[stage]);
    if (!dynamic_) {
      torch::NoGradGuard no_grad;
      const torch::Tensor pe = e.position_embedding(stage, grid.h, grid.w);
      const bool stored = pe.size(1) == e.pos_embed[stage].size(1) - (stage == 3 ? 1 : 0);
      return g_.weight(stored ? base : base + "_" + std::to_string(grid.h) + "x" + std::to_string(grid.w), pe);
    }
    torch::Tensor pe = e.pos_embed[stage];
    if (stage == 3) pe = pe.slice(1, 1);  // the unused leading token of stage 4
    const int64_t n0 = pe.size(1), C = pe.size(2);
    const int64_t side = static_cast<int64_t>(std::llround(std::sqrt(static_cast<double>(n0))));
    const std::string stored = g_.weight(base + "_grid", pe.reshape({1, side, side, C}).permute({0, 3, 1, 2}));
    onnx::NodeProto& sizes = g_.node("Concat", {g_.ints({1, C}), grid.hw}, base);
    set_attr(sizes, "axis", int64_t{0});
    onnx::NodeProto& n = g_.node("Resize", {stored, "", "", sizes.output(0)}, base);
    set_attr(n, "mode", std::string("linear"));
    set_attr(n, "coordinate_transformation_mode", std::string("pytorch_half_pixel"));
    return transpose(reshape(n.output(0), g_.ints({1, C, -1}), base), {0, 2, 1}, base);
  }

  // TpmDecoderImpl::forward followed by the model's upsampling to the input size. The 1x1
  // prediction commutes with the bilinear upsampling (weights summing to 1), so each stage is
  // projected to the classes first, as t4t's inference does: `classes` channels are resized, not E.
  std::string decoder(const TpmDecoderImpl& d, const std::vector<Tokens>& features, const Grid& input, const std::string& output) {
    const std::string scope = scope_of(d.pred->weight);
    const int64_t classes = d.pred->weight.size(0);
    const std::string P = g_.weight(scope + ".weight_t", d.pred->weight.flatten(1).t());
    std::vector<std::string> projected(4);
    for (int k = 0; k < 4; ++k) {
      const TpmStageImpl& s = *d.head[k];
      std::string x = layer_norm(s.proj->norm, linear(s.proj->proj, features[k].value));
      x = residual_blocks(s.norm1, *s.attn, s.norm2, *s.mlp, x, features[k].grid);
      x = g_.op("MatMul", {x, P}, scope);
      if (k == 0) x = g_.op("Add", {x, g_.weight(key(d.pred->bias), d.pred->bias)}, scope);
      projected[k] = tokens_to_grid(x, features[k].grid, scope);
    }
    std::string out = projected[0];
    for (int k = 3; k >= 1; --k) out = g_.op("Add", {out, resize_to(projected[k], classes, features[0].grid, scope)}, scope);
    return resize_to(out, classes, input, scope, output);
  }

 private:
  GraphBuilder& g_;
  bool dynamic_;
  std::unordered_map<const c10::TensorImpl*, std::string> names_;
};

std::string join(const std::vector<int>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s;
}

std::string fmt_floats(const std::array<float, 3>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s;
}

void add_metadata(onnx::ModelProto& m, const std::string& key, const std::string& value) {
  auto* p = m.add_metadata_props();
  p->set_key(key);
  p->set_value(value);
}

}  // namespace

std::string export_onnx(Trans4Trans& model, const OnnxExportOptions& options, OnnxExportSummary* summary) {
  if (!options.dynamic) check_input_size(options.height, options.width);
  const ModelConfig& config = model->config;
  const std::vector<std::string> outputs = onnx_output_names(config);
  torch::NoGradGuard no_grad;

  onnx::ModelProto m;
  m.set_ir_version(8);  // ONNX 1.10+, read by ONNX Runtime 1.10+
  m.set_producer_name("t4t");
  m.set_producer_version("0.1.0");
  m.set_domain("t4t");
  m.set_doc_string("Trans4Trans " + config.describe() +
                   ": input image [batch, 3, H, W] RGB float32 normalised with ImageNet mean/std; one output of "
                   "logits [batch, classes, H, W] per head (arg-max over axis 1 gives the class map)");
  auto* opset = m.add_opset_import();
  opset->set_domain("");
  opset->set_version(kOpset);
  add_metadata(m, "t4t.model", config.encoder);
  add_metadata(m, "t4t.classes", join(config.classes));
  add_metadata(m, "t4t.emb", std::to_string(config.emb));
  add_metadata(m, "t4t.outputs", [&] {
    std::string s;
    for (size_t k = 0; k < outputs.size(); ++k) s += (k ? "," : "") + outputs[k];
    return s;
  }());
  add_metadata(m, "t4t.input_size", options.dynamic ? "dynamic (multiples of 32, at least 64)"
                                                    : std::to_string(options.height) + "x" + std::to_string(options.width));
  add_metadata(m, "t4t.mean_rgb", fmt_floats(kImageMean));
  add_metadata(m, "t4t.std_rgb", fmt_floats(kImageStd));

  onnx::GraphProto* graph = m.mutable_graph();
  graph->set_name("trans4trans_" + config.encoder);
  const std::vector<std::string> symbols =
      options.dynamic ? std::vector<std::string>{"batch", "", "height", "width"} : std::vector<std::string>{"", "", "", ""};
  set_tensor_type(*graph->add_input(), "image", symbols, {1, 3, options.height, options.width});

  GraphBuilder g(*graph);
  Exporter ex(g, *model, options.dynamic);
  Grid input;
  if (options.dynamic) {
    onnx::NodeProto& n = g.node("Shape", {"image"}, "image");
    set_attr(n, "start", int64_t{2});
    set_attr(n, "end", int64_t{4});
    input.hw = n.output(0);
  } else {
    input.h = options.height;
    input.w = options.width;
  }
  const std::vector<Tokens> features = ex.encoder(*model->encoder, "image", input);
  for (size_t k = 0; k < model->heads.size(); ++k) {
    ex.decoder(*model->heads[k], features, input, outputs[k]);
    set_tensor_type(*graph->add_output(), outputs[k], symbols, {1, config.classes[k], options.height, options.width});
  }

  try {
    onnx::checker::check_model(m);
    onnx::ShapeInferenceOptions inference(/*check_type=*/true, /*error_mode=*/1, /*data_propagation=*/true);
    onnx::shape_inference::InferShapes(m, onnx::OpSchemaRegistry::Instance(), inference);
  } catch (const std::exception& e) {
    throw Error(std::string("ONNX export: the graph of ") + config.describe() + " does not pass the ONNX checker: " + e.what());
  }
  std::string bytes;
  if (!m.SerializeToString(&bytes)) throw Error("ONNX export: the model could not be serialised (over 2 GB?)");
  if (summary) {
    summary->outputs = outputs;
    summary->nodes = graph->node_size();
    summary->initializers = graph->initializer_size();
    summary->bytes = static_cast<int64_t>(bytes.size());
  }
  return bytes;
}

#else  // no libonnx-dev at build time

bool onnx_export_available() { return false; }

std::string export_onnx(Trans4Trans&, const OnnxExportOptions&, OnnxExportSummary*) {
  throw Error("this t4t was built without ONNX export: install libonnx-dev and libprotobuf-dev "
              "(scripts/install_deps.sh), then rebuild");
}

#endif

OnnxExportSummary write_onnx(Trans4Trans& model, const OnnxExportOptions& options, const std::string& path) {
  OnnxExportSummary summary;
  const std::string bytes = export_onnx(model, options, &summary);
  write_file_atomically(path, bytes);
  return summary;
}

}  // namespace t4t
