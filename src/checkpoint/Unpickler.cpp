#include "checkpoint/Unpickler.hpp"

#include <charconv>
#include <cstring>
#include <unordered_map>

#include "checkpoint/PickleGraph.hpp"
#include "checkpoint/StorageTypes.hpp"
#include "core/Error.hpp"
#include "core/Utf8.hpp"

namespace lcpr {
namespace {

using Id = PickleGraph::Id;
using Kind = PickleGraph::Kind;
using Global = PickleGraph::Global;

// The pickle opcodes (CPython Lib/pickle.py; pickletools documents each).
// clang-format off
namespace op {
constexpr std::uint8_t MARK = '(', STOP = '.', POP = '0', POP_MARK = '1', DUP = '2', FLOAT = 'F', INT = 'I',
                       BININT = 'J', BININT1 = 'K', LONG = 'L', BININT2 = 'M', NONE = 'N', PERSID = 'P',
                       BINPERSID = 'Q', REDUCE = 'R', STRING = 'S', BINSTRING = 'T', SHORT_BINSTRING = 'U',
                       UNICODE = 'V', BINUNICODE = 'X', APPEND = 'a', BUILD = 'b', GLOBAL = 'c', DICT = 'd',
                       EMPTY_DICT = '}', APPENDS = 'e', GET = 'g', BINGET = 'h', INST = 'i', LONG_BINGET = 'j',
                       LIST = 'l', EMPTY_LIST = ']', OBJ = 'o', PUT = 'p', BINPUT = 'q', LONG_BINPUT = 'r',
                       SETITEM = 's', TUPLE = 't', EMPTY_TUPLE = ')', SETITEMS = 'u', BINFLOAT = 'G',
                       // protocol 2
                       PROTO = 0x80, NEWOBJ = 0x81, EXT1 = 0x82, EXT2 = 0x83, EXT4 = 0x84, TUPLE1 = 0x85,
                       TUPLE2 = 0x86, TUPLE3 = 0x87, NEWTRUE = 0x88, NEWFALSE = 0x89, LONG1 = 0x8a, LONG4 = 0x8b,
                       // protocol 3
                       BINBYTES = 'B', SHORT_BINBYTES = 'C',
                       // protocol 4
                       SHORT_BINUNICODE = 0x8c, BINUNICODE8 = 0x8d, BINBYTES8 = 0x8e, EMPTY_SET = 0x8f,
                       ADDITEMS = 0x90, FROZENSET = 0x91, NEWOBJ_EX = 0x92, STACK_GLOBAL = 0x93, MEMOIZE = 0x94,
                       FRAME = 0x95,
                       // protocol 5
                       BYTEARRAY8 = 0x96, NEXT_BUFFER = 0x97, READONLY_BUFFER = 0x98;
}  // namespace op
// clang-format on

struct AllowedGlobal {
  const char* module;
  const char* name;
  Global kind;
};

// The allow-list. Each entry is interpreted by Unpickler::Impl::call, never imported or called.
constexpr AllowedGlobal kAllowed[] = {
    {"collections", "OrderedDict", Global::OrderedDict},
    {"torch._utils", "_rebuild_tensor_v2", Global::RebuildTensorV2},
    {"torch._utils", "_rebuild_tensor", Global::RebuildTensor},
    {"torch._utils", "_rebuild_parameter", Global::RebuildParameter},
    {"torch._utils", "_rebuild_parameter_with_state", Global::RebuildParameterWithState},
    {"torch", "Size", Global::TorchSize},
    {"_codecs", "encode", Global::CodecsEncode},     // bytes at protocol <= 2: encode(str, 'latin1')
    {"__builtin__", "bytes", Global::BuiltinBytes},  // b'' at protocol <= 2: bytes()
    {"builtins", "bytes", Global::BuiltinBytes},
    // LibTorch's torch::pickle_save: typed lists and a type tag on dicts (identity functions).
    {"torch.jit._pickle", "build_intlist", Global::JitBuildList},
    {"torch.jit._pickle", "build_doublelist", Global::JitBuildList},
    {"torch.jit._pickle", "build_boollist", Global::JitBuildList},
    {"torch.jit._pickle", "build_tensorlist", Global::JitBuildList},
    {"torch.jit._pickle", "restore_type_tag", Global::JitRestoreTypeTag},
};

// Two's complement little-endian bytes -> int64 if it fits.
bool fitsInt64(const std::string& le, std::int64_t* out) {
  std::size_t n = le.size();
  const bool negative = n > 0 && (static_cast<std::uint8_t>(le[n - 1]) & 0x80);
  const char fill = negative ? '\xff' : '\0';
  while (n > 8 && le[n - 1] == fill && ((static_cast<std::uint8_t>(le[n - 2]) & 0x80) != 0) == negative) --n;
  if (n > 8) return false;
  std::uint64_t u = negative ? ~std::uint64_t{0} : 0;
  for (std::size_t i = 0; i < n; ++i) {
    u &= ~(std::uint64_t{0xff} << (8 * i));
    u |= std::uint64_t{static_cast<std::uint8_t>(le[i])} << (8 * i);
  }
  std::memcpy(out, &u, sizeof u);
  return true;
}

// Python's str.encode('latin1'): every code point must be < 256.
std::string latin1FromUtf8(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<std::uint8_t>(s[i]);
    if (c < 0x80) {
      out += static_cast<char>(c);
      ++i;
    } else if (c >= 0xc2 && c <= 0xc3 && i + 1 < s.size() &&
               (static_cast<std::uint8_t>(s[i + 1]) & 0xc0) == 0x80) {
      out += static_cast<char>(((c & 0x1f) << 6) | (static_cast<std::uint8_t>(s[i + 1]) & 0x3f));
      i += 2;
    } else {
      throw Error("_codecs.encode: the text is not latin-1");
    }
  }
  return out;
}

}  // namespace

