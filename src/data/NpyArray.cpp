#include "data/NpyArray.hpp"

#include <cctype>
#include <cstring>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, ".npy data is copied as little-endian");

constexpr char kMagic[6] = {'\x93', 'N', 'U', 'M', 'P', 'Y'};
constexpr std::size_t kMaxHeader = 1 << 16;  // NumPy itself refuses headers over 10000 bytes by default

const char* descrOf(NpyDtype t) {
  switch (t) {
    case NpyDtype::Float32:
      return "<f4";
    case NpyDtype::Float64:
      return "<f8";
    case NpyDtype::Int64:
      return "<i8";
  }
  return "";
}

/// A strict parser for the Python dict literal NumPy writes:
/// {'descr': '<f4', 'fortran_order': False, 'shape': (3, 256), }
class HeaderParser {
 public:
  HeaderParser(const std::string& text, const std::string& name) : s_(text), name_(name) {}

  void parse(NpyArray& a) {
    bool have_descr = false, have_order = false, have_shape = false;
    expect('{');
    for (;;) {
      skipSpace();
      if (peek() == '}') break;
      const std::string key = quoted();
      expect(':');
      if (key == "descr") {
        const std::string d = quoted();
        if (d == "<f4")
          a.dtype = NpyDtype::Float32;
        else if (d == "<f8")
          a.dtype = NpyDtype::Float64;
        else if (d == "<i8")
          a.dtype = NpyDtype::Int64;
        else if (!d.empty() && d[0] == '>')
          fail("big-endian data ('" + d + "') is not supported");
        else
          fail("dtype '" + d + "' is not supported (float32, float64 or int64, little-endian)");
        have_descr = true;
      } else if (key == "fortran_order") {
        if (word() != "False") fail("Fortran-order arrays are not supported (save with C order)");
        have_order = true;
      } else if (key == "shape") {
        a.shape = tuple();
        have_shape = true;
      } else {
        fail("unexpected header key '" + key + "'");
      }
      skipSpace();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() != '}') fail("expected ',' or '}' in the header");
    }
    ++pos_;
    skipSpace();
    if (pos_ != s_.size()) fail("text after the header dict");
    if (!have_descr || !have_order || !have_shape) fail("header lacks descr, fortran_order or shape");
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw Error::at(name_, ".npy header: " + problem);
  }
  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  void skipSpace() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\n' || s_[pos_] == '\t')) ++pos_;
  }
  void expect(char c) {
    skipSpace();
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++pos_;
  }
  std::string quoted() {
    skipSpace();
    const char q = peek();
    if (q != '\'' && q != '"') fail("expected a quoted string");
    const std::size_t end = s_.find(q, pos_ + 1);
    if (end == std::string::npos) fail("unterminated string");
    std::string v = s_.substr(pos_ + 1, end - pos_ - 1);
    pos_ = end + 1;
    return v;
  }
  std::string word() {
    skipSpace();
    const std::size_t start = pos_;
    while (pos_ < s_.size() && std::isalpha(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    return s_.substr(start, pos_ - start);
  }
  std::vector<std::uint64_t> tuple() {
    expect('(');
    std::vector<std::uint64_t> dims;
    for (;;) {
      skipSpace();
      if (peek() == ')') break;
      if (!std::isdigit(static_cast<unsigned char>(peek())))
        fail("shape entries must be non-negative integers");
      std::uint64_t v = 0;
      while (std::isdigit(static_cast<unsigned char>(peek()))) {
        if (v > (~std::uint64_t{0} - 9) / 10) fail("shape entry too large");
        v = v * 10 + static_cast<std::uint64_t>(s_[pos_++] - '0');
      }
      if (dims.size() >= 32) fail("more than 32 dimensions");
      dims.push_back(v);
      skipSpace();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() != ')') fail("expected ',' or ')' in the shape");
    }
    ++pos_;
    return dims;
  }

  const std::string& s_;
  const std::string& name_;
  std::size_t pos_ = 0;
};

std::string headerText(NpyDtype dtype, const std::vector<std::uint64_t>& shape) {
  std::string t = std::string("{'descr': '") + descrOf(dtype) + "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < shape.size(); ++i) t += (i > 0 ? ", " : "") + std::to_string(shape[i]);
  if (shape.size() == 1) t += ",";  // Python's one-element tuple
  t += "), }";
  return t;
}

template <typename To>
std::vector<To> convert(const NpyArray& a) {
  std::vector<To> out(static_cast<std::size_t>(a.count()));
  for (std::size_t i = 0; i < out.size(); ++i) {
    switch (a.dtype) {
      case NpyDtype::Float32: {
        float v;
        std::memcpy(&v, a.data.data() + 4 * i, 4);
        out[i] = static_cast<To>(v);
        break;
      }
      case NpyDtype::Float64: {
        double v;
        std::memcpy(&v, a.data.data() + 8 * i, 8);
        out[i] = static_cast<To>(v);
        break;
      }
      case NpyDtype::Int64: {
        std::int64_t v;
        std::memcpy(&v, a.data.data() + 8 * i, 8);
        out[i] = static_cast<To>(v);
        break;
      }
    }
  }
  return out;
}

}  // namespace

