#include "retrieval/PlaceDatabase.hpp"

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <string_view>
#include <unordered_set>

#include "core/Error.hpp"
#include "core/Utf8.hpp"
#include "data/BoundedJson.hpp"
#include "data/FileBytes.hpp"
#include "data/JsonFieldReader.hpp"
#include "retrieval/ByteReader.hpp"
#include "retrieval/ByteWriter.hpp"
#include "retrieval/PlaceIndexState.hpp"

// File format, version 1 (all little-endian):
//   header, 64 bytes:
//     0  magic "LCPRPLDB"          8  u32 version (1)         12 u32 header size (64)
//     16 u64 entries n             24 u32 dim                 28 u32 flags (0)
//     32 u64 token bytes           40 u64 JSON bytes          48 u64 index state bytes
//     56 u32 CRC-32 of the payload 60 u32 CRC-32 of bytes 0..59
//   payload, in order:
//     descriptors  n x dim float32        positions  n x 2 float64 (x, y metres)
//     timestamps   n int64 (us)           tokens     n x (u32 length, bytes)
//     settings     JSON text: {"format", "index": {factory and knobs}, "model": {...}}
//     index state  PlaceIndexState (lcpr's own, validated format; never faiss::read_index)
// The reader checks, in this order and before allocating anything: magic, version (before the
// header CRC, so a newer file says "version" rather than "corrupt"), header CRC, that the sizes
// add up to exactly the file's length (with overflow checks), the payload CRC; then it parses and
// validates every section.

namespace lcpr {
namespace {

constexpr char kMagic[8] = {'L', 'C', 'P', 'R', 'P', 'L', 'D', 'B'};
constexpr std::size_t kHeaderBytes = 64;
constexpr std::size_t kMaxTokenBytes = 4096;
constexpr int kMaxDim = 65536;

std::uint32_t crc32Of(const std::uint8_t* data, std::size_t size) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (size > 0) {
    const uInt chunk = static_cast<uInt>(std::min<std::size_t>(size, 1u << 30));
    crc = crc32(crc, data, chunk);
    data += chunk;
    size -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

/// a * b + c ... without overflow, or an error.
std::uint64_t mulChecked(std::uint64_t a, std::uint64_t b, const std::string& where) {
  std::uint64_t r;
  if (__builtin_mul_overflow(a, b, &r)) throw Error::at(where, "declared sizes overflow (forged header?)");
  return r;
}
std::uint64_t addChecked(std::uint64_t a, std::uint64_t b, const std::string& where) {
  std::uint64_t r;
  if (__builtin_add_overflow(a, b, &r)) throw Error::at(where, "declared sizes overflow (forged header?)");
  return r;
}

nlohmann::json indexSettingsJson(const PlaceIndexSettings& s) {
  return {{"factory", s.factory},
          {"hnsw_ef_construction", s.hnsw_ef_construction},
          {"hnsw_ef_search", s.hnsw_ef_search},
          {"ivf_nprobe", s.ivf_nprobe},
          {"exact_blas_min_batch", s.exact_blas_min_batch}};
}

/// The "index" object of the settings document `settings`.
PlaceIndexSettings indexSettingsFrom(const nlohmann::json& settings, const std::string& where) {
  const JsonFieldReader r(where);
  const nlohmann::json& j = r.object(settings, "index", "settings");
  const std::string w = "settings: index";
  const auto integer = [&](const char* key, int hi) { return static_cast<int>(r.integer(j, key, 1, hi, w)); };
  PlaceIndexSettings s;
  s.factory = r.string(j, "factory", w);
  s.hnsw_ef_construction = integer("hnsw_ef_construction", 1 << 16);
  s.hnsw_ef_search = integer("hnsw_ef_search", 1 << 16);
  s.ivf_nprobe = integer("ivf_nprobe", 1 << 24);
  s.exact_blas_min_batch = static_cast<std::size_t>(integer("exact_blas_min_batch", 1 << 30));
  return s;
}

nlohmann::json parseJson(const std::uint8_t* text, std::size_t size, const std::string& where) {
  // nlohmann parses iteratively, but a depth bound keeps hostile nesting from costing anything.
  const nlohmann::json::parser_callback_t limit = [&](int depth, nlohmann::json::parse_event_t,
                                                      nlohmann::json&) {
    if (depth > kMaxJsonDepth)
      throw Error::at(where, "settings JSON nested deeper than " + std::to_string(kMaxJsonDepth));
    return true;
  };
  try {
    return nlohmann::json::parse(text, text + size, limit);
  } catch (const nlohmann::json::exception& e) {
    throw Error::at(where, std::string("settings JSON: ") + e.what());
  }
}

void checkRecord(const PlaceRecord& r, std::size_t i, const std::string& where) {
  if (r.token.empty() || r.token.size() > kMaxTokenBytes) {
    throw Error::at(where, "entry " + std::to_string(i) + ": token must be 1.." +
                               std::to_string(kMaxTokenBytes) + " bytes");
  }
  if (!std::isfinite(r.xy.x) || !std::isfinite(r.xy.y)) {
    throw Error::at(where, "entry " + std::to_string(i) + ": position is not finite");
  }
  if (!Utf8::validStrict(r.token)) {
    throw Error::at(where, "entry " + std::to_string(i) + ": token is not valid UTF-8 (byte " +
                               std::to_string(Utf8::firstInvalid(r.token)) + ")");
  }
}

std::vector<std::uint8_t> readWholeFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error::at(path.string(), "cannot open");
  const std::streamoff size = in.tellg();
  if (size < 0) throw Error::at(path.string(), "cannot determine the size");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size)) throw Error::at(path.string(), "read failed");
  return bytes;
}

}  // namespace

