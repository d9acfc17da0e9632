#include "checkpoint/PyValue.hpp"

#include <cmath>
#include <cstdio>

#include "checkpoint/StorageTypes.hpp"
#include "core/Error.hpp"

namespace lcpr {
namespace {

[[noreturn]] void wrongType(const char* expected, const PyValue& got) {
  throw Error(std::string("expected ") + expected + ", got " + got.typeName());
}

std::string quoted(const std::string& s) {
  constexpr std::size_t kMax = 80;
  std::string out = "'";
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '\'' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (s.size() > kMax) out += "...";
  return out + "'";
}

// The integral value of a key if Python would hash it as that int (bool, int, integral float).
bool asIntegralKey(const PyValue& v, std::int64_t* out) {
  switch (v.type()) {
    case PyValue::Type::Bool:
    case PyValue::Type::Int:
      *out = v.asInt();
      return true;
    case PyValue::Type::Float: {
      const double f = v.asFloat();
      if (std::isfinite(f) && std::trunc(f) == f && std::fabs(f) < 9.2e18) {
        *out = static_cast<std::int64_t>(f);
        return true;
      }
      return false;
    }
    default:
      return false;
  }
}

}  // namespace

PyValue::PyValue() = default;

PyValue PyValue::boolean(bool v) {
  PyValue r;
  r.type_ = Type::Bool;
  r.int_ = v ? 1 : 0;
  return r;
}

PyValue PyValue::integer(std::int64_t v) {
  PyValue r;
  r.type_ = Type::Int;
  r.int_ = v;
  return r;
}

PyValue PyValue::bigInt(std::string le_twos_complement) {
  PyValue r;
  r.type_ = Type::BigInt;
  r.text_ = std::make_shared<const std::string>(std::move(le_twos_complement));
  return r;
}

PyValue PyValue::real(double v) {
  PyValue r;
  r.type_ = Type::Float;
  r.float_ = v;
  return r;
}

PyValue PyValue::string(std::string utf8) {
  PyValue r;
  r.type_ = Type::String;
  r.text_ = std::make_shared<const std::string>(std::move(utf8));
  return r;
}

PyValue PyValue::bytes(std::string raw) {
  PyValue r;
  r.type_ = Type::Bytes;
  r.text_ = std::make_shared<const std::string>(std::move(raw));
  return r;
}

PyValue PyValue::list(std::vector<PyValue> items) {
  PyValue r;
  r.type_ = Type::List;
  r.items_ = std::make_shared<const std::vector<PyValue>>(std::move(items));
  return r;
}

PyValue PyValue::tuple(std::vector<PyValue> items) {
  PyValue r = list(std::move(items));
  r.type_ = Type::Tuple;
  return r;
}

PyValue PyValue::dict(Dict d) {
  PyValue r;
  r.type_ = Type::Dict;
  r.dict_ = std::make_shared<const Dict>(std::move(d));
  return r;
}

PyValue PyValue::tensor(at::Tensor t) {
  PyValue r;
  r.type_ = Type::Tensor;
  r.tensor_ = std::move(t);
  return r;
}

std::string PyValue::typeName() const {
  switch (type_) {
    case Type::None:
      return "NoneType";
    case Type::Bool:
      return "bool";
    case Type::Int:
    case Type::BigInt:
      return "int";
    case Type::Float:
      return "float";
    case Type::String:
      return "str";
    case Type::Bytes:
      return "bytes";
    case Type::List:
      return "list";
    case Type::Tuple:
      return "tuple";
    case Type::Dict:
      return dict_->ordered ? "OrderedDict" : "dict";
    case Type::Tensor:
      return "Tensor";
  }
  return "?";
}

bool PyValue::asBool() const {
  if (type_ != Type::Bool) wrongType("bool", *this);
  return int_ != 0;
}

std::int64_t PyValue::asInt() const {
  if (type_ != Type::Int && type_ != Type::Bool) wrongType("int", *this);
  return int_;
}

double PyValue::asFloat() const {
  if (type_ == Type::Float) return float_;
  if (type_ == Type::Int || type_ == Type::Bool) return static_cast<double>(int_);
  wrongType("float", *this);
}

const std::string& PyValue::asString() const {
  if (type_ != Type::String) wrongType("str", *this);
  return *text_;
}

const std::string& PyValue::asBytes() const {
  if (type_ != Type::Bytes) wrongType("bytes", *this);
  return *text_;
}

const std::string& PyValue::bigIntBytes() const {
  if (type_ != Type::BigInt) wrongType("int", *this);
  return *text_;
}

const std::vector<PyValue>& PyValue::items() const {
  if (!isSequence()) wrongType("list or tuple", *this);
  return *items_;
}

const PyValue::Dict& PyValue::asDict() const {
  if (type_ != Type::Dict) wrongType("dict", *this);
  return *dict_;
}

const at::Tensor& PyValue::asTensor() const {
  if (type_ != Type::Tensor) wrongType("Tensor", *this);
  return tensor_;
}

const PyValue* PyValue::find(std::string_view key) const {
  return type_ == Type::Dict ? dict_->find(key) : nullptr;
}

const PyValue& PyValue::at(std::string_view key) const {
  const PyValue* v = asDict().find(key);
  if (!v) throw Error("no key '" + std::string(key) + "' in the " + typeName());
  return *v;
}

bool PyValue::keyEquals(const PyValue& other) const {
  std::int64_t a = 0, b = 0;
  const bool ai = asIntegralKey(*this, &a), bi = asIntegralKey(other, &b);
  if (ai || bi) return ai && bi && a == b;
  if (type_ != other.type_) return false;
  switch (type_) {
    case Type::None:
      return true;
    case Type::Float:
      return float_ == other.float_;
    case Type::String:
    case Type::Bytes:
    case Type::BigInt:
      return *text_ == *other.text_;
    case Type::Tuple: {
      if (items_->size() != other.items_->size()) return false;
      for (std::size_t i = 0; i < items_->size(); ++i)
        if (!(*items_)[i].keyEquals((*other.items_)[i])) return false;
      return true;
    }
    case Type::List:
      return items_ == other.items_;
    case Type::Dict:
      return dict_ == other.dict_;
    case Type::Tensor:
      return tensor_.is_same(other.tensor_);
    default:
      return false;
  }
}

std::string PyValue::repr() const {
  switch (type_) {
    case Type::None:
      return "None";
    case Type::Bool:
      return int_ ? "True" : "False";
    case Type::Int:
      return std::to_string(int_);
    case Type::BigInt:
      return "<int of " + std::to_string(text_->size()) + " bytes>";
    case Type::Float: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", float_);
      return buf;
    }
    case Type::String:
      return quoted(*text_);
    case Type::Bytes:
      return "b" + quoted(*text_);
    case Type::List:
    case Type::Tuple: {
      std::string out = type_ == Type::List ? "[" : "(";
      for (std::size_t i = 0; i < items_->size() && i < 8; ++i) out += (i ? ", " : "") + (*items_)[i].repr();
      if (items_->size() > 8) out += ", ... (" + std::to_string(items_->size()) + " items)";
      if (type_ == Type::Tuple && items_->size() == 1) out += ",";
      return out + (type_ == Type::List ? "]" : ")");
    }
    case Type::Dict:
      return typeName() + " of " + std::to_string(dict_->size()) + " entries";
    case Type::Tensor: {
      std::string out = "Tensor[" + StorageTypes::dtypeName(tensor_.scalar_type()) + ", [";
      for (std::int64_t d = 0; d < tensor_.dim(); ++d)
        out += (d ? ", " : "") + std::to_string(tensor_.size(d));
      return out + "]]";
    }
  }
  return "?";
}

void PyValue::Dict::set(PyValue key, PyValue value) {
  for (auto& kv : items)
    if (kv.first.keyEquals(key)) {
      kv.second = std::move(value);
      return;
    }
  items.emplace_back(std::move(key), std::move(value));
}

const PyValue* PyValue::Dict::find(const PyValue& key) const {
  for (const auto& kv : items)
    if (kv.first.keyEquals(key)) return &kv.second;
  return nullptr;
}

const PyValue* PyValue::Dict::find(std::string_view key) const {
  for (const auto& kv : items)
    if (kv.first.isString() && kv.first.asString() == key) return &kv.second;
  return nullptr;
}

const PyValue* PyValue::Dict::attribute(std::string_view name) const {
  for (const auto& kv : attributes)
    if (kv.first == name) return &kv.second;
  return nullptr;
}

}  // namespace lcpr
