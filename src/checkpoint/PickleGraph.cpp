#include "checkpoint/PickleGraph.hpp"

#include <c10/util/Exception.h>

#include <cmath>
#include <cstring>

#include "checkpoint/StorageTypes.hpp"
#include "core/Error.hpp"

namespace lcpr {

PickleGraph::Id PickleGraph::add(Kind kind) {
  if (nodes_.size() >= limits_.max_objects)
    throw Error("more than " + std::to_string(limits_.max_objects) + " objects (limit)");
  Node n;
  n.kind = kind;
  nodes_.push_back(n);
  return static_cast<Id>(nodes_.size() - 1);
}

PickleGraph::Id PickleGraph::boolean(bool v) {
  const Id id = add(Kind::Bool);
  nodes_[id].flag = v;
  nodes_[id].i = v ? 1 : 0;
  return id;
}

PickleGraph::Id PickleGraph::integer(std::int64_t v) {
  const Id id = add(Kind::Int);
  nodes_[id].i = v;
  return id;
}

PickleGraph::Id PickleGraph::real(double v) {
  const Id id = add(Kind::Float);
  nodes_[id].f = v;
  return id;
}

namespace {

template <typename T>
PickleGraph::Id addSide(std::vector<T>& side, T value, std::int64_t& slot, PickleGraph::Id id) {
  side.push_back(std::move(value));
  slot = static_cast<std::int64_t>(side.size() - 1);
  return id;
}

}  // namespace

PickleGraph::Id PickleGraph::bigInt(std::string le_bytes) {
  const Id id = add(Kind::BigInt);
  return addSide(texts_, std::move(le_bytes), nodes_[id].i, id);
}

PickleGraph::Id PickleGraph::str(std::string utf8) {
  const Id id = add(Kind::Str);
  return addSide(texts_, std::move(utf8), nodes_[id].i, id);
}

PickleGraph::Id PickleGraph::bytes(std::string raw) {
  const Id id = add(Kind::Bytes);
  return addSide(texts_, std::move(raw), nodes_[id].i, id);
}

PickleGraph::Id PickleGraph::list() {
  const Id id = add(Kind::List);
  return addSide(seqs_, std::vector<Id>{}, nodes_[id].i, id);
}

PickleGraph::Id PickleGraph::tuple(std::vector<Id> items) {
  const Id id = add(Kind::Tuple);
  return addSide(seqs_, std::move(items), nodes_[id].i, id);
}

PickleGraph::Id PickleGraph::dict(bool ordered) {
  const Id id = add(Kind::Dict);
  nodes_[id].flag = ordered;
  return addSide(dicts_, DictData{}, nodes_[id].i, id);
}

PickleGraph::Id PickleGraph::global(Global g, c10::ScalarType dtype, std::string name) {
  const Id id = add(Kind::Global);
  nodes_[id].global = static_cast<std::uint8_t>(g);
  nodes_[id].dtype = dtype;
  return addSide(texts_, std::move(name), nodes_[id].i, id);
}

PickleGraph::Id PickleGraph::storage(const StorageView& view) {
  const Id id = add(Kind::Storage);
  return addSide(storages_, view, nodes_[id].i, id);
}

PickleGraph::Id PickleGraph::tensor(TensorSpec spec) {
  const Id id = add(Kind::Tensor);
  return addSide(tensors_, std::move(spec), nodes_[id].i, id);
}

std::size_t PickleGraph::sideIndex(Id id, Kind k) const {
  const Node& n = nodes_.at(id);
  if (n.kind != k) throw Error("internal: node " + std::to_string(id) + " is a " + describe(id));
  return static_cast<std::size_t>(n.i);
}

std::string PickleGraph::describe(Id id) const {
  const Node& n = nodes_.at(id);
  switch (n.kind) {
    case Kind::None:
      return "None";
    case Kind::Bool:
      return "bool";
    case Kind::Int:
    case Kind::BigInt:
      return "int";
    case Kind::Float:
      return "float";
    case Kind::Str:
      return "str";
    case Kind::Bytes:
      return "bytes";
    case Kind::List:
      return "list";
    case Kind::Tuple:
      return "tuple";
    case Kind::Dict:
      return n.flag ? "OrderedDict" : "dict";
    case Kind::Global:
      return "global " + texts_[static_cast<std::size_t>(n.i)];
    case Kind::Storage:
      return "storage";
    case Kind::Tensor:
      return "Tensor";
  }
  return "?";
}

std::int64_t PickleGraph::intValue(Id id) const {
  const Node& n = nodes_.at(id);
  if (n.kind != Kind::Int && n.kind != Kind::Bool) throw Error("expected an int, got " + describe(id));
  return n.i;
}

double PickleGraph::floatValue(Id id) const {
  const Node& n = nodes_.at(id);
  if (n.kind == Kind::Float) return n.f;
  return static_cast<double>(intValue(id));
}

const std::string& PickleGraph::text(Id id) const {
  const Node& n = nodes_.at(id);
  if (n.kind != Kind::Str && n.kind != Kind::Bytes && n.kind != Kind::BigInt && n.kind != Kind::Global)
    throw Error("expected a str, got " + describe(id));
  return texts_[static_cast<std::size_t>(n.i)];
}

const std::vector<PickleGraph::Id>& PickleGraph::items(Id id) const {
  const Node& n = nodes_.at(id);
  if (n.kind != Kind::List && n.kind != Kind::Tuple)
    throw Error("expected a list or tuple, got " + describe(id));
  return seqs_[static_cast<std::size_t>(n.i)];
}

bool PickleGraph::isOrderedDict(Id id) const {
  return kind(id) == Kind::Dict && nodes_[id].flag;
}

std::size_t PickleGraph::dictSize(Id id) const {
  return dicts_[sideIndex(id, Kind::Dict)].items.size();
}

const std::vector<std::pair<PickleGraph::Id, PickleGraph::Id>>& PickleGraph::dictItems(Id id) const {
  return dicts_[sideIndex(id, Kind::Dict)].items;
}

PickleGraph::Global PickleGraph::globalKind(Id id) const {
  sideIndex(id, Kind::Global);
  return static_cast<Global>(nodes_[id].global);
}

c10::ScalarType PickleGraph::globalDtype(Id id) const {
  sideIndex(id, Kind::Global);
  return nodes_[id].dtype;
}

const PickleGraph::StorageView& PickleGraph::storageView(Id id) const {
  return storages_[sideIndex(id, Kind::Storage)];
}

const PickleGraph::TensorSpec& PickleGraph::tensorSpec(Id id) const {
  return tensors_[sideIndex(id, Kind::Tensor)];
}

void PickleGraph::append(Id list, Id item) {
  if (kind(list) != Kind::List) throw Error("APPEND to a " + describe(list) + ", not a list");
  seqs_[static_cast<std::size_t>(nodes_[list].i)].push_back(item);
}

void PickleGraph::canonicalKey(Id id, std::size_t depth, std::string& out) const {
  if (depth > limits_.max_depth)
    throw Error("dict key nested deeper than " + std::to_string(limits_.max_depth));
  if (out.size() > limits_.max_key_bytes)
    throw Error("dict key larger than " + std::to_string(limits_.max_key_bytes) + " bytes (limit)");
  const Node& n = nodes_.at(id);
  switch (n.kind) {
    case Kind::None:
      out += 'N';
      return;
    case Kind::Bool:
    case Kind::Int:
      out += 'i' + std::to_string(n.i) + ';';
      return;
    case Kind::Float: {
      // Python: 1.0 == 1, so an integral float is the same key as that int.
      if (std::isfinite(n.f) && std::trunc(n.f) == n.f && std::fabs(n.f) < 9.2e18) {
        out += 'i' + std::to_string(static_cast<std::int64_t>(n.f)) + ';';
      } else {
        std::uint64_t bits;
        std::memcpy(&bits, &n.f, sizeof bits);
        out += 'f' + std::to_string(bits) + ';';
      }
      return;
    }
    case Kind::BigInt:
    case Kind::Str:
    case Kind::Bytes: {
      const std::string& t = texts_[static_cast<std::size_t>(n.i)];
      out += (n.kind == Kind::Str ? 's' : n.kind == Kind::Bytes ? 'b' : 'I') + std::to_string(t.size()) + ':';
      out += t;
      return;
    }
    case Kind::Tuple: {
      const auto& items = seqs_[static_cast<std::size_t>(n.i)];
      out += "t" + std::to_string(items.size()) + '(';
      for (Id c : items) canonicalKey(c, depth + 1, out);
      out += ')';
      return;
    }
    case Kind::Global:
    case Kind::Tensor:
      out += 'o' + std::to_string(id) + ';';
      return;  // hashed by identity
    default:
      throw Error("unhashable dict key of type " + describe(id));
  }
}

void PickleGraph::setItem(Id dict, Id key, Id value) {
  if (kind(dict) != Kind::Dict) throw Error("SETITEM on a " + describe(dict) + ", not a dict");
  DictData& d = dicts_[static_cast<std::size_t>(nodes_[dict].i)];
  std::string canon;
  canonicalKey(key, 0, canon);
  const auto [it, inserted] = d.index.emplace(std::move(canon), d.items.size());
  if (inserted)
    d.items.emplace_back(key, value);
  else
    d.items[it->second].second = value;
}

void PickleGraph::setAttribute(Id dict, std::string name, Id value) {
  if (!isOrderedDict(dict))
    throw Error("BUILD (setting attributes) on a " + describe(dict) + " is not allowed");
  auto& attrs = dicts_[static_cast<std::size_t>(nodes_[dict].i)].attributes;
  for (auto& a : attrs)
    if (a.first == name) {
      a.second = value;
      return;
    }
  attrs.emplace_back(std::move(name), value);
}

// Depth-first conversion. Containers and tensors are converted once and shared (as the pickle
// shares them); `height_` and `weight_` of each converted node bound the depth and the size of
// the tree as the consumer will see it, so sharing cannot hide an exponential blow-up.
class PickleGraph::Converter {
 public:
  Converter(const PickleGraph& g, const RootLoader& load) : g_(g), load_(load), state_(g.nodes_.size(), 0) {}