class Unpickler::Impl {
 public:
  Impl(const std::uint8_t* data, std::size_t size, std::string source, UnpickleLimits limits)
      : data_(data), size_(size), source_(std::move(source)), limits_(limits), g_(limits_) {}

  std::size_t parse();
  PyValue build(const StorageLoader& loader);
  const std::vector<StorageRef>& storages() const { return storages_; }

 private:
  // Reading the stream: every read is bounds-checked.
  const std::uint8_t* take(std::size_t n);
  std::uint64_t readLe(std::size_t n);
  std::string readString(std::size_t n);
  std::string readText(std::size_t n);
  std::string readLine();
  std::size_t readLength(std::size_t width);

  // The stack and the memo.
  void push(Id id);
  Id pop();
  Id top();
  std::vector<Id> popMark();
  void memoPut(std::uint64_t index);
  void memoGet(std::uint64_t index);

  bool stepScalar(std::uint8_t code);
  bool stepContainer(std::uint8_t code);
  bool stepMemo(std::uint8_t code);
  bool stepObject(std::uint8_t code);
  void pushLong(std::string le);
  void pushTextInt(const std::string& line, bool allow_bool);
  void global(const std::string& module, const std::string& name);
  void setItems(Id dict, const std::vector<Id>& kv);
  void build(Id target, Id state);
  void persistentLoad(Id pid);
  Id call(Id callable, Id args);
  Id rebuildTensor(const std::vector<Id>& a, Global kind);
  std::vector<std::int64_t> intTuple(Id id, const char* what);
  [[noreturn]] void unsupported(std::uint8_t code);

  const std::uint8_t* data_;
  std::size_t size_;
  std::string source_;
  UnpickleLimits limits_;
  PickleGraph g_;
  std::size_t pos_ = 0;
  std::vector<Id> stack_;
  std::vector<std::size_t> marks_;
  std::unordered_map<std::uint64_t, Id> memo_;
  std::vector<StorageRef> storages_;
  std::unordered_map<std::string, std::uint32_t> storage_index_;
  bool parsed_ = false;
  Id root_ = 0;
};

const std::uint8_t* Unpickler::Impl::take(std::size_t n) {
  if (n > size_ - pos_)
    throw Error("truncated: needs " + std::to_string(n) + " more bytes, " + std::to_string(size_ - pos_) +
                " left");
  const std::uint8_t* p = data_ + pos_;
  pos_ += n;
  return p;
}

