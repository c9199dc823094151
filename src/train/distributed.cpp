#include "t4t/train/distributed.h"

#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#ifdef USE_C10D_NCCL
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
#endif

#include <chrono>
#include <cstdlib>
#include <functional>

#include "t4t/core/error.h"

namespace t4t {

namespace {
std::optional<std::string> env_text(const char* name) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return std::nullopt;
  return std::string(v);
}

std::optional<int> env_int(const char* name, int lo, int hi, const std::string& expected) {
  const auto text = env_text(name);
  if (!text) return std::nullopt;
  size_t used = 0;
  long v = -1;
  try {
    v = std::stol(*text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text->size() || v < lo || v > hi)
    throw Error(std::string("the environment variable ") + name + "='" + *text + "' is not " + expected);
  return static_cast<int>(v);
}
}  // namespace

LauncherEnvironment launcher_environment() {
  LauncherEnvironment e;
  const int big = 1 << 20;
  e.rank = env_int("RANK", 0, big, "a rank (0, 1, ...)");
  e.world_size = env_int("WORLD_SIZE", 1, big, "a process count (1, 2, ...)");
  e.local_rank = env_int("LOCAL_RANK", 0, big, "a local rank (0, 1, ...)");
  e.local_world_size = env_int("LOCAL_WORLD_SIZE", 1, big, "a process count (1, 2, ...)");
  e.master_addr = env_text("MASTER_ADDR");
  e.master_port = env_int("MASTER_PORT", 1, 65535, "a port (1..65535)");
  e.agent_store = env_text("TORCHELASTIC_USE_AGENT_STORE").value_or("") == "True";
  e.restart_count = env_int("TORCHELASTIC_RESTART_COUNT", 0, big, "a count (0, 1, ...)").value_or(0);
  return e;
}

DistributedOptions with_launcher_environment(DistributedOptions o, const LauncherEnvironment& env, GivenFlags given) {
  if (!given.rank && env.rank) o.rank = *env.rank;
  if (!given.world_size && env.world_size) o.world_size = *env.world_size;
  if (!given.master && (env.master_addr || env.master_port)) {
    const auto colon = o.master.rfind(':');
    const std::string host = env.master_addr ? *env.master_addr : o.master.substr(0, colon);
    const std::string port = env.master_port ? std::to_string(*env.master_port)
                                             : (colon == std::string::npos ? "29500" : o.master.substr(colon + 1));
    o.master = host + ":" + port;
  }
  if (env.local_rank) o.local_rank = *env.local_rank;
  if (!given.master && env.agent_store) {
    o.external_store = true;
    o.store_prefix = "/worker/attempt_" + std::to_string(env.restart_count);
  }
  return o;
}

struct DistributedContext::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroup> group;
};