  PyValue convert(Id id, std::size_t depth) {
    const Kind k = g_.kind(id);
    if (k != Kind::List && k != Kind::Tuple && k != Kind::Dict && k != Kind::Tensor) {
      addWeight(1);
      return scalar(id);
    }
    if (state_[id] == 1)
      throw Error("the pickle contains a cycle (a " + g_.describe(id) + " that contains itself)");
    if (state_[id] == 2) {
      checkDepth(depth + height_[id]);
      addWeight(weight_[id]);
      return done_[id];
    }
    checkDepth(depth + 1);
    state_[id] = 1;
    const std::size_t weight_before = weight_total_;
    std::size_t height = 0;
    PyValue v = k == Kind::Tensor ? tensor(id) : container(id, depth, height);
    state_[id] = 2;
    height_[id] = height + 1;
    weight_[id] = weight_total_ - weight_before + 1;
    addWeight(1);
    done_[id] = v;
    return v;
  }

 private:
  void checkDepth(std::size_t depth) const {
    if (depth > g_.limits_.max_depth)
      throw Error("values nested deeper than " + std::to_string(g_.limits_.max_depth) + " levels (limit)");
  }

  void addWeight(std::size_t w) {
    weight_total_ += w;
    if (weight_total_ > g_.limits_.max_tree_values)
      throw Error("more than " + std::to_string(g_.limits_.max_tree_values) +
                  " values in the result (limit)");
  }