PlaceDatabase::PlaceDatabase(int dim, PlaceIndexSettings index, nlohmann::json model_settings)
    : index_(dim, std::move(index)) {
  setModelSettings(std::move(model_settings));
}

PlaceDatabase::PlaceDatabase(PlaceIndex index, std::vector<PlaceRecord> records,
                             nlohmann::json model_settings)
    : index_(std::move(index)), records_(std::move(records)), model_settings_(std::move(model_settings)) {}

void PlaceDatabase::setModelSettings(nlohmann::json settings) {
  if (!settings.is_object()) throw Error::at("place database", "model settings must be a JSON object");
  // The file nests them one level down ({"model": ...}) and reads it back with kMaxJsonDepth.
  if (boundedJsonDepth(settings, kMaxJsonDepth - 1) > kMaxJsonDepth - 1)
    throw Error::at("place database",
                    "model settings nested deeper than " + std::to_string(kMaxJsonDepth - 1));
  model_settings_ = std::move(settings);
}

void PlaceDatabase::add(const float* descriptors, const std::vector<PlaceRecord>& records) {
  for (std::size_t i = 0; i < records.size(); ++i) checkRecord(records[i], size() + i, "place database");
  // A token names one place: a repeat (in the new entries or of an existing one) is an error.
  std::unordered_set<std::string_view> seen;
  seen.reserve(records_.size() + records.size());
  for (const PlaceRecord& r : records_) seen.insert(r.token);
  for (std::size_t i = 0; i < records.size(); ++i)
    if (!seen.insert(records[i].token).second)
      throw Error::at("place database", "entry " + std::to_string(size() + i) + ": token '" +
                                            records[i].token.substr(0, 80) + "' is already in the database");
  if (size() + records.size() >= (std::size_t{1} << 31))
    throw Error::at("place database", "more than 2^31 entries");
  index_.add(descriptors, records.size());  // validates the descriptors before changing anything
  records_.insert(records_.end(), records.begin(), records.end());
}

std::vector<PlaceXY> PlaceDatabase::positions() const {
  std::vector<PlaceXY> xy;
  xy.reserve(records_.size());
  for (const auto& r : records_) xy.push_back(r.xy);
  return xy;
}

PlaceMatch PlaceDatabase::makeMatch(const TopK& r, std::size_t q, std::size_t j,
                                    const std::vector<PlaceRecord>& records) {
  PlaceMatch m;
  m.id = r.id(q, j);
  m.record = records[static_cast<std::size_t>(m.id)];
  m.distance = r.distance(q, j);
  return m;
}

std::vector<PlaceMatch> PlaceDatabase::query(const float* descriptor, std::size_t k) const {
  return std::move(query(descriptor, 1, k).front());
}

