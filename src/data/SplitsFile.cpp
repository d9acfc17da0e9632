#include "data/SplitsFile.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <unordered_map>
#include <unordered_set>

#include "core/Error.hpp"
#include "core/SplitProtocol.hpp"
#include "core/TokenHash.hpp"
#include "data/FileBytes.hpp"
#include "data/JsonFieldReader.hpp"
#include "data/JsonTableReader.hpp"

namespace lcpr {
namespace {

using Json = nlohmann::json;
constexpr const char* kFormat = "lcpr-splits";

const char* drawName(ValidationDraw d) {
  switch (d) {
    case ValidationDraw::Reference:
      return "reference";
    case ValidationDraw::TokenHash:
      return "token-hash";
    case ValidationDraw::Imported:
      return "imported";
  }
  return "reference";
}

const char* drawRule(ValidationDraw d) {
  switch (d) {
    case ValidationDraw::Reference:
      return "random.seed(validation_seed); random.sample(list(set(candidates) - set(database)), int(n * "
             "fraction)), CPython's order";
    case ValidationDraw::TokenHash:
      return "floor(n * validation_fraction) smallest splitMix64(fnv1a64(token) ^ splitMix64(seed))";
    case ValidationDraw::Imported:
      return "the members of the reference's own prepared files (gen_index.py's .npy split files and "
             "gen_info.py's nuscenes_infos .pkl), imported by lcpr prepare --from-reference";
  }
  return "";
}

nlohmann::ordered_json settingsJson(const SplitSettings& s) {
  return {{"database_spacing_m", s.database_spacing_m},
          {"positive_radius_m", s.positive_radius_m},
          {"train_days", s.train_days},
          {"validation_fraction", s.validation_fraction},
          {"validation_seed", s.validation_seed},
          {"validation_draw", drawName(s.validation_draw)},
          {"location_trains", s.location_trains},
          {"sampled_train_fraction", s.sampled_train_fraction},
          {"reference_float32", s.reference_float32},
          {"validation_rule", drawRule(s.validation_draw)}};
}

nlohmann::ordered_json countsJson(const SplitCounts& c) {
  return {{"samples", c.samples},
          {"database", c.database},
          {"train", c.train},
          {"val", c.validation},
          {"test", c.test},
          {"dropped", c.dropped},
          {"dropped_train", c.dropped_train},
          {"dropped_val", c.dropped_validation},
          {"dropped_test", c.dropped_test}};
}

using Reader = JsonFieldReader;

/// A field naming a split role.
SplitRole roleField(const Reader& r, const Json& obj, const char* key, const std::string& where) {
  const std::string name = r.string(obj, key, where);
  const auto role = splitRoleFromName(name);
  if (!role)
    r.fail(where,
           std::string("field '") + key + "' is '" + name + "', not database, train, val, test or dropped");
  return *role;
}

SplitSettings readSettings(const Reader& r, const Json& s) {
  const std::string w = "settings";
  SplitSettings out;
  out.database_spacing_m = r.number(s, "database_spacing_m", w);
  out.positive_radius_m = r.number(s, "positive_radius_m", w);
  out.train_days = r.number(s, "train_days", w);
  out.validation_fraction = r.number(s, "validation_fraction", w);
  const Json& seed = r.field(s, "validation_seed", w);
  if (!seed.is_number_unsigned()) r.fail(w, "field 'validation_seed' must be a non-negative integer");
  out.validation_seed = seed.get<std::uint64_t>();
  out.location_trains = r.boolean(s, "location_trains", w);
  out.reference_float32 = r.boolean(s, "reference_float32", w);
  // Files written before the reference draw existed used the token hash and had no sampled
  // location.
  out.validation_draw = ValidationDraw::TokenHash;
  if (s.contains("validation_draw")) {
    const std::string draw = r.string(s, "validation_draw", w);
    if (draw == "reference")
      out.validation_draw = ValidationDraw::Reference;
    else if (draw == "imported")
      out.validation_draw = ValidationDraw::Imported;
    else if (draw != "token-hash")
      r.fail(w, "field 'validation_draw' is '" + draw.substr(0, 40) +
                    "', not reference, token-hash or imported");
  }
  out.sampled_train_fraction =
      s.contains("sampled_train_fraction") ? r.number(s, "sampled_train_fraction", w) : 0.0;
  if (!(out.sampled_train_fraction >= 0.0 && out.sampled_train_fraction <= 1.0))
    r.fail(w, "field 'sampled_train_fraction' must lie in [0, 1]");
  return out;
}

SplitCounts readCounts(const Reader& r, const Json& c) {
  const std::string w = "counts";
  SplitCounts out;
  out.samples = r.count(c, "samples", w);
  out.database = r.count(c, "database", w);
  out.train = r.count(c, "train", w);
  out.validation = r.count(c, "val", w);
  out.test = r.count(c, "test", w);
  out.dropped = r.count(c, "dropped", w);
  out.dropped_train = r.count(c, "dropped_train", w);
  out.dropped_validation = r.count(c, "dropped_val", w);
  out.dropped_test = r.count(c, "dropped_test", w);
  return out;
}

SplitsFile::Entry readEntry(const Reader& r, const Json& e, std::size_t i) {
  const std::string w = "samples[" + std::to_string(i) + "]";
  SplitsFile::Entry out;
  out.token = r.string(e, "token", w);
  out.x = r.number(e, "x", w);
  out.y = r.number(e, "y", w);
  out.timestamp = r.integer(e, "timestamp", w);
  // Beyond 10 000 km from the map origin, or before 1970: not a nuScenes position or time.
  if (std::abs(out.x) > 1e7 || std::abs(out.y) > 1e7)
    r.fail(w, "position is more than 10 000 km from the origin");
  if (out.timestamp < 0) r.fail(w, "field 'timestamp' is negative");
  out.role = roleField(r, e, "role", w);
  if (out.role == SplitRole::Dropped) {
    out.dropped_from = roleField(r, e, "dropped_from", w);
    if (out.dropped_from == SplitRole::Database || out.dropped_from == SplitRole::Dropped)
      r.fail(w, "field 'dropped_from' must be train, val or test");
  }
  return out;
}

SplitCounts countEntries(const std::vector<SplitsFile::Entry>& entries) {
  SplitCounts c;
  c.samples = entries.size();
  for (const auto& e : entries) {
    switch (e.role) {
      case SplitRole::Database:
        ++c.database;
        break;
      case SplitRole::Train:
        ++c.train;
        break;
      case SplitRole::Validation:
        ++c.validation;
        break;
      case SplitRole::Test:
        ++c.test;
        break;
      case SplitRole::Dropped:
        ++c.dropped;
        if (e.dropped_from == SplitRole::Train) ++c.dropped_train;
        if (e.dropped_from == SplitRole::Validation) ++c.dropped_validation;
        if (e.dropped_from == SplitRole::Test) ++c.dropped_test;
        break;
    }
  }
  return c;
}

/// The file's text: one field per line and one sample per line (readable, and diffable between
/// runs), with the "checksum" line if `checksum` is not empty. The same content always gives the
/// same text (numbers as nlohmann writes them, which read back to the same double), so the
/// checksum of a file read back can be recomputed from what was read.
std::string canonicalText(const SplitsFile& f, const std::string& checksum) {
  using Ordered = nlohmann::ordered_json;
  std::vector<std::pair<const char*, Ordered>> head = {{"format", kFormat},
                                                       {"format_version", SplitsFile::kFormatVersion},
                                                       {"location", f.location},
                                                       {"dataroot", f.dataroot},
                                                       {"versions", f.versions},
                                                       {"settings", settingsJson(f.settings)},
                                                       {"counts", countsJson(f.counts)}};
  if (!checksum.empty()) head.emplace_back("checksum", checksum);
  std::string text = "{\n";
  for (const auto& [key, value] : head) text += "  \"" + std::string(key) + "\": " + value.dump() + ",\n";
  text += "  \"samples\": [\n";
  for (std::size_t i = 0; i < f.samples.size(); ++i) {
    const SplitsFile::Entry& e = f.samples[i];
    Ordered j = {{"token", e.token},
                 {"x", e.x},
                 {"y", e.y},
                 {"timestamp", e.timestamp},
                 {"role", splitRoleName(e.role)}};
    if (e.role == SplitRole::Dropped) j["dropped_from"] = splitRoleName(e.dropped_from);
    text += "    " + j.dump() + (i + 1 < f.samples.size() ? ",\n" : "\n");
  }
  text += "  ]\n}\n";
  return text;
}

/// "fnv1a64:<16 hex digits>" of the text without the checksum line. It detects an edited or
/// damaged file (a moved sample, a changed role), not a deliberate forgery.
std::string checksumOf(const SplitsFile& f) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64(canonicalText(f, ""))));
  return std::string("fnv1a64:") + hex;
}

}  // namespace

