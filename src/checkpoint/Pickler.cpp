#include "checkpoint/Pickler.hpp"

#include <ATen/ATen.h>

#include <cstring>
#include <unordered_map>

#include "checkpoint/StorageTypes.hpp"
#include "core/Error.hpp"
#include "core/Utf8.hpp"

namespace lcpr {
namespace {

constexpr std::size_t kBatch = 1000;  // items per APPENDS / SETITEMS, as CPython's pickler

// UTF-8 of a latin-1 byte string (bytes at protocol 2 are _codecs.encode(text, 'latin1')).
std::string utf8FromLatin1(const std::string& raw) {
  std::string out;
  for (char ch : raw) {
    const auto c = static_cast<std::uint8_t>(ch);
    if (c < 0x80) {
      out += static_cast<char>(c);
    } else {
      out += static_cast<char>(0xc0 | (c >> 6));
      out += static_cast<char>(0x80 | (c & 0x3f));
    }
  }
  return out;
}

class Writer {
 public:
  Pickler::Output out;

  void value(const PyValue& v) {
    switch (v.type()) {
      case PyValue::Type::None:
        byte('N');
        return;
      case PyValue::Type::Bool:
        byte(v.asBool() ? 0x88 : 0x89);
        return;
      case PyValue::Type::Int:
        integer(v.asInt());
        return;
      case PyValue::Type::BigInt:
        bigInt(v.bigIntBytes());
        return;
      case PyValue::Type::Float:
        real(v.asFloat());
        return;
      case PyValue::Type::String:
        unicode(v.asString());
        return;
      case PyValue::Type::Bytes:
        bytes(v.asBytes());
        return;
      case PyValue::Type::List:
        list(v.items());
        return;
      case PyValue::Type::Tuple:
        tuple(v.items());
        return;
      case PyValue::Type::Dict:
        dict(v.asDict());
        return;
      case PyValue::Type::Tensor:
        tensor(v.asTensor());
        return;
    }
  }

 private:
  void byte(int b) { out.pickle += static_cast<char>(b); }
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) byte(static_cast<int>((v >> (8 * i)) & 0xff));
  }

  void integer(std::int64_t v) {
    if (v >= 0 && v <= 0xff) {
      byte('K');
      le(static_cast<std::uint64_t>(v), 1);
    } else if (v >= 0 && v <= 0xffff) {
      byte('M');
      le(static_cast<std::uint64_t>(v), 2);
    } else if (v >= INT32_MIN && v <= INT32_MAX) {
      byte('J');
      le(static_cast<std::uint32_t>(static_cast<std::int32_t>(v)), 4);
    } else {  // LONG1 with the shortest two's complement (pickle.encode_long)
      std::uint64_t u;
      std::memcpy(&u, &v, sizeof u);
      std::string b;
      for (int i = 0; i < 8; ++i) b += static_cast<char>((u >> (8 * i)) & 0xff);
      const char fill = v < 0 ? '\xff' : '\0';
      while (b.size() > 1 && b.back() == fill &&
             ((static_cast<std::uint8_t>(b[b.size() - 2]) & 0x80) != 0) == (v < 0))
        b.pop_back();
      bigInt(b);
    }
  }

  void bigInt(const std::string& b) {
    if (b.size() < 256) {
      byte(0x8a);
      le(b.size(), 1);
    } else {
      if (b.size() > INT32_MAX) throw Error("an int of more than 2^31 bytes cannot be pickled");
      byte(0x8b);
      le(b.size(), 4);
    }
    out.pickle += b;
  }

  void real(double d) {
    std::uint64_t bits;
    std::memcpy(&bits, &d, sizeof bits);
    byte('G');
    for (int i = 7; i >= 0; --i) byte(static_cast<int>((bits >> (8 * i)) & 0xff));  // big-endian
  }

  void unicode(const std::string& s) {
    if (s.size() > UINT32_MAX) throw Error("a str of more than 4 GiB cannot be pickled at protocol 2");
    if (!Utf8::valid(s))
      throw Error("a str that is not valid UTF-8 cannot be pickled (Python could not load it)");
    byte('X');
    le(s.size(), 4);
    out.pickle += s;
  }

  // Protocol 2 has no bytes opcode: CPython writes bytes() or _codecs.encode(text, 'latin1').
  void bytes(const std::string& raw) {
    if (raw.empty()) {
      global("__builtin__", "bytes");
      byte(')');
    } else {
      global("_codecs", "encode");
      unicode(utf8FromLatin1(raw));
      unicode("latin1");
      byte(0x86);
    }
    byte('R');
  }

  void global(const std::string& module, const std::string& name) {
    const std::string key = module + "\n" + name + "\n";
    const auto it = memo_.find(key);
    if (it != memo_.end()) {
      get(it->second);
      return;
    }
    byte('c');
    out.pickle += key;
    const std::uint32_t slot = next_memo_++;
    memo_.emplace(key, slot);
    if (slot < 256) {
      byte('q');
      le(slot, 1);
    } else {
      byte('r');
      le(slot, 4);
    }
  }