DistributedContext::DistributedContext(const DistributedOptions& options) : options_(options) {
  check(options.world_size >= 1, "the world size (--world-size or WORLD_SIZE) must be at least 1, got " + std::to_string(options.world_size));
  check(options.rank >= 0 && options.rank < options.world_size,
        "rank " + std::to_string(options.rank) + " (--rank or RANK) is outside 0.." + std::to_string(options.world_size - 1));
  if (options.world_size == 1) return;
  const auto colon = options.master.rfind(':');
  int port = -1;
  try {
    if (colon != std::string::npos) port = std::stoi(options.master.substr(colon + 1));
  } catch (const std::exception&) {
  }
  if (colon == std::string::npos || colon == 0 || port <= 0 || port > 65535)
    throw Error("--master: '" + options.master + "' is not ADDRESS:PORT (e.g. 10.0.0.1:29500)");
  const std::string host = options.master.substr(0, colon);
#ifdef USE_C10D_NCCL
  const bool nccl_built = true;
#else
  const bool nccl_built = false;
#endif
  if (options.backend != "auto" && options.backend != "gloo" && options.backend != "nccl")
    throw Error("distributed backend '" + options.backend + "' is unknown; expected auto, gloo or nccl");
  if (options.backend == "nccl" && !nccl_built)
    throw Error("the NCCL backend needs a CUDA build of libtorch; this one has only Gloo (use --backend gloo)");
  backend_ = (options.backend == "nccl" || (options.backend == "auto" && options.cuda && nccl_built)) ? "nccl" : "gloo";
  impl_ = std::make_unique<Impl>();
  try {
    c10d::TCPStoreOptions store_options;
    store_options.port = static_cast<uint16_t>(port);
    store_options.isServer = options.rank == 0 && !options.external_store;
    store_options.numWorkers = options.world_size;
    store_options.waitWorkers = true;
    store_options.timeout = std::chrono::seconds(options.timeout_seconds);
    impl_->store = c10::make_intrusive<c10d::TCPStore>(host, store_options);
    if (!options.store_prefix.empty()) impl_->store = c10::make_intrusive<c10d::PrefixStore>(options.store_prefix, impl_->store);
#ifdef USE_C10D_NCCL
    if (backend_ == "nccl") {
      auto nccl_options = c10d::ProcessGroupNCCL::Options::create();
      nccl_options->timeout = std::chrono::seconds(options.timeout_seconds);
      impl_->group = c10::make_intrusive<c10d::ProcessGroupNCCL>(impl_->store, options.rank, options.world_size, nccl_options);
    }
#endif
    if (backend_ == "gloo") {
      auto gloo_options = c10d::ProcessGroupGloo::Options::create(std::chrono::seconds(options.timeout_seconds));
      // the interface that reaches the master: a loopback master gives the loopback device
      gloo_options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(host));
      impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, options.rank, options.world_size, gloo_options);
    }
  } catch (const std::exception& e) {
    std::string msg = e.what();
    msg = msg.substr(0, msg.find('\n'));
    throw Error("cannot join the training group at " + options.master + " as rank " + std::to_string(options.rank) +
                " of " + std::to_string(options.world_size) + ": " + msg);
  }
}

DistributedContext::~DistributedContext() = default;

namespace {
// One dtype for the flat buffer: the tensors' own when they agree (so int64 counts and float64
// sums stay exact), else float64.
at::ScalarType common_dtype(const std::vector<torch::Tensor>& tensors) {
  for (const auto& t : tensors)
    if (t.scalar_type() != tensors[0].scalar_type()) return torch::kFloat64;
  return tensors[0].scalar_type();
}

// Runs one collective on a single flat buffer of all the tensors (one call instead of one per
// parameter), then copies the result back into them.
void through_flat_buffer(std::vector<torch::Tensor>& tensors,
                         const std::function<void(std::vector<torch::Tensor>&)>& collective) {
  const at::ScalarType dtype = common_dtype(tensors);
  std::vector<torch::Tensor> parts;
  for (const auto& t : tensors) parts.push_back(t.detach().reshape({-1}).to(dtype));
  std::vector<torch::Tensor> flat{torch::cat(parts)};
  collective(flat);
  int64_t offset = 0;
  for (auto& t : tensors) {
    const int64_t n = t.numel();
    t.detach().copy_(flat[0].slice(0, offset, offset + n).view(t.sizes()));
    offset += n;
  }
}
}  // namespace

void DistributedContext::all_reduce_sum(std::vector<torch::Tensor>& tensors) {
  if (!active() || tensors.empty()) return;
  through_flat_buffer(tensors, [&](std::vector<torch::Tensor>& flat) { impl_->group->allreduce(flat)->wait(); });
}

void DistributedContext::all_reduce_sum(torch::Tensor& tensor) {
  std::vector<torch::Tensor> v{tensor};
  all_reduce_sum(v);
}

void DistributedContext::broadcast(std::vector<torch::Tensor>& tensors) {
  if (!active() || tensors.empty()) return;
  through_flat_buffer(tensors, [&](std::vector<torch::Tensor>& flat) {
    c10d::BroadcastOptions opts;
    opts.rootRank = 0;
    impl_->group->broadcast(flat, opts)->wait();
  });
}

void DistributedContext::barrier() {
  if (active()) impl_->group->barrier()->wait();
}

}  // namespace t4t