  PyValue child(Id c, std::size_t depth, std::size_t& height) {
    PyValue v = convert(c, depth + 1);
    const Kind k = g_.kind(c);
    if (k == Kind::List || k == Kind::Tuple || k == Kind::Dict) height = std::max(height, height_[c]);
    return v;
  }

  PyValue container(Id id, std::size_t depth, std::size_t& height) {
    const Node& n = g_.nodes_[id];
    if (n.kind != Kind::Dict) {
      std::vector<PyValue> items;
      const auto& src = g_.seqs_[static_cast<std::size_t>(n.i)];
      items.reserve(src.size());
      for (Id c : src) items.push_back(child(c, depth, height));
      return n.kind == Kind::List ? PyValue::list(std::move(items)) : PyValue::tuple(std::move(items));
    }
    const DictData& src = g_.dicts_[static_cast<std::size_t>(n.i)];
    PyValue::Dict d;
    d.ordered = n.flag;
    d.items.reserve(src.items.size());
    for (const auto& [k, v] : src.items) {
      PyValue key = child(k, depth, height);
      d.items.emplace_back(std::move(key), child(v, depth, height));
    }
    for (const auto& [name, v] : src.attributes) d.attributes.emplace_back(name, child(v, depth, height));
    return PyValue::dict(std::move(d));
  }

  PyValue scalar(Id id) const {
    const Node& n = g_.nodes_[id];
    switch (n.kind) {
      case Kind::None:
        return PyValue::none();
      case Kind::Bool:
        return PyValue::boolean(n.flag);
      case Kind::Int:
        return PyValue::integer(n.i);
      case Kind::BigInt:
        return PyValue::bigInt(g_.text(id));
      case Kind::Float:
        return PyValue::real(n.f);
      case Kind::Str:
        return PyValue::string(g_.text(id));
      case Kind::Bytes:
        return PyValue::bytes(g_.text(id));
      default:
        throw Error("a " + g_.describe(id) + " cannot be part of the loaded value");
    }
  }

  at::Tensor root(std::uint32_t r, c10::ScalarType dtype) {
    auto it = roots_.find(r);
    if (it != roots_.end()) return it->second;
    at::Tensor t = load_(r);
    if (t.scalar_type() != dtype || t.dim() != 1 || !t.is_contiguous())
      throw Error("internal: storage loader returned a tensor of the wrong layout");
    roots_.emplace(r, t);
    return t;
  }

  PyValue tensor(Id id) {
    const TensorSpec& spec = g_.tensorSpec(id);
    const StorageView& view = g_.storageView(spec.storage);
    at::Tensor base = root(view.root, view.dtype);
    try {
      at::Tensor t = base.as_strided(spec.sizes, spec.strides, view.offset + spec.offset);
      if (spec.requires_grad) {
        t = t.detach();
        t.requires_grad_(true);
      }
      return PyValue::tensor(std::move(t));
    } catch (const c10::Error& e) {
      throw Error(std::string("cannot rebuild a tensor: ") + e.what_without_backtrace());
    }
  }

  const PickleGraph& g_;
  const RootLoader& load_;
  std::vector<std::uint8_t> state_;  // 0 new, 1 being converted, 2 done
  std::unordered_map<Id, PyValue> done_;
  std::unordered_map<Id, std::size_t> height_, weight_;
  std::unordered_map<std::uint32_t, at::Tensor> roots_;
  std::size_t weight_total_ = 0;
};

PyValue PickleGraph::toValue(Id root, const RootLoader& load_root) const {
  Converter c(*this, load_root);
  return c.convert(root, 0);
}

}  // namespace lcpr
