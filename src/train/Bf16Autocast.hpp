#pragma once
// bfloat16 autocast of LibTorch's CPU dispatcher for one scope (what `with torch.autocast("cpu",
// dtype=torch.bfloat16)` does in PyTorch): inside it convolutions, matrix products and linear
// layers run in bfloat16 with float32 accumulation, the operators on LibTorch's float32 list in
// float32, the rest in their inputs' type. Leaving the outermost scope clears the cache of weights
// cast to bfloat16 (they change at every Adam step).
namespace lcpr {

class Bf16Autocast {
 public:
  /// `on` false: a no-op scope.
  explicit Bf16Autocast(bool on);
  ~Bf16Autocast();
  Bf16Autocast(const Bf16Autocast&) = delete;
  Bf16Autocast& operator=(const Bf16Autocast&) = delete;

 private:
  bool on_;
  bool was_enabled_ = false;
};

}  // namespace lcpr