std::uint64_t Unpickler::Impl::readLe(std::size_t n) {
  const std::uint8_t* p = take(n);
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= std::uint64_t{p[i]} << (8 * i);
  return v;
}

std::size_t Unpickler::Impl::readLength(std::size_t width) {
  const std::uint64_t n = readLe(width);
  if (n > size_ - pos_)
    throw Error("declared length " + std::to_string(n) + " exceeds the " + std::to_string(size_ - pos_) +
                " bytes left");
  return static_cast<std::size_t>(n);
}

std::string Unpickler::Impl::readString(std::size_t n) {
  const std::uint8_t* p = take(n);
  return std::string(reinterpret_cast<const char*>(p), n);
}

std::string Unpickler::Impl::readText(std::size_t n) {
  std::string s = readString(n);
  if (!Utf8::valid(s)) throw Error("a str that is not valid UTF-8");
  return s;
}

std::string Unpickler::Impl::readLine() {
  const void* nl = std::memchr(data_ + pos_, '\n', size_ - pos_);
  if (!nl) throw Error("truncated: a text argument has no end of line");
  const std::size_t n = static_cast<const std::uint8_t*>(nl) - (data_ + pos_);
  std::string line = readString(n);
  ++pos_;
  return line;
}

void Unpickler::Impl::push(Id id) {
  if (stack_.size() + marks_.size() >= limits_.max_stack)
    throw Error("the pickle stack exceeds " + std::to_string(limits_.max_stack) + " entries (limit)");
  stack_.push_back(id);
}

Id Unpickler::Impl::pop() {
  if (stack_.empty() || (!marks_.empty() && marks_.back() == stack_.size()))
    throw Error("stack underflow (an opcode needs an argument that is not there)");
  const Id id = stack_.back();
  stack_.pop_back();
  return id;
}

Id Unpickler::Impl::top() {
  if (stack_.empty() || (!marks_.empty() && marks_.back() == stack_.size())) throw Error("stack underflow");
  return stack_.back();
}

std::vector<Id> Unpickler::Impl::popMark() {
  if (marks_.empty()) throw Error("no MARK on the stack");
  const std::size_t m = marks_.back();
  marks_.pop_back();
  std::vector<Id> items(stack_.begin() + static_cast<std::ptrdiff_t>(m), stack_.end());
  stack_.resize(m);
  return items;
}

void Unpickler::Impl::memoPut(std::uint64_t index) {
  const Id v = top();
  auto it = memo_.find(index);
  if (it != memo_.end()) {
    it->second = v;
    return;
  }
  if (memo_.size() >= limits_.max_memo)
    throw Error("more than " + std::to_string(limits_.max_memo) + " memo entries (limit)");
  memo_.emplace(index, v);
}

void Unpickler::Impl::memoGet(std::uint64_t index) {
  auto it = memo_.find(index);
  if (it == memo_.end()) throw Error("memo entry " + std::to_string(index) + " is read before it is written");
  push(it->second);
}

void Unpickler::Impl::pushLong(std::string le) {
  std::int64_t v;
  if (fitsInt64(le, &v))
    push(g_.integer(v));
  else
    push(g_.bigInt(std::move(le)));
}

void Unpickler::Impl::pushTextInt(const std::string& line, bool allow_bool) {
  if (allow_bool && line == "01") return push(g_.boolean(true));
  if (allow_bool && line == "00") return push(g_.boolean(false));
  std::string digits = line;
  if (!digits.empty() && digits.back() == 'L') digits.pop_back();
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (ec != std::errc() || end != digits.data() + digits.size() || digits.empty())
    throw Error("text integer '" + line.substr(0, 40) + "' is not an int64");
  push(g_.integer(v));
}

