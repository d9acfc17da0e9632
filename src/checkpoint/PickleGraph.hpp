#pragma once
// The objects an unpickler has built so far, as an arena of nodes addressed by index: the pickle
// stack and memo hold indices, containers hold indices of their items. Nothing owns anything
// else, so a forged pickle that makes a list contain itself, or nests a million lists, cannot
// leak or overflow the C++ stack on destruction; cycles and depth are checked once, when the
// finished graph becomes a PyValue tree (toValue). Internal to the unpickler.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

#include "checkpoint/PyValue.hpp"
#include "checkpoint/UnpickleLimits.hpp"

namespace lcpr {

class PickleGraph {
 public:
  using Id = std::uint32_t;
  enum class Kind : std::uint8_t {
    None,
    Bool,
    Int,
    BigInt,
    Float,
    Str,
    Bytes,
    List,
    Tuple,
    Dict,
    Global,
    Storage,
    Tensor
  };
  /// The allow-listed globals (Unpickler.cpp says what each means).
  enum class Global : std::uint8_t {
    OrderedDict,
    RebuildTensorV2,
    RebuildTensor,
    RebuildParameter,
    RebuildParameterWithState,
    TorchSize,
    CodecsEncode,
    BuiltinBytes,
    JitBuildList,
    JitRestoreTypeTag,
    StorageType,
  };
  /// A storage, or (legacy format) a view of elements [offset, offset + numel) of one.
  struct StorageView {
    std::uint32_t root = 0;  ///< index into the unpickler's storage list
    std::int64_t offset = 0;
    std::int64_t numel = 0;
    c10::ScalarType dtype = c10::ScalarType::Float;
  };
  /// torch._utils._rebuild_tensor_v2(storage, offset, size, stride, requires_grad, hooks).
  struct TensorSpec {
    Id storage = 0;  ///< a Storage node
    std::int64_t offset = 0;
    std::vector<std::int64_t> sizes, strides;
    bool requires_grad = false;
  };
  /// Loads a root storage (index into the storage list) as a 1-D tensor of its elements.
  using RootLoader = std::function<at::Tensor(std::uint32_t root)>;

  explicit PickleGraph(const UnpickleLimits& limits) : limits_(limits) {}

  Id none() { return add(Kind::None); }
  Id boolean(bool v);
  Id integer(std::int64_t v);
  Id bigInt(std::string le_bytes);
  Id real(double v);
  Id str(std::string utf8);
  Id bytes(std::string raw);
  Id list();
  Id tuple(std::vector<Id> items);
  Id dict(bool ordered);
  Id global(Global g, c10::ScalarType dtype, std::string name);
  Id storage(const StorageView& view);
  Id tensor(TensorSpec spec);

  Kind kind(Id id) const { return nodes_.at(id).kind; }
  /// "int", "str", "list", "OrderedDict", "global torch.FloatStorage", ... for messages.
  std::string describe(Id id) const;
  std::int64_t intValue(Id id) const;         ///< Int or Bool
  double floatValue(Id id) const;             ///< Float or Int or Bool
  const std::string& text(Id id) const;       ///< Str, Bytes, BigInt, Global (its dotted name)
  const std::vector<Id>& items(Id id) const;  ///< List or Tuple
  bool isOrderedDict(Id id) const;
  std::size_t dictSize(Id id) const;
  const std::vector<std::pair<Id, Id>>& dictItems(Id id) const;  ///< (key, value) in order
  Global globalKind(Id id) const;
  c10::ScalarType globalDtype(Id id) const;
  const StorageView& storageView(Id id) const;
  const TensorSpec& tensorSpec(Id id) const;

  void append(Id list, Id item);
  /// Python's d[key] = value (an equal key is replaced; keys must be hashable).
  void setItem(Id dict, Id key, Id value);
  void setAttribute(Id dict, std::string name, Id value);

  /// The finished graph below `root` as a value tree. Throws lcpr::Error on a cycle, nesting
  /// deeper than limits.max_depth or more than limits.max_tree_values values.
  PyValue toValue(Id root, const RootLoader& load_root) const;

 private:
  struct Node {
    Kind kind = Kind::None;
    bool flag = false;  // Bool value; Dict: ordered
    std::uint8_t global = 0;
    c10::ScalarType dtype = c10::ScalarType::Float;
    std::int64_t i = 0;  // Int; index into the side table of its kind
    double f = 0.0;
  };
  struct DictData {
    std::vector<std::pair<Id, Id>> items;
    std::unordered_map<std::string, std::size_t> index;  // canonical key -> position in items
    std::vector<std::pair<std::string, Id>> attributes;
  };
  class Converter;

  Id add(Kind kind);
  std::size_t sideIndex(Id id, Kind kind) const;
  void canonicalKey(Id id, std::size_t depth, std::string& out) const;

  UnpickleLimits limits_;
  std::vector<Node> nodes_;
  std::vector<std::string> texts_;
  std::vector<std::vector<Id>> seqs_;
  std::vector<DictData> dicts_;
  std::vector<StorageView> storages_;
  std::vector<TensorSpec> tensors_;
};

}  // namespace lcpr