SplitsFile SplitsFile::make(const NuScenesDataset& dataset, const std::string& location,
                            const SplitSettings& settings, PythonRandom* draws) {
  SplitsFile out;
  out.location = location;
  out.dataroot = dataset.dataroot.string();
  out.versions = dataset.versions;
  out.settings = settings;
  std::vector<SplitSample> input;
  for (const SampleRecord& s : dataset.samples)
    if (s.location == location) input.push_back({s.token, s.x, s.y, s.timestamp});
  if (input.empty()) {
    std::string known;
    for (const std::string& l : dataset.locations()) known += (known.empty() ? "" : ", ") + l;
    throw Error::at(dataset.dataroot.string(), "no samples at location '" + location +
                                                   "' (locations: " + (known.empty() ? "none" : known) + ")");
  }
  const SplitResult r = SplitProtocol::run(input, settings, draws);
  out.counts = r.counts;
  for (std::size_t i = 0; i < input.size(); ++i) {
    Entry e{input[i].token, input[i].x, input[i].y, input[i].timestamp, r.roles[i], r.query_role[i]};
    if (e.role != SplitRole::Dropped) e.dropped_from = SplitRole::Test;
    out.samples.push_back(std::move(e));
  }
  return out;
}

SplitCounts SplitsFile::countRoles() const {
  return countEntries(samples);
}

