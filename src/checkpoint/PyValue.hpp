#pragma once
// The value tree a PyTorch checkpoint holds: the Python objects torch.save pickles (dict,
// collections.OrderedDict, list, tuple, int, float, str, bytes, bool, None) with tensor leaves.
// The unpickler produces it, the pickler writes it, and training stores its whole state in one
// (model, optimiser, scheduler, RNG, negative cache).
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace lcpr {

/// An immutable Python value. Copies are cheap (containers are shared, never mutated after
/// construction), so a tree can hold one sub-tree in several places without copying it.
class PyValue {
 public:
  enum class Type { None, Bool, Int, BigInt, Float, String, Bytes, List, Tuple, Dict, Tensor };
  struct Dict;

  /// None.
  PyValue();

  static PyValue none() { return PyValue(); }
  static PyValue boolean(bool v);
  static PyValue integer(std::int64_t v);
  /// A Python int outside int64: little-endian two's complement bytes, as pickle's LONG1 holds them.
  static PyValue bigInt(std::string le_twos_complement);
  static PyValue real(double v);
  /// A Python str: UTF-8 text.
  static PyValue string(std::string utf8);
  /// Python bytes.
  static PyValue bytes(std::string raw);
  static PyValue list(std::vector<PyValue> items);
  static PyValue tuple(std::vector<PyValue> items);
  static PyValue dict(Dict d);
  /// A tensor leaf (any dtype and strides; CPU). Its requires_grad flag is kept: the pickler writes
  /// it, and a parameter read from a file (torch._utils._rebuild_parameter) has it set.
  static PyValue tensor(at::Tensor t);

  Type type() const { return type_; }
  /// The Python type name: "NoneType", "bool", "int", "float", "str", "bytes", "list", "tuple",
  /// "dict", "OrderedDict", "Tensor".
  std::string typeName() const;

  bool isNone() const { return type_ == Type::None; }
  bool isTensor() const { return type_ == Type::Tensor; }
  bool isDict() const { return type_ == Type::Dict; }
  bool isString() const { return type_ == Type::String; }
  /// List or tuple.
  bool isSequence() const { return type_ == Type::List || type_ == Type::Tuple; }

  // Accessors throw lcpr::Error("expected <type>, got <type>") on the wrong type.
  bool asBool() const;
  std::int64_t asInt() const;  ///< Int or Bool (Python bools are ints)
  double asFloat() const;      ///< Float, Int or Bool
  const std::string& asString() const;
  const std::string& asBytes() const;
  const std::string& bigIntBytes() const;
  const std::vector<PyValue>& items() const;  ///< list or tuple items
  const Dict& asDict() const;
  const at::Tensor& asTensor() const;

  /// Dict lookup by str key; nullptr if absent or if this is not a dict.
  const PyValue* find(std::string_view key) const;
  /// Dict lookup by str key; throws lcpr::Error naming the key if absent.
  const PyValue& at(std::string_view key) const;

  /// Python equality for hashable keys (None, bool, int, float, str, bytes, tuples of those):
  /// 1 == 1.0 == True as in Python. Other types compare unequal unless identical.
  bool keyEquals(const PyValue& other) const;
  /// A one-line Python-like rendering for messages, e.g. 'net' or (1, 2) or Tensor[float32, 64x3].
  std::string repr() const;

 private:
  Type type_ = Type::None;
  std::int64_t int_ = 0;  // Int, Bool
  double float_ = 0.0;
  std::shared_ptr<const std::string> text_;  // String, Bytes, BigInt
  std::shared_ptr<const std::vector<PyValue>> items_;
  std::shared_ptr<const Dict> dict_;
  at::Tensor tensor_;
};

/// A Python dict or collections.OrderedDict: entries in insertion order (keys of any hashable
/// type: optimiser state dicts use int keys).
struct PyValue::Dict {
  std::vector<std::pair<PyValue, PyValue>> items;  ///< (key, value) in insertion order
  bool ordered = false;                            ///< collections.OrderedDict rather than dict
  /// Instance attributes set by pickle's BUILD (an OrderedDict state dict's `_metadata`): name -> value.
  std::vector<std::pair<std::string, PyValue>> attributes;

  /// Python's d[key] = value: replaces the value of an equal key, else appends. Linear time.
  void set(PyValue key, PyValue value);
  void set(std::string_view key, PyValue value) { set(PyValue::string(std::string(key)), std::move(value)); }
  /// The value of an equal key, or nullptr. Linear time.
  const PyValue* find(const PyValue& key) const;
  const PyValue* find(std::string_view key) const;
  /// The attribute of that name (e.g. "_metadata"), or nullptr.
  const PyValue* attribute(std::string_view name) const;
  std::size_t size() const { return items.size(); }
};

}  // namespace lcpr