  void get(std::uint32_t slot) {
    if (slot < 256) {
      byte('h');
      le(slot, 1);
    } else {
      byte('j');
      le(slot, 4);
    }
  }

  void tuple(const std::vector<PyValue>& items) {
    if (items.empty()) return byte(')');
    if (items.size() > 3) byte('(');
    for (const auto& i : items) value(i);
    byte(items.size() == 1 ? 0x85 : items.size() == 2 ? 0x86 : items.size() == 3 ? 0x87 : 't');
  }

  void list(const std::vector<PyValue>& items) {
    byte(']');
    for (std::size_t i = 0; i < items.size(); i += kBatch) {
      const std::size_t n = std::min(kBatch, items.size() - i);
      if (n == 1) {
        value(items[i]);
        byte('a');
        continue;
      }
      byte('(');
      for (std::size_t j = i; j < i + n; ++j) value(items[j]);
      byte('e');
    }
  }

  void dictItems(const std::vector<std::pair<PyValue, PyValue>>& items) {
    for (std::size_t i = 0; i < items.size(); i += kBatch) {
      const std::size_t n = std::min(kBatch, items.size() - i);
      if (n == 1) {
        value(items[i].first);
        value(items[i].second);
        byte('s');
        continue;
      }
      byte('(');
      for (std::size_t j = i; j < i + n; ++j) {
        value(items[j].first);
        value(items[j].second);
      }
      byte('u');
    }
  }

  void emptyOrderedDict() {
    global("collections", "OrderedDict");
    byte(')');
    byte('R');
  }

  void dict(const PyValue::Dict& d) {
    if (!d.ordered) {
      if (!d.attributes.empty()) throw Error("a plain dict cannot carry attributes; make it an OrderedDict");
      byte('}');
      dictItems(d.items);
      return;
    }
    emptyOrderedDict();
    dictItems(d.items);
    if (d.attributes.empty()) return;
    std::vector<std::pair<PyValue, PyValue>> state;
    for (const auto& [name, v] : d.attributes) state.emplace_back(PyValue::string(name), v);
    byte('}');
    dictItems(state);
    byte('b');
  }

  const Pickler::Storage& storageOf(const at::Tensor& t) {
    const c10::StorageImpl* impl = t.storage().unsafeGetStorageImpl();
    const auto it = storage_index_.find(impl);
    if (it != storage_index_.end()) {
      const Pickler::Storage& s = out.storages[it->second];
      if (s.dtype != t.scalar_type())
        throw Error("two tensors view one storage with different dtypes (" +
                    StorageTypes::dtypeName(s.dtype) + ", " + StorageTypes::dtypeName(t.scalar_type()) +
                    "): a checkpoint cannot hold that");
      return s;
    }
    Pickler::Storage s;
    s.key = std::to_string(out.storages.size());
    s.data = t.storage();
    s.dtype = t.scalar_type();
    const std::size_t item = t.element_size();
    if (s.data.nbytes() % item != 0) throw Error("a storage's size is not a multiple of its element size");
    s.numel = static_cast<std::int64_t>(s.data.nbytes() / item);
    storage_index_.emplace(impl, out.storages.size());
    out.storages.push_back(std::move(s));
    return out.storages.back();
  }

  void intTuple(at::IntArrayRef v) {
    std::vector<PyValue> items;
    for (std::int64_t x : v) items.push_back(PyValue::integer(x));
    tuple(items);
  }

  // _rebuild_tensor_v2(('storage', torch.FloatStorage, key, 'cpu', numel), offset, size, stride,
  // requires_grad, OrderedDict())
  void tensor(at::Tensor t) {
    if (!t.defined()) throw Error("an undefined tensor cannot be pickled");
    if (t.layout() != at::kStrided || t.is_quantized())
      throw Error("only dense (strided, unquantized) tensors can be pickled");
    if (!t.device().is_cpu()) t = t.cpu();
    if (t.is_conj() || t.is_neg()) t = t.resolve_conj().resolve_neg();
    const std::string type_name = StorageTypes::storageName(t.scalar_type());
    const Pickler::Storage s = storageOf(t);  // a copy: later storages may move the vector
    global("torch._utils", "_rebuild_tensor_v2");
    byte('(');
    byte('(');
    unicode("storage");
    global("torch", type_name);
    unicode(s.key);
    unicode("cpu");
    integer(s.numel);
    byte('t');
    byte('Q');
    integer(t.storage_offset());
    intTuple(t.sizes());
    intTuple(t.strides());
    byte(t.requires_grad() ? 0x88 : 0x89);
    emptyOrderedDict();
    byte('t');
    byte('R');
  }

  std::unordered_map<std::string, std::uint32_t> memo_;
  std::uint32_t next_memo_ = 0;
  std::unordered_map<const c10::StorageImpl*, std::size_t> storage_index_;
};

}  // namespace

Pickler::Output Pickler::pickle(const PyValue& root) {
  Writer w;
  w.out.pickle = "\x80\x02";  // PROTO 2
  w.value(root);
  w.out.pickle += '.';
  return std::move(w.out);
}

}  // namespace lcpr