bool Unpickler::Impl::stepScalar(std::uint8_t code) {
  switch (code) {
    case op::NONE:
      push(g_.none());
      return true;
    case op::NEWTRUE:
      push(g_.boolean(true));
      return true;
    case op::NEWFALSE:
      push(g_.boolean(false));
      return true;
    case op::BININT1:
      push(g_.integer(static_cast<std::int64_t>(readLe(1))));
      return true;
    case op::BININT2:
      push(g_.integer(static_cast<std::int64_t>(readLe(2))));
      return true;
    case op::BININT:
      push(g_.integer(static_cast<std::int32_t>(static_cast<std::uint32_t>(readLe(4)))));
      return true;
    case op::LONG1:
      pushLong(readString(readLength(1)));
      return true;
    case op::LONG4:
      pushLong(readString(readLength(4)));
      return true;
    case op::INT:
      pushTextInt(readLine(), true);
      return true;
    case op::LONG:
      pushTextInt(readLine(), false);
      return true;
    case op::BINFLOAT: {
      const std::uint8_t* p = take(8);
      std::uint64_t bits = 0;
      for (int i = 0; i < 8; ++i) bits = (bits << 8) | p[i];  // big-endian
      double d;
      std::memcpy(&d, &bits, sizeof d);
      push(g_.real(d));
      return true;
    }
    case op::FLOAT: {
      const std::string line = readLine();
      double d = 0;
      const auto [end, ec] = std::from_chars(line.data(), line.data() + line.size(), d);
      if (ec != std::errc() || end != line.data() + line.size()) throw Error("text float is not a number");
      push(g_.real(d));
      return true;
    }
    case op::SHORT_BINUNICODE:
      push(g_.str(readText(readLength(1))));
      return true;
    case op::BINUNICODE:
      push(g_.str(readText(readLength(4))));
      return true;
    case op::BINUNICODE8:
      push(g_.str(readText(readLength(8))));
      return true;
    // Python 2 str: torch.load decodes it as text.
    case op::SHORT_BINSTRING:
      push(g_.str(readText(readLength(1))));
      return true;
    case op::BINSTRING:
      push(g_.str(readText(readLength(4))));
      return true;
    case op::SHORT_BINBYTES:
      push(g_.bytes(readString(readLength(1))));
      return true;
    case op::BINBYTES:
      push(g_.bytes(readString(readLength(4))));
      return true;
    case op::BINBYTES8:
      push(g_.bytes(readString(readLength(8))));
      return true;
    default:
      return false;
  }
}

void Unpickler::Impl::setItems(Id dict, const std::vector<Id>& kv) {
  if (kv.size() % 2 != 0) throw Error("SETITEMS with an odd number of items");
  for (std::size_t i = 0; i < kv.size(); i += 2) g_.setItem(dict, kv[i], kv[i + 1]);
}

bool Unpickler::Impl::stepContainer(std::uint8_t code) {
  switch (code) {
    case op::MARK:
      if (stack_.size() + marks_.size() >= limits_.max_stack) throw Error("too many MARKs (limit)");
      marks_.push_back(stack_.size());
      return true;
    case op::POP:
      pop();
      return true;
    case op::POP_MARK:
      popMark();
      return true;
    case op::DUP:
      push(top());
      return true;
    case op::EMPTY_TUPLE:
      push(g_.tuple({}));
      return true;
    case op::TUPLE1: {
      const Id a = pop();
      push(g_.tuple({a}));
      return true;
    }
    case op::TUPLE2: {
      const Id b = pop(), a = pop();
      push(g_.tuple({a, b}));
      return true;
    }
    case op::TUPLE3: {
      const Id c = pop(), b = pop(), a = pop();
      push(g_.tuple({a, b, c}));
      return true;
    }
    case op::TUPLE:
      push(g_.tuple(popMark()));
      return true;
    case op::EMPTY_LIST:
      push(g_.list());
      return true;
    case op::LIST: {
      const std::vector<Id> items = popMark();
      const Id l = g_.list();
      for (Id i : items) g_.append(l, i);
      push(l);
      return true;
    }
    case op::APPEND: {
      const Id item = pop();
      g_.append(top(), item);
      return true;
    }
    case op::APPENDS: {
      const std::vector<Id> items = popMark();
      const Id l = top();
      for (Id i : items) g_.append(l, i);
      return true;
    }
    case op::EMPTY_DICT:
      push(g_.dict(false));
      return true;
    case op::DICT: {
      const std::vector<Id> kv = popMark();
      const Id d = g_.dict(false);
      setItems(d, kv);
      push(d);
      return true;
    }
    case op::SETITEM: {
      const Id v = pop(), k = pop();
      g_.setItem(top(), k, v);
      return true;
    }
    case op::SETITEMS: {
      const std::vector<Id> kv = popMark();
      setItems(top(), kv);
      return true;
    }
    default:
      return false;
  }
}

