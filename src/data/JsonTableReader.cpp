#include "data/JsonTableReader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/Error.hpp"

namespace lcpr {
namespace {

using Json = nlohmann::json;

// Bounds that keep memory constant on a hostile table (the real tables have at most 15 fields a
// row and arrays of at most 3 x 3 numbers): fields beyond kMaxFields are an error, numbers beyond
// kMaxArrayNumbers are not kept (the field then fits no shape a getter asks for), and nesting
// deeper than kMaxDepth is an error (nlohmann's SAX parser itself is iterative).
constexpr std::size_t kMaxFields = 1024;
constexpr std::size_t kMaxArrayNumbers = 64;
constexpr int kMaxDepth = 1 << 16;
constexpr int kMaxCount = 1 << 30;  // element counts saturate here (never overflow an int)

// The file, read in 1 MiB chunks with read(2). nlohmann's FILE* adapter costs a locked fgetc
// per byte and its istream adapter a virtual call per byte; an iterator over our own buffer
// keeps the parser's inner loop to a compare and an increment.
class ChunkedFile {
 public:
  ChunkedFile(const std::filesystem::path& path, std::string name) : name_(std::move(name)) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) {
      const int e = errno;
      throw Error::at(
          name_, e == ENOENT ? "table file is missing" : std::string("cannot open: ") + std::strerror(e));
    }
    // A buffer no larger than the file (most tables are a few KiB), not zero-filled: 13 tables
    // of 1 MiB each were most of the time of loading a small dataset.
    struct stat st {};
    std::size_t n = kChunk;
    if (::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode) && static_cast<std::uint64_t>(st.st_size) < kChunk)
      n = std::max<std::size_t>(static_cast<std::size_t>(st.st_size) + 1, 4096);
    buf_.reset(new char[n]);
    size_ = n;
  }
  ~ChunkedFile() { ::close(fd_); }
  ChunkedFile(const ChunkedFile&) = delete;
  ChunkedFile& operator=(const ChunkedFile&) = delete;

  /// Refills the buffer; returns the number of bytes read, 0 at the end of the file.
  std::size_t fill() {
    for (;;) {
      const ssize_t n = ::read(fd_, buf_.get(), size_);
      if (n >= 0) return static_cast<std::size_t>(n);
      if (errno != EINTR) throw Error::at(name_, std::string("read failed: ") + std::strerror(errno));
    }
  }
  const char* data() const { return buf_.get(); }

 private:
  std::string name_;
  static constexpr std::size_t kChunk = 1 << 20;
  std::unique_ptr<char[]> buf_;
  std::size_t size_ = 0;
  int fd_ = -1;
};

// An input iterator over ChunkedFile; the default-constructed one is the end.
class ChunkIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  ChunkIterator() = default;
  explicit ChunkIterator(ChunkedFile* file) : file_(file) { refill(); }

  reference operator*() const { return *p_; }
  ChunkIterator& operator++() {
    if (++p_ == end_) refill();
    return *this;
  }
  bool operator==(const ChunkIterator& o) const { return p_ == o.p_; }
  bool operator!=(const ChunkIterator& o) const { return p_ != o.p_; }

 private:
  void refill() {
    const std::size_t n = file_->fill();
    p_ = n ? file_->data() : nullptr;
    end_ = n ? p_ + n : nullptr;
  }
  ChunkedFile* file_ = nullptr;
  const char* p_ = nullptr;
  const char* end_ = nullptr;
};

class TableSax {
 public:
  TableSax(std::string name, const JsonTableReader::RowCallback& on_row)
      : name_(std::move(name)), on_row_(on_row), row_(name_, 0) {}

  std::size_t rows() const { return rows_; }
  bool finished() const { return finished_; }

