#pragma once
// Data-parallel training across processes and machines on PyTorch's own distributed engine (c10d):
// Gloo on the CPU, NCCL where libtorch is a CUDA build (compiled in with USE_C10D_NCCL). Every process is started with its rank, the world size and the rendezvous
// address of rank 0 (a TCPStore it serves).
#include <torch/torch.h>

#include <memory>
#include <optional>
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
  // The rendezvous store already runs at `master` (torchrun's agent serves it): every rank connects
  // as a client and keys go under `store_prefix`. false: rank 0 serves the store.
  bool external_store = false;
  std::string store_prefix;
  int local_rank = 0;  // this process's index on its machine (a CUDA run's device)
};

// What cluster launchers hand each worker in its environment: torchrun (and torch.distributed.launch),
// Kubernetes training operators, and SLURM scripts that export them from SLURM_PROCID etc.
struct LauncherEnvironment {
  std::optional<int> rank, world_size, local_rank, local_world_size;  // RANK, WORLD_SIZE, LOCAL_RANK, LOCAL_WORLD_SIZE
  std::optional<std::string> master_addr;                            // MASTER_ADDR
  std::optional<int> master_port;                                    // MASTER_PORT
  // TORCHELASTIC_USE_AGENT_STORE=True: torchrun's agent serves the store at MASTER_ADDR:MASTER_PORT
  // (the workers join it, keys under /worker/attempt_<TORCHELASTIC_RESTART_COUNT>, as PyTorch's do)
  bool agent_store = false;
  int restart_count = 0;
  bool any() const { return rank || world_size || local_rank || master_addr || master_port; }
};
// Reads those variables; an empty one counts as unset, a malformed one throws t4t::Error naming the
// variable, its value and what was expected.
LauncherEnvironment launcher_environment();
// `options` with what the environment gives where `given` says the flag was not given (flags win):
// rank, world size, the master ADDR:PORT (either part from its variable), the local rank and the
// agent's store.
struct GivenFlags {
  bool rank = false, world_size = false, master = false;
};
DistributedOptions with_launcher_environment(DistributedOptions options, const LauncherEnvironment& env, GivenFlags given);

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
