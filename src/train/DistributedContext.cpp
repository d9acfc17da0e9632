#include "train/DistributedContext.hpp"

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include "core/Error.hpp"

#ifdef LCPR_WITH_NCCL
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
#endif

namespace lcpr {

struct DistributedContext::Group {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroup> pg;
};

namespace {

std::string where(const DistributedSettings& s) {
  return "distributed training (rank " + std::to_string(s.rank) + " of " + std::to_string(s.world_size) +
         ", " + s.master_addr + ":" + std::to_string(s.master_port) + ")";
}

/// The Gloo transport device: the interface named by GLOO_SOCKET_IFNAME (as PyTorch), the
/// loopback address when the master is this machine's loopback, else this host's own address.
std::shared_ptr<::gloo::transport::Device> glooDevice(const DistributedSettings& s) {
  if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"); ifname && *ifname)
    return c10d::ProcessGroupGloo::createDeviceForInterface(ifname);
  if (s.master_addr == "127.0.0.1" || s.master_addr == "localhost")
    return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
  return c10d::ProcessGroupGloo::createDefaultDevice();
}

}  // namespace

bool DistributedContext::ncclAvailable() {
#ifdef LCPR_WITH_NCCL
  return true;
#else
  return false;
#endif
}

DistributedContext::DistributedContext(const DistributedSettings& settings) : settings_(settings) {
  settings_.validate();
  if (!settings_.enabled()) return;
  const std::chrono::milliseconds timeout(static_cast<std::int64_t>(settings_.timeout_s) * 1000);
  group_ = std::make_unique<Group>();
  try {
    c10d::TCPStoreOptions opts;
    opts.port = static_cast<std::uint16_t>(settings_.master_port);
    opts.isServer = settings_.rank == 0;
    opts.numWorkers = static_cast<std::size_t>(settings_.world_size);
    opts.waitWorkers = true;
    opts.timeout = timeout;
    group_->store = c10::make_intrusive<c10d::TCPStore>(settings_.master_addr, opts);
    if (settings_.backend == "nccl") {
#ifdef LCPR_WITH_NCCL
      auto nccl = c10d::ProcessGroupNCCL::Options::create();
      nccl->timeout = timeout;
      group_->pg = c10::make_intrusive<c10d::ProcessGroupNCCL>(group_->store, settings_.rank,
                                                               settings_.world_size, nccl);
#else
      throw Error("this lcpr was built without NCCL (LibTorch without CUDA); use --backend gloo");
#endif
    } else {
      auto opts_gloo = c10d::ProcessGroupGloo::Options::create(timeout);
      opts_gloo->devices.push_back(glooDevice(settings_));
      opts_gloo->threads = 2;
      group_->pg = c10::make_intrusive<c10d::ProcessGroupGloo>(group_->store, settings_.rank,
                                                               settings_.world_size, opts_gloo);
    }
  } catch (const Error& e) {
    throw Error::at(where(settings_), e.what());
  } catch (const std::exception& e) {
    throw Error::at(where(settings_), std::string("cannot join the group: ") + e.what());
  }
}

DistributedContext::~DistributedContext() = default;

void DistributedContext::allreduceSum(torch::Tensor& t) {
  if (!group_) return;
  std::vector<torch::Tensor> v{t};
  c10d::AllreduceOptions opts;
  opts.reduceOp = c10d::ReduceOp::SUM;
  group_->pg->allreduce(v, opts)->wait();
}

torch::Tensor DistributedContext::allgather(const torch::Tensor& t) {
  const torch::Tensor input = t.contiguous();
  if (!group_) return input.unsqueeze(0);
  std::vector<torch::Tensor> outs;
  for (int r = 0; r < settings_.world_size; ++r) outs.push_back(torch::empty_like(input));
  std::vector<std::vector<torch::Tensor>> out{outs};
  std::vector<torch::Tensor> in{input};
  group_->pg->allgather(out, in)->wait();
  return torch::stack(out[0]);
}

void DistributedContext::broadcast(torch::Tensor& t, int root) {
  if (!group_) return;
  std::vector<torch::Tensor> v{t};
  c10d::BroadcastOptions opts;
  opts.rootRank = root;
  group_->pg->broadcast(v, opts)->wait();
}

std::vector<std::uint8_t> DistributedContext::broadcastBytes(const std::vector<std::uint8_t>& bytes) {
  if (!group_) return bytes;
  torch::Tensor size = torch::tensor({static_cast<std::int64_t>(bytes.size())}, torch::kInt64);
  broadcast(size);
  const std::int64_t n = size.item<std::int64_t>();
  torch::Tensor data = torch::empty({n}, torch::kUInt8);
  if (isMain() && n > 0)
    std::memcpy(data.data_ptr<std::uint8_t>(), bytes.data(), static_cast<std::size_t>(n));
  broadcast(data);
  const std::uint8_t* p = data.data_ptr<std::uint8_t>();
  return std::vector<std::uint8_t>(p, p + n);
}

std::vector<std::string> DistributedContext::allgatherText(const std::string& text) {
  if (!group_) return {text};
  const std::string prefix = "lcpr/text/" + std::to_string(sequence_++) + "/";
  group_->store->set(prefix + std::to_string(settings_.rank),
                     std::vector<std::uint8_t>(text.begin(), text.end()));
  std::vector<std::string> all;
  for (int r = 0; r < settings_.world_size; ++r) {
    const std::vector<std::uint8_t> v = group_->store->get(prefix + std::to_string(r));
    all.emplace_back(v.begin(), v.end());
  }
  return all;
}

void DistributedContext::barrier() {
  if (!group_) return;
  group_->pg->barrier()->wait();
}

}  // namespace lcpr
