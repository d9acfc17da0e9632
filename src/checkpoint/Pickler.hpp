#pragma once
// Writes a value tree as the pickle torch.save writes (protocol 2, what Python's torch.load and
// pickle read): dict / OrderedDict (with its BUILD attributes such as `_metadata`), list, tuple,
// int (BININT* / LONG1), float, str, bytes (as protocol 2 spells them), bool, None; tensors as
// torch._utils._rebuild_tensor_v2 of a persistent-id storage ('storage', torch.<Type>Storage, key,
// 'cpu', numel). Each storage is written once: tensors that share one (views, slices) stay views of
// it, with their offsets and strides. Why our own rather than torch::pickle_save: that one writes
// LibTorch IValues (no OrderedDict, no attributes, no bytes or big ints) and wraps them in calls of
// torch.jit._pickle (restore_type_tag(dict, 'Dict[str, Any]'), build_intlist([...])), while a
// checkpoint should hold exactly what Python's own torch.save writes for the same objects.
#include <c10/core/Storage.h>

#include <string>
#include <vector>

#include "checkpoint/PyValue.hpp"

namespace lcpr {

class Pickler {
 public:
  /// One storage the pickle refers to: its bytes go to the record data/<key>.
  struct Storage {
    std::string key;    ///< "0", "1", ... in order of first use
    c10::Storage data;  ///< the whole storage (kept alive here)
    c10::ScalarType dtype = c10::ScalarType::Float;
    std::int64_t numel = 0;  ///< elements of dtype
  };
  struct Output {
    std::string pickle;             ///< the bytes of data.pkl
    std::vector<Storage> storages;  ///< the storages it refers to
  };

  /// Pickles `root`. Throws lcpr::Error for what a checkpoint cannot hold (sparse or quantized
  /// tensors, two tensors viewing one storage with different dtypes, a BigInt over 2^31 bytes).
  static Output pickle(const PyValue& root);
};

}  // namespace lcpr
