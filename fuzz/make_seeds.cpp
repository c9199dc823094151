// Writes small, valid checkpoints as the fuzzer's starting corpus: a bare state dict, a wrapped one
// with extras, views into a shared storage, several dtypes.
#include <torch/torch.h>

#include <iostream>

#include "t4t/checkpoint/checkpoint.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_seeds DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  t4t::StateDict a;
  a.insert("w", torch::arange(6, torch::kFloat32).reshape({2, 3}));
  a.insert("b", torch::ones({3}, torch::kFloat16));
  t4t::save_state_dict(dir + "/bare.pth", a, false);
  t4t::StateDict b;
  torch::Tensor base = torch::arange(12, torch::kFloat32).reshape({3, 4});
  b.insert("t", base.t());
  b.insert("s", base.slice(1, 1, 3));
  b.insert("i", torch::arange(4, torch::kInt64));
  b.insert("h", torch::zeros({2}, torch::kBFloat16));
  t4t::save_state_dict(dir + "/wrapped.pth", b, true,
                       {{"epoch", t4t::pickle::Value::integer(3)}, {"lr", t4t::pickle::Value::floating(1e-4)},
                        {"name", t4t::pickle::Value::string("x")},
                        {"list", t4t::pickle::Value::list({t4t::pickle::Value::integer(1), t4t::pickle::Value::none()})}});
  return 0;
}