bool Unpickler::Impl::stepMemo(std::uint8_t code) {
  switch (code) {
    case op::BINPUT:
      memoPut(readLe(1));
      return true;
    case op::LONG_BINPUT:
      memoPut(readLe(4));
      return true;
    case op::MEMOIZE:
      memoPut(memo_.size());
      return true;
    case op::BINGET:
      memoGet(readLe(1));
      return true;
    case op::LONG_BINGET:
      memoGet(readLe(4));
      return true;
    case op::PUT:
    case op::GET: {
      const std::string line = readLine();
      std::uint64_t index = 0;
      const auto [end, ec] = std::from_chars(line.data(), line.data() + line.size(), index);
      if (ec != std::errc() || end != line.data() + line.size())
        throw Error("text memo index is not a number");
      if (code == op::PUT)
        memoPut(index);
      else
        memoGet(index);
      return true;
    }
    default:
      return false;
  }
}

void Unpickler::Impl::global(const std::string& module, const std::string& name) {
  for (const AllowedGlobal& a : kAllowed)
    if (module == a.module && name == a.name)
      return push(g_.global(a.kind, c10::ScalarType::Float, module + "." + name));
  if (module == "torch")
    if (auto dtype = StorageTypes::fromStorageName(name))
      return push(g_.global(Global::StorageType, *dtype, module + "." + name));
  std::string hint;
  if (module.rfind("__torch__", 0) == 0)
    hint = " (a TorchScript archive from torch.jit.save? save a state_dict() with torch.save)";
  else if (module.rfind("numpy", 0) == 0)
    hint = " (numpy objects are not loaded: store plain Python numbers)";
  throw Error("global '" + module + "." + name + "' is not on the allow-list of a checkpoint reader" + hint +
              "; refusing to load it (nothing was executed)");
}

std::vector<std::int64_t> Unpickler::Impl::intTuple(Id id, const char* what) {
  if (g_.kind(id) != Kind::Tuple && g_.kind(id) != Kind::List)
    throw Error(std::string("tensor ") + what + " is a " + g_.describe(id) + ", not a tuple");
  const auto& items = g_.items(id);
  if (items.size() > limits_.max_tensor_dims)
    throw Error(std::string("tensor has ") + std::to_string(items.size()) + " dimensions (limit " +
                std::to_string(limits_.max_tensor_dims) + ")");
  std::vector<std::int64_t> out;
  for (Id i : items) {
    const std::int64_t v = g_.intValue(i);
    if (v < 0) throw Error(std::string("tensor ") + what + " has a negative entry " + std::to_string(v));
    out.push_back(v);
  }
  return out;
}

// torch._utils._rebuild_tensor_v2(storage, storage_offset, size, stride, requires_grad,
// backward_hooks[, metadata]) and _rebuild_tensor(storage, storage_offset, size, stride): checks
// that the view lies inside the storage (as Tensor.set_ would) before anything is loaded.
Id Unpickler::Impl::rebuildTensor(const std::vector<Id>& a, Global kind) {
  const bool v2 = kind == Global::RebuildTensorV2;
  if (v2 ? (a.size() != 6 && a.size() != 7) : a.size() != 4)
    throw Error(std::string(v2 ? "_rebuild_tensor_v2" : "_rebuild_tensor") + " with " +
                std::to_string(a.size()) + " arguments");
  if (g_.kind(a[0]) != Kind::Storage)
    throw Error("tensor storage is a " + g_.describe(a[0]) + ", not a storage");
  PickleGraph::TensorSpec spec;
  spec.storage = a[0];
  spec.offset = g_.intValue(a[1]);
  spec.sizes = intTuple(a[2], "size");
  spec.strides = intTuple(a[3], "stride");
  if (v2) spec.requires_grad = g_.intValue(a[4]) != 0;
  if (spec.offset < 0) throw Error("negative storage offset");
  if (spec.sizes.size() != spec.strides.size())
    throw Error("tensor size has " + std::to_string(spec.sizes.size()) + " dims but stride " +
                std::to_string(spec.strides.size()));
  const std::int64_t numel = g_.storageView(a[0]).numel;
  std::int64_t last = spec.offset;  // index of the last element the view touches
  bool empty = false;
  for (std::size_t d = 0; d < spec.sizes.size(); ++d) {
    if (spec.sizes[d] == 0) empty = true;
    std::int64_t span;
    if (__builtin_mul_overflow(spec.sizes[d] > 0 ? spec.sizes[d] - 1 : 0, spec.strides[d], &span) ||
        __builtin_add_overflow(last, span, &last))
      throw Error("tensor size/stride overflows");
  }
  std::int64_t count = 1;
  for (std::int64_t s : spec.sizes)
    if (__builtin_mul_overflow(count, s, &count)) throw Error("tensor element count overflows");
  if (empty ? spec.offset > numel : last >= numel)
    throw Error("storage of " + std::to_string(numel) +
                " elements is too short for a tensor view of offset " + std::to_string(spec.offset) +
                " reaching element " + std::to_string(last));
  return g_.tensor(std::move(spec));
}

