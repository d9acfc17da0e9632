#pragma once
// Our own unpickler for the objects torch.save writes.
//
// Why not torch::pickle_load: in LibTorch 1.13 it turns collections.OrderedDict into None (so it
// cannot read a state_dict(), which is what every published checkpoint holds), fails on a dict
// with exactly one entry (SETITEM) and cannot read the legacy format (docs/PLATFORM.md "Interoperability"). Why not
// Python's pickle: a pickle is a program that may call any importable function; a checkpoint from
// a stranger must not be able to do anything but fail to load.
//
// So this unpickler runs the opcodes of protocols 0-5 that data can be built with, resolves only
// an allow-list of globals (the torch tensor rebuild functions, the storage type names,
// collections.OrderedDict, torch.Size, the two builtins protocol 2 uses for bytes, and the
// identity functions of torch.jit._pickle that torch::pickle_save writes) and calls
// none of them: each allow-listed name is interpreted here. Any other GLOBAL / STACK_GLOBAL, any
// REDUCE / NEWOBJ / BUILD outside those, INST, OBJ and EXT* are errors naming the global. Every
// length is checked against the bytes left before anything is allocated, and UnpickleLimits
// bounds objects, stack, memo, nesting and the size of the result; cycles are errors.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "checkpoint/PyValue.hpp"
#include "checkpoint/UnpickleLimits.hpp"

namespace lcpr {

class Unpickler {
 public:
  /// A storage the pickle refers to through a persistent id
  /// ('storage', torch.<Type>Storage, key, location, numel[, view_metadata]).
  struct StorageRef {
    std::string key;         ///< zip: the record data/<key>; legacy: the key in the storage list
    c10::ScalarType dtype;   ///< element type
    std::int64_t numel = 0;  ///< elements (not bytes)
    std::string location;    ///< where it was saved from: "cpu", "cuda:0", ... (loaded to CPU)
  };
  /// Returns the elements of a storage: a 1-D contiguous CPU tensor of exactly ref.numel
  /// elements of ref.dtype. Throws lcpr::Error naming the file if the container cannot provide
  /// it (the error reaches the caller unchanged).
  using StorageLoader = std::function<at::Tensor(const StorageRef& ref)>;

  /// `data` must outlive the unpickler; `source` names the file in errors.
  Unpickler(const std::uint8_t* data, std::size_t size, std::string source, UnpickleLimits limits = {});
  ~Unpickler();
  Unpickler(const Unpickler&) = delete;
  Unpickler& operator=(const Unpickler&) = delete;

  /// Runs the opcodes from the start of `data` up to and including STOP; returns the number of
  /// bytes consumed (a legacy checkpoint holds several pickles back to back). Loads no storage.
  std::size_t parse();
  /// The storages referred to, in order of first appearance (valid after parse()).
  const std::vector<StorageRef>& storages() const;
  /// Builds the value tree; each storage a tensor views is loaded once through `loader` and
  /// shared by all tensors that view it (offsets and strides kept). Call after parse().
  PyValue build(const StorageLoader& loader);

  /// parse() then build(): the value of one pickle at the start of `data`.
  static PyValue load(const std::uint8_t* data, std::size_t size, const std::string& source,
                      const StorageLoader& loader, const UnpickleLimits& limits = {});

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lcpr