std::uint64_t NpyArray::count() const {
  std::uint64_t n = 1;
  for (std::uint64_t d : shape) n *= d;
  return n;
}

std::size_t NpyArray::itemSize() const {
  return dtype == NpyDtype::Float32 ? 4 : 8;
}

std::vector<float> NpyArray::toFloat32() const {
  if (dtype == NpyDtype::Float32) {
    std::vector<float> v(static_cast<std::size_t>(count()));
    if (!v.empty()) std::memcpy(v.data(), data.data(), v.size() * sizeof(float));
    return v;
  }
  return convert<float>(*this);
}

std::vector<double> NpyArray::toFloat64() const {
  return convert<double>(*this);
}

std::vector<std::int64_t> NpyArray::toInt64() const {
  if (dtype != NpyDtype::Int64)
    throw Error::at(".npy array", "holds floating-point values where int64 is needed");
  return convert<std::int64_t>(*this);
}

NpyArray parseNpy(const std::uint8_t* bytes, std::size_t size, const std::string& name) {
  if (size < 10 || std::memcmp(bytes, kMagic, sizeof kMagic) != 0)
    throw Error::at(name, "not a .npy file (bad magic)");
  const int major = bytes[6];
  std::size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = static_cast<std::size_t>(bytes[8]) | (static_cast<std::size_t>(bytes[9]) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (size < 12) throw Error::at(name, "truncated .npy header");
    std::uint32_t len;
    std::memcpy(&len, bytes + 8, 4);
    header_len = len;
    header_start = 12;
  } else {
    throw Error::at(
        name, ".npy version " + std::to_string(major) + "." + std::to_string(bytes[7]) + " is not supported");
  }
  if (header_len > kMaxHeader)
    throw Error::at(name, ".npy header of " + std::to_string(header_len) + " bytes is absurd");
  if (header_len > size - header_start) throw Error::at(name, "truncated .npy header");
  const std::string text(reinterpret_cast<const char*>(bytes + header_start), header_len);
  NpyArray a;
  HeaderParser(text, name).parse(a);

  const std::size_t data_start = header_start + header_len;
  const std::uint64_t have = size - data_start;
  std::uint64_t want = a.itemSize();
  for (std::uint64_t d : a.shape) {
    if (d != 0 && want > ~std::uint64_t{0} / d) throw Error::at(name, ".npy shape overflows");
    want *= d;
  }
  if (want != have) {
    throw Error::at(name, ".npy shape needs " + std::to_string(want) + " data bytes, the file has " +
                              std::to_string(have) + (want > have ? " (truncated)" : ""));
  }
  a.data.assign(bytes + data_start, bytes + size);
  return a;
}

NpyArray readNpy(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = readFileBytes(path);
  return parseNpy(bytes.data(), bytes.size(), path.string());
}

std::vector<std::uint8_t> encodeNpy(NpyDtype dtype, const std::vector<std::uint64_t>& shape,
                                    const void* values) {
  std::string header = headerText(dtype, shape);
  // Pad with spaces and end with '\n' so the data starts on a multiple of 64 (NumPy's alignment).
  const bool v2 = header.size() + 11 > 65535;
  const std::size_t prefix = v2 ? 12 : 10;
  const std::size_t total = (prefix + header.size() + 1 + 63) / 64 * 64;
  header.append(total - prefix - header.size() - 1, ' ');
  header += '\n';
  std::vector<std::uint8_t> out(kMagic, kMagic + sizeof kMagic);
  out.push_back(v2 ? 2 : 1);
  out.push_back(0);
  const std::uint32_t len = static_cast<std::uint32_t>(header.size());
  out.push_back(static_cast<std::uint8_t>(len & 0xff));
  out.push_back(static_cast<std::uint8_t>((len >> 8) & 0xff));
  if (v2) {
    out.push_back(static_cast<std::uint8_t>((len >> 16) & 0xff));
    out.push_back(static_cast<std::uint8_t>((len >> 24) & 0xff));
  }
  out.insert(out.end(), header.begin(), header.end());
  NpyArray probe;
  probe.dtype = dtype;
  probe.shape = shape;
  const std::size_t bytes = static_cast<std::size_t>(probe.count()) * probe.itemSize();
  const auto* p = static_cast<const std::uint8_t*>(values);
  out.insert(out.end(), p, p + bytes);
  return out;
}

void writeNpy(const std::filesystem::path& path, NpyDtype dtype, const std::vector<std::uint64_t>& shape,
              const void* values) {
  const std::vector<std::uint8_t> bytes = encodeNpy(dtype, shape, values);
  writeFileAtomic(path, bytes.data(), bytes.size());
}

}  // namespace lcpr