  bool null() { return scalar(JsonRow::Kind::Null); }
  bool boolean(bool v) {
    if (JsonRow::Field* f = scalarField(JsonRow::Kind::Bool)) f->boolean = v;
    return true;
  }
  bool number_integer(Json::number_integer_t v) { return integer(v); }
  bool number_unsigned(Json::number_unsigned_t v) {
    if (v <= static_cast<Json::number_unsigned_t>(INT64_MAX)) return integer(static_cast<std::int64_t>(v));
    return number(static_cast<double>(v));
  }
  bool number_float(Json::number_float_t v, const Json::string_t&) { return number(v); }
  bool string(Json::string_t& v) {
    if (JsonRow::Field* f = scalarField(JsonRow::Kind::String)) f->text = v;
    return true;
  }
  bool binary(Json::binary_t&) { return scalar(JsonRow::Kind::Null); }
  bool key(Json::string_t& k) {
    if (depth_ == 2) {
      if (row_.fieldCount() >= kMaxFields)
        throw Error::at(name_, "row " + std::to_string(rows_) + " has more than " +
                                   std::to_string(kMaxFields) + " fields");
      row_.addField(k);
    }
    return true;
  }
  bool start_object(std::size_t) {
    if (depth_ == 0) throw Error::at(name_, "the table must be a JSON array of rows, not an object");
    if (depth_ == 1) row_.reset(rows_);
    if (depth_ == 2) row_.lastField()->kind = JsonRow::Kind::Object;
    if (depth_ >= 3) {
      element(false);
      if (array_) array_->numeric = false;
    }
    deeper();
    return true;
  }
  bool end_object() {
    if (--depth_ == 1) {
      on_row_(row_);
      ++rows_;
    }
    return true;
  }
  bool start_array(std::size_t) {
    if (depth_ == 1) rowIsNotAnObject("an array");
    if (depth_ == 2) startArrayField();
    if (depth_ >= 3) element(true);
    deeper();
    return true;
  }
  bool end_array() {
    --depth_;
    if (depth_ == 0) finished_ = true;
    if (depth_ == 2) endArrayField();
    if (depth_ == 3 && array_) endInnerArray();
    return true;
  }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& ex) {
    throw Error::at(name_, JsonTableReader::malformedJson(position, ex.what()));
  }

 private:
  bool integer(std::int64_t v) {
    if (inArray()) return leafNumber(static_cast<double>(v));
    if (JsonRow::Field* f = scalarField(JsonRow::Kind::Integer)) {
      f->integer = v;
      f->number = static_cast<double>(v);
    }
    return true;
  }
  bool number(double v) {
    if (inArray()) return leafNumber(v);
    if (JsonRow::Field* f = scalarField(JsonRow::Kind::Float)) f->number = v;
    return true;
  }
  bool scalar(JsonRow::Kind kind) {
    scalarField(kind);
    return true;
  }
  // The field a scalar at the current depth belongs to, or null when it lies inside an array or
  // object value (then it is recorded as an array element or ignored).
  JsonRow::Field* scalarField(JsonRow::Kind kind) {
    if (depth_ == 0) throw Error::at(name_, "the table must be a JSON array of rows, not a single value");
    if (depth_ == 1) rowIsNotAnObject("a scalar");
    if (depth_ == 2) {
      JsonRow::Field* f = row_.lastField();
      f->kind = kind;
      return f;
    }
    element(false);
    if (array_) array_->numeric = false;
    return nullptr;
  }
  void deeper() {
    if (++depth_ > kMaxDepth)
      throw Error::at(name_, "row " + std::to_string(rows_) + " is nested deeper than " +
                                 std::to_string(kMaxDepth) + " levels");
  }
  [[noreturn]] void rowIsNotAnObject(const char* what) {
    throw Error::at(name_, "row " + std::to_string(rows_) + " is " + what + ", not an object");
  }
  bool inArray() const { return array_ != nullptr && depth_ >= 3; }
  bool leafNumber(double v) {
    element(false);
    if (array_->numbers.size() < kMaxArrayNumbers)
      array_->numbers.push_back(v);
    else
      array_->numeric = false;  // longer than any array the tables hold
    return true;
  }
  // Bookkeeping for one element of an array field: `depth_` is the depth it sits at.
  void element(bool is_array) {
    if (!array_) return;  // inside an object-valued field: ignored
    if (depth_ == 3) {
      if (array_->outer < kMaxCount) ++array_->outer;
      (is_array ? saw_arrays_ : saw_scalars_) = true;
      inner_count_ = 0;
    } else if (depth_ == 4) {
      if (inner_count_ < kMaxCount) ++inner_count_;
      if (is_array) array_->numeric = false;
    } else {
      array_->numeric = false;
    }
  }
  void startArrayField() {
    array_ = row_.lastField();
    array_->kind = JsonRow::Kind::Array;
    saw_arrays_ = saw_scalars_ = false;
    inner_len_ = -1;
  }
  void endInnerArray() {
    if (inner_len_ == -1)
      inner_len_ = inner_count_;
    else if (inner_len_ != inner_count_)
      inner_len_ = -2;
  }
  void endArrayField() {
    if (saw_arrays_ && saw_scalars_) array_->numeric = false;
    array_->inner = saw_arrays_ ? inner_len_ : -1;
    array_ = nullptr;
  }

  std::string name_;
  const JsonTableReader::RowCallback& on_row_;
  JsonRow row_;
  std::size_t rows_ = 0;
  int depth_ = 0;
  bool finished_ = false;
  JsonRow::Field* array_ = nullptr;  ///< the array-valued field being read
  bool saw_arrays_ = false, saw_scalars_ = false;
  int inner_count_ = 0, inner_len_ = -1;
};

}  // namespace

std::string JsonTableReader::malformedJson(std::size_t position, const std::string& what) {
  // nlohmann: "[json.exception.parse_error.101] parse error at line 3, column 5: syntax error ...".
  std::string where, why = what;
  const auto close = why.find("] ");
  if (close != std::string::npos) why = why.substr(close + 2);
  if (why.rfind("parse error ", 0) == 0) why = why.substr(12);
  if (why.rfind("at line ", 0) == 0) {
    const auto colon = why.find(": ");
    where = " (" + why.substr(3, colon - 3) + ")";
    why = colon == std::string::npos ? "" : why.substr(colon + 2);
  }
  const std::size_t offset = position > 0 ? position - 1 : 0;
  return "malformed JSON at byte offset " + std::to_string(offset) + where + ": " + why;
}

std::size_t JsonTableReader::forEachRow(const std::filesystem::path& path, const RowCallback& on_row,
                                        const std::string& display_name) {
  const std::string name = display_name.empty() ? path.string() : display_name;
  ChunkedFile file(path, name);
  TableSax sax(name, on_row);
  Json::sax_parse(ChunkIterator(&file), ChunkIterator(), &sax, Json::input_format_t::json, true, false);
  if (!sax.finished()) throw Error::at(name, "the table must be a JSON array of rows");
  return sax.rows();
}

std::size_t JsonTableReader::forEachRow(const std::uint8_t* data, std::size_t size, const RowCallback& on_row,
                                        const std::string& display_name) {
  TableSax sax(display_name, on_row);
  const char* begin = reinterpret_cast<const char*>(data);
  Json::sax_parse(begin, begin + size, &sax, Json::input_format_t::json, true, false);
  if (!sax.finished()) throw Error::at(display_name, "the table must be a JSON array of rows");
  return sax.rows();
}

}  // namespace lcpr