std::vector<std::vector<PlaceMatch>> PlaceDatabase::query(const float* descriptors, std::size_t n,
                                                          std::size_t k) const {
  const TopK r = index_.search(descriptors, n, k);
  std::vector<std::vector<PlaceMatch>> out(n);
  for (std::size_t q = 0; q < n; ++q) {
    for (std::size_t j = 0; j < k && r.id(q, j) >= 0; ++j) out[q].push_back(makeMatch(r, q, j, records_));
  }
  return out;
}

std::vector<std::uint8_t> PlaceDatabase::serialize() const {
  const std::size_t n = size();
  const std::size_t d = static_cast<std::size_t>(dim());
  const std::vector<std::uint8_t> state = PlaceIndexState::encode(index_);
  const nlohmann::json settings = {{"format", "lcpr place database"},
                                   {"index", indexSettingsJson(index_.settings())},
                                   {"model", model_settings_}};
  const std::string json = settings.dump();
  ByteWriter tokens;
  for (const auto& r : records_) {
    tokens.put<std::uint32_t>(static_cast<std::uint32_t>(r.token.size()));
    tokens.putBytes(r.token.data(), r.token.size());
  }

  ByteWriter out;
  out.putBytes(kMagic, sizeof kMagic);
  out.put<std::uint32_t>(kFormatVersion);
  out.put<std::uint32_t>(kHeaderBytes);
  out.put<std::uint64_t>(n);
  out.put<std::uint32_t>(static_cast<std::uint32_t>(d));
  out.put<std::uint32_t>(0);
  out.put<std::uint64_t>(tokens.bytes().size());
  out.put<std::uint64_t>(json.size());
  out.put<std::uint64_t>(state.size());
  out.put<std::uint32_t>(0);  // checksums, filled by resealChecksums
  out.put<std::uint32_t>(0);
  out.putArray(descriptors(), n * d);
  for (const auto& r : records_) {
    out.put<double>(r.xy.x);
    out.put<double>(r.xy.y);
  }
  for (const auto& r : records_) out.put<std::int64_t>(r.timestamp_us);
  out.putBytes(tokens.bytes().data(), tokens.bytes().size());
  out.putBytes(json.data(), json.size());
  out.putBytes(state.data(), state.size());
  resealChecksums(out.bytes());
  return std::move(out.bytes());
}

void PlaceDatabase::resealChecksums(std::vector<std::uint8_t>& bytes) {
  if (bytes.size() < kHeaderBytes) throw Error::at("place database", "image shorter than its header");
  const std::uint32_t payload = crc32Of(bytes.data() + kHeaderBytes, bytes.size() - kHeaderBytes);
  std::memcpy(bytes.data() + 56, &payload, 4);
  const std::uint32_t header = crc32Of(bytes.data(), 60);
  std::memcpy(bytes.data() + 60, &header, 4);
}

void PlaceDatabase::save(const std::filesystem::path& path) const {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = serialize();
  } catch (const Error& e) {
    throw Error::at(path.string(), e.what());
  }
  writeFileAtomic(path, bytes.data(), bytes.size());
}

PlaceDatabase PlaceDatabase::load(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = readWholeFile(path);
  return parse(bytes.data(), bytes.size(), path.string());
}