Id Unpickler::Impl::call(Id callable, Id args) {
  if (g_.kind(callable) != Kind::Global)
    throw Error("REDUCE on a " + g_.describe(callable) + " (only allow-listed globals can be called)");
  if (g_.kind(args) != Kind::Tuple)
    throw Error("REDUCE arguments are a " + g_.describe(args) + ", not a tuple");
  const std::vector<Id> a = g_.items(args);
  const std::string& name = g_.text(callable);
  switch (g_.globalKind(callable)) {
    case Global::OrderedDict: {
      const Id d = g_.dict(true);
      if (a.size() == 1) {  // OrderedDict([(k, v), ...])
        for (Id pair : g_.items(a[0])) {
          const auto& kv = g_.items(pair);
          if (kv.size() != 2) throw Error("OrderedDict item is not a (key, value) pair");
          g_.setItem(d, kv[0], kv[1]);
        }
      } else if (!a.empty()) {
        throw Error("OrderedDict called with " + std::to_string(a.size()) + " arguments");
      }
      return d;
    }
    case Global::TorchSize:
      if (a.size() != 1) throw Error("torch.Size called with " + std::to_string(a.size()) + " arguments");
      return g_.tuple(g_.items(a[0]));
    case Global::CodecsEncode:
      if (a.size() != 2 || g_.kind(a[0]) != Kind::Str || g_.kind(a[1]) != Kind::Str ||
          (g_.text(a[1]) != "latin1" && g_.text(a[1]) != "latin-1"))
        throw Error("_codecs.encode is allowed only as encode(str, 'latin1')");
      return g_.bytes(latin1FromUtf8(g_.text(a[0])));
    case Global::BuiltinBytes:
      if (!a.empty()) throw Error("bytes() is allowed only without arguments");
      return g_.bytes("");
    case Global::JitBuildList:  // build_intlist([1, 2]) is [1, 2]
      if (a.size() != 1 || g_.kind(a[0]) != Kind::List) throw Error(name + " needs one list");
      return a[0];
    case Global::JitRestoreTypeTag:  // restore_type_tag(value, 'Dict[str, Tensor]') is value
      if (a.size() != 2 || g_.kind(a[1]) != Kind::Str) throw Error(name + " needs (value, type name)");
      return a[0];
    case Global::RebuildTensorV2:
    case Global::RebuildTensor:
      return rebuildTensor(a, g_.globalKind(callable));
    case Global::RebuildParameter:
    case Global::RebuildParameterWithState: {
      // (data, requires_grad, backward_hooks[, state]): the Python attributes in `state` have no
      // meaning in C++ and are dropped.
      const std::size_t want = g_.globalKind(callable) == Global::RebuildParameter ? 3 : 4;
      if (a.size() != want || g_.kind(a[0]) != Kind::Tensor)
        throw Error(name + " needs (tensor, requires_grad, hooks" + (want == 4 ? ", state)" : ")"));
      PickleGraph::TensorSpec spec = g_.tensorSpec(a[0]);
      spec.requires_grad = g_.intValue(a[1]) != 0;
      return g_.tensor(std::move(spec));
    }
    case Global::StorageType:
      break;
  }
  throw Error("global '" + name + "' cannot be called");
}