void SplitsFile::checkAgainst(const NuScenesDataset& dataset, const std::string& file) const {
  std::unordered_map<std::string, std::size_t> entry_of;
  for (std::size_t i = 0; i < samples.size(); ++i) entry_of.emplace(samples[i].token, i);
  std::size_t here = 0;
  const std::string hint =
      " (prepared from another dataroot, or the dataroot changed since: write the splits again "
      "with lcpr prepare)";
  for (const SampleRecord& s : dataset.samples) {
    if (s.location != location) continue;
    ++here;
    const auto it = entry_of.find(s.token);
    if (it == entry_of.end())
      throw Error::at(file, "keyframe " + s.token + " of " + location + " under " +
                                dataset.dataroot.string() + " is not in the file" + hint);
    const Entry& e = samples[it->second];
    if (e.x != s.x || e.y != s.y || e.timestamp != s.timestamp) {
      char text[200];
      std::snprintf(text, sizeof text,
                    "is at (%.3f, %.3f) m, time %lld in the file but at (%.3f, %.3f) m, time %lld", e.x, e.y,
                    static_cast<long long>(e.timestamp), s.x, s.y, static_cast<long long>(s.timestamp));
      throw Error::at(file, "samples[" + std::to_string(it->second) + "] (" + e.token + ") " + text +
                                " under " + dataset.dataroot.string() + hint);
    }
  }
  if (here != samples.size()) {
    // Some entry is not a keyframe of this location there.
    const auto index = dataset.indexByToken();
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const auto it = index.find(samples[i].token);
      if (it == index.end() || dataset.samples[it->second].location != location)
        throw Error::at(file, "samples[" + std::to_string(i) + "] (" + samples[i].token +
                                  ") is not a keyframe of " + location + " under " +
                                  dataset.dataroot.string() + hint);
    }
  }
}

std::vector<std::size_t> SplitsFile::indicesOf(SplitRole role) const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (samples[i].role == role) out.push_back(i);
  return out;
}

void SplitsFile::write(const std::filesystem::path& path) const {
  writeFileAtomic(path, canonicalText(*this, checksumOf(*this)));
}

SplitsFile SplitsFile::read(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = readFileBytes(path);
  return parse(bytes.data(), bytes.size(), path.string());
}

SplitsFile SplitsFile::parse(const std::uint8_t* data, std::size_t size, const std::string& file) {
  Json doc;
  try {
    doc = Json::parse(data, data + size);
  } catch (const Json::parse_error& e) {
    throw Error::at(file, JsonTableReader::malformedJson(e.byte, e.what()));
  } catch (const Json::exception& e) {
    // A number literal beyond double is nlohmann's out_of_range.406, which has no byte offset.
    const std::string what = e.what();
    const auto close = what.find("] ");
    throw Error::at(file, "malformed JSON: " + (close == std::string::npos ? what : what.substr(close + 2)));
  }
  const Reader r(file);
  if (!doc.is_object() || !doc.contains("format") || doc["format"] != kFormat)
    r.fail("", "not an lcpr splits file (no \"format\": \"lcpr-splits\"); write one with `lcpr prepare`");
  const std::int64_t version = r.integer(doc, "format_version");
  if (version == 1)
    r.fail("",
           "format_version 1 has no checksum, so edits cannot be detected; write the file again with "
           "lcpr prepare (format_version 2)");
  if (version != kFormatVersion)
    r.fail("", "format_version " + std::to_string(version) + " is not supported (this lcpr reads " +
                   std::to_string(kFormatVersion) + ")");
  SplitsFile out;
  out.location = r.string(doc, "location");
  out.dataroot = r.string(doc, "dataroot");
  const Json& versions = r.field(doc, "versions", "");
  if (!versions.is_array()) r.fail("", "field 'versions' must be an array of strings");
  for (const Json& v : versions) {
    if (!v.is_string()) r.fail("", "field 'versions' must be an array of strings");
    out.versions.push_back(v.get<std::string>());
  }
  out.settings = readSettings(r, r.field(doc, "settings", ""));
  out.counts = readCounts(r, r.field(doc, "counts", ""));
  const Json& entries = r.field(doc, "samples", "");
  if (!entries.is_array()) r.fail("", "field 'samples' must be an array");
  std::unordered_set<std::string> seen;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    out.samples.push_back(readEntry(r, entries[i], i));
    if (!seen.insert(out.samples.back().token).second)
      r.fail("samples[" + std::to_string(i) + "]", "token " + out.samples.back().token + " appears twice");
  }
  if (out.countRoles() != out.counts)
    r.fail("counts", "disagree with the roles of the samples (the file was edited or is truncated)");
  if (r.string(doc, "checksum") != checksumOf(out))
    r.fail("checksum",
           "does not match the content: the file was edited or damaged after lcpr prepare wrote it "
           "(write it again with lcpr prepare)");
  return out;
}

}  // namespace lcpr