PlaceDatabase PlaceDatabase::parse(const std::uint8_t* bytes, std::size_t size, const std::string& name) {
  if (size == 0 || std::memcmp(bytes, kMagic, std::min(size, sizeof kMagic)) != 0)
    throw Error::at(name, "not an lcpr place database (bad magic)");
  if (size < kHeaderBytes) {
    throw Error::at(name, "truncated: " + std::to_string(size) + " bytes, the header alone is " +
                              std::to_string(kHeaderBytes));
  }
  ByteReader head(bytes, kHeaderBytes, name);
  head.getBytes(sizeof kMagic, "magic");
  const auto version = head.get<std::uint32_t>("version");
  if (version != kFormatVersion) {
    throw Error::at(name, "place database format version " + std::to_string(version) +
                              " is not supported (this lcpr reads version " + std::to_string(kFormatVersion) +
                              ")");
  }
  std::uint32_t header_crc;
  std::memcpy(&header_crc, bytes + 60, 4);
  if (crc32Of(bytes, 60) != header_crc)
    throw Error::at(name, "header checksum mismatch: the file is corrupt");
  if (head.get<std::uint32_t>("header size") != kHeaderBytes) throw Error::at(name, "unexpected header size");
  const auto n = head.get<std::uint64_t>("entries");
  const auto dim = head.get<std::uint32_t>("dim");
  const auto flags = head.get<std::uint32_t>("flags");
  const auto token_bytes = head.get<std::uint64_t>("token bytes");
  const auto json_bytes = head.get<std::uint64_t>("JSON bytes");
  const auto state_bytes = head.get<std::uint64_t>("index state bytes");
  const auto payload_crc = head.get<std::uint32_t>("payload checksum");
  if (dim < 1 || dim > static_cast<std::uint32_t>(kMaxDim))
    throw Error::at(name, "descriptor dimension " + std::to_string(dim) + " is absurd");
  if (flags != 0) throw Error::at(name, "unknown flags " + std::to_string(flags));
  if (n >= (std::uint64_t{1} << 31))
    throw Error::at(name, std::to_string(n) + " entries is more than lcpr supports");

  // The declared sizes must add up to the file, exactly.
  std::uint64_t expected = kHeaderBytes;
  expected = addChecked(expected, mulChecked(mulChecked(n, dim, name), 4, name), name);
  expected = addChecked(expected, mulChecked(n, 24, name), name);  // positions (16) + timestamps (8)
  expected =
      addChecked(addChecked(addChecked(expected, token_bytes, name), json_bytes, name), state_bytes, name);
  if (expected > size) {
    throw Error::at(name, "truncated: the header declares " + std::to_string(expected) +
                              " bytes, the file has " + std::to_string(size));
  }
  if (expected < size) {
    throw Error::at(name, std::to_string(size - expected) + " bytes beyond the declared end of the database");
  }
  if (crc32Of(bytes + kHeaderBytes, size - kHeaderBytes) != payload_crc) {
    throw Error::at(name, "checksum mismatch: the file is corrupt");
  }

  ByteReader in(bytes + kHeaderBytes, size - kHeaderBytes, name);
  const std::vector<float> descriptors = in.getArray<float>(n * dim, "descriptors");
  for (std::size_t i = 0; i < descriptors.size(); ++i) {
    if (!std::isfinite(descriptors[i]))
      throw Error::at(name, "descriptor " + std::to_string(i / dim) + " holds a non-finite value");
  }
  const std::vector<double> xy = in.getArray<double>(2 * n, "positions");
  const std::vector<std::int64_t> stamps = in.getArray<std::int64_t>(n, "timestamps");
  std::vector<PlaceRecord> records(static_cast<std::size_t>(n));
  ByteReader tokens(in.getBytes(token_bytes, "tokens"), static_cast<std::size_t>(token_bytes),
                    name + ": tokens");
  for (std::size_t i = 0; i < records.size(); ++i) {
    const auto len = tokens.get<std::uint32_t>("token length");
    const std::uint8_t* t = tokens.getBytes(len, "token");
    records[i].token.assign(reinterpret_cast<const char*>(t), len);
    records[i].xy = {xy[2 * i], xy[2 * i + 1]};
    records[i].timestamp_us = stamps[i];
    checkRecord(records[i], i, name);
  }
  tokens.expectEnd("tokens");
  const nlohmann::json settings =
      parseJson(in.getBytes(json_bytes, "settings"), static_cast<std::size_t>(json_bytes), name);
  // (json::value() would throw a type_error of its own for a "format" that is not a string.)
  const auto format = settings.is_object() ? settings.find("format") : settings.end();
  if (!settings.is_object() || format == settings.end() || !format->is_string() ||
      *format != "lcpr place database" || !settings.contains("index") || !settings.contains("model") ||
      !settings["model"].is_object()) {
    throw Error::at(name, "settings JSON lacks format/index/model");
  }
  const PlaceIndexSettings index_settings = indexSettingsFrom(settings, name);
  const std::uint8_t* state = in.getBytes(state_bytes, "index state");
  in.expectEnd("payload");
  PlaceIndex index = PlaceIndexState::decode(static_cast<int>(dim), index_settings, descriptors.data(),
                                             static_cast<std::size_t>(n), state,
                                             static_cast<std::size_t>(state_bytes), name);
  return PlaceDatabase(std::move(index), std::move(records), settings["model"]);
}

}  // namespace lcpr