// ('storage', torch.<Type>Storage, key, location, numel[, view_metadata]): zip files have 5
// fields, legacy ones 6 (view_metadata = None or (view_key, offset, view_numel)).
void Unpickler::Impl::persistentLoad(Id pid) {
  if (g_.kind(pid) != Kind::Tuple) throw Error("persistent id is a " + g_.describe(pid) + ", not a tuple");
  const std::vector<Id> f = g_.items(pid);
  if (f.empty() || (g_.kind(f[0]) != Kind::Str && g_.kind(f[0]) != Kind::Bytes) || g_.text(f[0]) != "storage")
    throw Error("persistent id is not a ('storage', ...) tuple");
  if (f.size() != 5 && f.size() != 6)
    throw Error("storage persistent id with " + std::to_string(f.size()) + " fields");
  if (g_.kind(f[1]) != Kind::Global || g_.globalKind(f[1]) != Global::StorageType)
    throw Error("storage type is a " + g_.describe(f[1]) + ", not a torch storage type");
  StorageRef ref;
  ref.dtype = g_.globalDtype(f[1]);
  ref.key = g_.kind(f[2]) == Kind::Int ? std::to_string(g_.intValue(f[2])) : g_.text(f[2]);
  ref.location = g_.text(f[3]);
  ref.numel = g_.intValue(f[4]);
  if (ref.numel < 0) throw Error("storage '" + ref.key + "' has a negative size");
  auto [it, inserted] = storage_index_.emplace(ref.key, static_cast<std::uint32_t>(storages_.size()));
  if (inserted) storages_.push_back(ref);
  const StorageRef& known = storages_[it->second];
  if (known.dtype != ref.dtype || known.numel != ref.numel)
    throw Error("storage '" + ref.key + "' is declared twice with different types or sizes");
  PickleGraph::StorageView view{it->second, 0, ref.numel, ref.dtype};
  if (f.size() == 6 && g_.kind(f[5]) != Kind::None) {
    const auto& vm = g_.items(f[5]);
    if (vm.size() != 3) throw Error("storage view metadata is not (key, offset, size)");
    view.offset = g_.intValue(vm[1]);
    view.numel = g_.intValue(vm[2]);
    if (view.offset < 0 || view.numel < 0 || view.offset > ref.numel || view.numel > ref.numel - view.offset)
      throw Error("storage view outside storage '" + ref.key + "'");
  }
  push(g_.storage(view));
}

void Unpickler::Impl::build(Id target, Id state) {
  // OrderedDict's BUILD state is its __dict__ ({'_metadata': ...}), possibly as (dict, slots).
  if (g_.kind(state) == Kind::Tuple && g_.items(state).size() == 2) {
    const auto pair = g_.items(state);
    if (g_.kind(pair[1]) != Kind::None) throw Error("BUILD with slot state is not allowed");
    state = pair[0];
  }
  if (g_.kind(state) == Kind::None) return;
  if (g_.kind(state) != Kind::Dict) throw Error("BUILD state is a " + g_.describe(state) + ", not a dict");
  if (!g_.isOrderedDict(target))
    throw Error("BUILD (setting attributes) on a " + g_.describe(target) + " is not allowed");
  for (const auto& [k, v] : g_.dictItems(state)) {
    if (g_.kind(k) != Kind::Str) throw Error("BUILD attribute name is a " + g_.describe(k) + ", not a str");
    g_.setAttribute(target, g_.text(k), v);
  }
}

