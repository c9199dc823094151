#pragma once
// Data-parallel training across processes and machines on PyTorch's own distributed engine (c10d):
// Gloo on the CPU, NCCL where libtorch is a CUDA build (compiled in with USE_C10D_NCCL). Every process is started with its rank, the world size and the rendezvous
// address of rank 0 (a TCPStore it serves).
#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

namespace t4t {

struct DistributedOptions {
  int rank = 0;
  int world_size = 1;
  std::string master = "127.0.0.1:29500";  // ADDR:PORT of rank 0's rendezvous store
  int timeout_seconds = 300;
  // "gloo" (CPU, also CUDA tensors), "nccl" (CUDA builds of libtorch only), or "auto": NCCL when
  // this build has it and `cuda` is set, else Gloo.
  std::string backend = "auto";
  bool cuda = false;
};

class DistributedContext {
 public:
  // world_size 1: a no-op context. Otherwise connects (rank 0 serves the store) and builds the group.
  explicit DistributedContext(const DistributedOptions& options);
  ~DistributedContext();
  int rank() const { return options_.rank; }
  int world_size() const { return options_.world_size; }
  bool is_main() const { return options_.rank == 0; }
  bool active() const { return options_.world_size > 1; }
  const std::string& backend() const { return backend_; }

  // Sums the tensors over all processes, in place (one flattened buffer per call).
  void all_reduce_sum(std::vector<torch::Tensor>& tensors);
  // Sums one CPU tensor in place.
  void all_reduce_sum(torch::Tensor& tensor);
  // Copies rank 0's values into every process's tensors.
  void broadcast(std::vector<torch::Tensor>& tensors);
  void barrier();

 private:
  struct Impl;
  DistributedOptions options_;
  std::string backend_ = "none";
  std::unique_ptr<Impl> impl_;
};

}  // namespace t4t
