#pragma once
// The model a state dict holds, read from its key names and shapes, as llama.cpp reads a model's
// hyper-parameters from its file: the commands that take a checkpoint need no --model / --classes /
// --emb to load one, and a flag that disagrees with the file is named before any weight is loaded.
#include <optional>
#include <string>

#include "t4t/checkpoint/checkpoint.h"
#include "t4t/model/config.h"

namespace t4t {

// The encoder (one of encoder_names()), the classes of each head in order and the decoder width E of
// a Trans4Trans state dict. Throws t4t::Error naming `source` when it is no Trans4Trans state dict
// (no encoder.* or no fpt_head* keys) or its encoder matches no known one (the depths and widths
// found are named). drop_path keeps its default: it is no property of the weights.
ModelConfig model_config_of(const StateDict& sd, const std::string& source);

// The model input size the checkpoint was trained at, when the folder it lies in says so: a file
// `size.txt` beside it ("256x256", as models/demo/ has). nullopt when there is none; throws
// t4t::Error naming the file when it holds no valid size.
std::optional<std::pair<int64_t, int64_t>> input_size_beside(const std::string& checkpoint);

}  // namespace t4t