bool Unpickler::Impl::stepObject(std::uint8_t code) {
  switch (code) {
    case op::GLOBAL: {
      const std::string module = readLine();
      global(module, readLine());
      return true;
    }
    case op::STACK_GLOBAL: {
      const Id name = pop(), module = pop();
      if (g_.kind(name) != Kind::Str || g_.kind(module) != Kind::Str)
        throw Error("STACK_GLOBAL needs two str");
      global(g_.text(module), g_.text(name));
      return true;
    }
    case op::REDUCE: {
      const Id args = pop(), callable = pop();
      push(call(callable, args));
      return true;
    }
    case op::NEWOBJ: {
      const Id args = pop(), cls = pop();
      if (g_.kind(cls) != Kind::Global || g_.globalKind(cls) != Global::OrderedDict)
        throw Error("NEWOBJ of a " + g_.describe(cls) + " is not allowed");
      push(call(cls, args));
      return true;
    }
    case op::BUILD: {
      const Id state = pop();
      build(top(), state);
      return true;
    }
    case op::BINPERSID:
      persistentLoad(pop());
      return true;
    default:
      return false;
  }
}

[[noreturn]] void Unpickler::Impl::unsupported(std::uint8_t code) {
  const char* what = nullptr;
  switch (code) {
    case op::INST:
    case op::OBJ:
    case op::NEWOBJ_EX:
      what = "object construction";
      break;
    case op::EXT1:
    case op::EXT2:
    case op::EXT4:
      what = "an extension-registry global";
      break;
    case op::PERSID:
      what = "a text persistent id";
      break;
    case op::STRING:
    case op::UNICODE:
      what = "a protocol-0 text string";
      break;
    case op::EMPTY_SET:
    case op::ADDITEMS:
    case op::FROZENSET:
      what = "a set";
      break;
    case op::BYTEARRAY8:
    case op::NEXT_BUFFER:
    case op::READONLY_BUFFER:
      what = "an out-of-band buffer";
      break;
    default:
      break;
  }
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02x", code);
  throw Error(std::string("opcode ") + hex +
              (what ? std::string(" (") + what + ") is not allowed in a checkpoint"
                    : std::string(" is not a pickle opcode")));
}

std::size_t Unpickler::Impl::parse() {
  if (parsed_) return pos_;
  try {
    if (size_ == 0) throw Error("empty pickle");
    for (;;) {
      const std::uint8_t code = *take(1);
      if (code == op::STOP) {
        root_ = pop();
        break;
      }
      if (code == op::PROTO) {
        const std::uint64_t v = readLe(1);
        if (v > 5) throw Error("pickle protocol " + std::to_string(v) + " is newer than 5");
        continue;
      }
      if (code == op::FRAME) {  // protocol 4 framing: the length is only a read-ahead hint
        readLength(8);
        continue;
      }
      if (!stepScalar(code) && !stepContainer(code) && !stepMemo(code) && !stepObject(code))
        unsupported(code);
    }
  } catch (const Error& e) {
    throw Error::at(source_, "pickle offset " + std::to_string(pos_ == 0 ? 0 : pos_ - 1) + ": " + e.what());
  }
  parsed_ = true;
  return pos_;
}

// An error of the storage loader, which names the file itself: passed through unchanged.
struct LoaderError : Error {
  explicit LoaderError(const Error& e) : Error(e.what()) {}
};

PyValue Unpickler::Impl::build(const StorageLoader& loader) {
  if (!parsed_) parse();
  try {
    return g_.toValue(root_, [&](std::uint32_t r) {
      try {
        return loader(storages_.at(r));
      } catch (const Error& e) {
        throw LoaderError(e);
      }
    });
  } catch (const LoaderError&) {
    throw;
  } catch (const Error& e) {
    throw Error::at(source_, e.what());
  }
}

Unpickler::Unpickler(const std::uint8_t* data, std::size_t size, std::string source, UnpickleLimits limits)
    : impl_(std::make_unique<Impl>(data, size, std::move(source), limits)) {}
Unpickler::~Unpickler() = default;
std::size_t Unpickler::parse() {
  return impl_->parse();
}
const std::vector<Unpickler::StorageRef>& Unpickler::storages() const {
  return impl_->storages();
}
PyValue Unpickler::build(const StorageLoader& loader) {
  return impl_->build(loader);
}

PyValue Unpickler::load(const std::uint8_t* data, std::size_t size, const std::string& source,
                        const StorageLoader& loader, const UnpickleLimits& limits) {
  Unpickler u(data, size, source, limits);
  u.parse();
  return u.build(loader);
}

}  // namespace lcpr
