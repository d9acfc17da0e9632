#include "model/StateDictEntry.hpp"

namespace lcpr {

namespace {

void collect(const torch::nn::Module& module, const std::string& prefix, std::vector<StateDictEntry>& out) {
  for (const auto& p : module.named_parameters(/*recurse=*/false))
    if (p.value().defined()) out.push_back({prefix + p.key(), p.value(), false});
  for (const auto& b : module.named_buffers(/*recurse=*/false))
    if (b.value().defined()) out.push_back({prefix + b.key(), b.value(), true});
  for (const auto& child : module.named_children()) collect(*child.value(), prefix + child.key() + ".", out);
}

}  // namespace

std::vector<StateDictEntry> stateDictEntries(const torch::nn::Module& module) {
  std::vector<StateDictEntry> out;
  collect(module, "", out);
  return out;
}

int64_t parameterCount(const torch::nn::Module& module) {
  int64_t n = 0;
  for (const auto& p : module.parameters()) n += p.numel();
  return n;
}

}  // namespace lcpr
