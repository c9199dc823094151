#pragma once
// Checkpoints as PyTorch writes them: the zip archive of torch.save (data.pkl + data/N storages),
// read and written without Python. A checkpoint's state dict may be the root object or sit under
// "state_dict" or "model"; tensors keep their dtypes (float32/16, bfloat16, int64, ...), key order
// and storage sharing.
#include <torch/nn/module.h>

#include <string>
#include <utility>
#include <vector>

#include "t4t/checkpoint/pickle.h"

namespace t4t {

// An ordered state dict: names and tensors in file order.
struct StateDict {
  std::vector<std::pair<std::string, at::Tensor>> entries;
  pickle::ValuePtr metadata;  // state_dict._metadata when the file had it (written back on save)

  const at::Tensor* find(const std::string& key) const;
  void insert(const std::string& key, at::Tensor t);  // appends or replaces
  size_t size() const { return entries.size(); }
};

// Reads the whole object tree of a torch.save file. Throws t4t::Error naming the file for: a missing
// or truncated file, a file that is no zip archive, the legacy (pre-1.6) format, a TorchScript
// archive, unsupported pickle content.
pickle::ValuePtr read_torch_file(const std::string& path);
// The same from bytes in memory (`source` names it in errors); used by the fuzzer.
pickle::ValuePtr read_torch_bytes(const std::string& bytes, const std::string& source);

// Writes an object tree as torch.save does (zip format, protocol 2), atomically.
void write_torch_file(const std::string& path, const pickle::Value& root);

// Finds the state dict in a checkpoint object: the root itself, or root["state_dict"] / root["model"].
StateDict state_dict_from(const pickle::ValuePtr& root, const std::string& source);
StateDict load_state_dict(const std::string& path);
// Where state_dict_from finds it: "" for the root itself, else the key ("state_dict", "model", ...).
// Throws like state_dict_from when there is none.
std::string state_dict_location(const pickle::ValuePtr& root, const std::string& source);

// A state dict as the object torch.save writes for it: an OrderedDict of the tensors, with its
// _metadata when `sd` has one. For callers that put a state dict inside a larger checkpoint object.
pickle::ValuePtr state_dict_value(const StateDict& sd);

// Saves {"state_dict": ..., extra...} (or the bare state dict when `wrap` is false).
void save_state_dict(const std::string& path, const StateDict& sd, bool wrap = true,
                     const std::vector<std::pair<std::string, pickle::ValuePtr>>& extra = {});

// Writes `root` (a checkpoint read with read_torch_file) with its state dict replaced by `sd`, where
// state_dict_from found it, keeping everything else the file held (epoch, optimiser state...); or
// only `sd` when `state_dict_only`. Atomic, like write_torch_file.
void save_state_dict_in_place(const std::string& path, const pickle::ValuePtr& root, const StateDict& sd,
                              bool state_dict_only, const std::string& source);

// The element-wise mean of several state dicts of one model (checkpoint averaging, as fairseq's
// average_checkpoints or a stochastic-weight-averaging endpoint): floating tensors are averaged in
// float64 and stored in the first one's dtype; integer tensors (BatchNorm's num_batches_tracked) are
// taken from the first. Keys, their order and metadata come from the first. `weights`, when given
// (one finite number per dict, a positive sum), makes it the weighted mean sum(w_i x_i) / sum(w_i):
// an average already taken of n endpoints can count as n of them, and a negative weight
// extrapolates (1.5, -0.5: half a step beyond the first, away from the second). Throws t4t::Error
// naming the source and the key when the keys or shapes differ, when `dicts` is empty or a weight
// is invalid.
StateDict average_state_dicts(const std::vector<StateDict>& dicts, const std::vector<std::string>& sources,
                              const std::vector<double>& weights = {});

// The state dict of a module, in registration order (parameters, then buffers per module, as PyTorch).
StateDict module_state_dict(const torch::nn::Module& module, const std::string& prefix = "");

struct LoadReport {
  std::vector<std::string> missing;     // in the model, not in the file
  std::vector<std::string> unexpected;  // in the file, not in the model
  std::vector<std::string> mismatched;  // "key: file [a, b] vs model [c, d]"
  size_t loaded = 0;
  bool ok() const { return missing.empty() && unexpected.empty() && mismatched.empty(); }
  std::string summary() const;  // one line per problem, or "all N tensors loaded"
};

// Copies matching tensors into the module's parameters and buffers (converting dtype to the
// module's). strict: any missing, unexpected or mismatched key throws t4t::Error listing them all,
// and the module is left unchanged. `source` names the file in messages.
LoadReport load_into(torch::nn::Module& module, const StateDict& sd, bool strict, const std::string& source);

}  // namespace t4t
