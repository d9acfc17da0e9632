#include "data/LayoutCache.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <system_error>
#include <utility>
#include <vector>

#include "core/Error.hpp"
#include "data/BoundedJson.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {
namespace {

constexpr const char* kLayoutCacheFormat = "lcpr-layout-cache";
constexpr int kLayoutCacheVersion = 1;
constexpr std::uintmax_t kLayoutCacheMaxBytes = 1 << 20;

std::filesystem::path fromEnv(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? std::filesystem::path(v) : std::filesystem::path();
}

}  // namespace

std::filesystem::path LayoutCache::defaultPath(const LayoutCacheKind& kind) {
  if (const auto dir = fromEnv("LCPR_CACHE_DIR"); !dir.empty()) return dir / kind.file_name;
  if (const auto dir = fromEnv("XDG_CACHE_HOME"); !dir.empty()) return dir / "lcpr" / kind.file_name;
  if (const auto home = fromEnv("HOME"); !home.empty()) return home / ".cache" / "lcpr" / kind.file_name;
  return {};
}

LayoutCache LayoutCache::fromJsonText(const std::string& text, const std::string& source,
                                      const LayoutCacheKind& kind) {
  const nlohmann::json j = parseBoundedJson(text.data(), text.size(), source);
  // Types are checked before every read: nlohmann's get() throws its own exception otherwise.
  if (!j.is_object() || !j.contains("format") || j["format"] != kLayoutCacheFormat)
    throw Error::at(source,
                    std::string("not a layout cache (no \"format\": \"") + kLayoutCacheFormat + "\")");
  if (!j.contains("version") || j["version"] != kLayoutCacheVersion)
    throw Error::at(source, "layout cache version " + (j.contains("version") ? j["version"].dump() : "none") +
                                " (this lcpr reads version " + std::to_string(kLayoutCacheVersion) + ")");
  if (!j.contains("entries") || !j["entries"].is_object())
    throw Error::at(source, "\"entries\" is missing or not an object");
  const nlohmann::json& list = j["entries"];
  if (list.size() > kMaxEntries)
    throw Error::at(source,
                    std::to_string(list.size()) + " entries (at most " + std::to_string(kMaxEntries) + ")");
  LayoutCache cache;
  for (const auto& [key, e] : list.items()) {
    const std::string what = "entry \"" + key + "\"";
    if (!e.is_object() || !e.contains("layout") || !e["layout"].is_string() || !e.contains("ms") ||
        !e["ms"].is_object())
      throw Error::at(source, what + " is not {\"layout\": name, \"ms\": {name: time}}");
    Entry entry;
    entry.layout = e["layout"].get<std::string>();
    if (!kind.is_candidate(entry.layout))
      throw Error::at(source, what + " names no " + kind.what + " (\"" + entry.layout + "\")");
    for (const auto& [name, ms] : e["ms"].items()) {
      if (!kind.is_candidate(name))
        throw Error::at(source, what + " times no " + kind.what + " (\"" + name + "\")");
      if (!ms.is_number() || !std::isfinite(ms.get<double>()) || ms.get<double>() <= 0.0)
        throw Error::at(source, what + "'s time of \"" + name + "\" is not a positive number");
      entry.ms[name] = ms.get<double>();
    }
    if (!entry.ms.count(entry.layout)) throw Error::at(source, what + " has no time of the layout it chose");
    cache.entries[key] = std::move(entry);
  }
  return cache;
}

void LayoutCache::add(const std::string& key, Entry entry) {
  if (entries.size() >= kMaxEntries && !entries.count(key)) entries.erase(entries.begin());
  entries[key] = std::move(entry);
}

std::string LayoutCache::toJsonText() const {
  nlohmann::json list = nlohmann::json::object();
  for (const auto& [key, e] : entries) list[key] = {{"layout", e.layout}, {"ms", e.ms}};
  return nlohmann::json{{"format", kLayoutCacheFormat}, {"version", kLayoutCacheVersion}, {"entries", list}}
             .dump(1) +
         "\n";
}

LayoutCache LayoutCache::read(const std::filesystem::path& path, const LayoutCacheKind& kind) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return {};
  const std::string hint = " (remove it to measure the layouts again)";
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw Error::at(path.string(), "not a readable file" + hint);
  if (size > kLayoutCacheMaxBytes)
    throw Error::at(path.string(), std::to_string(size) + " bytes: larger than any layout cache" + hint);
  const std::vector<std::uint8_t> bytes = readFileBytes(path);
  try {
    return fromJsonText(std::string(bytes.begin(), bytes.end()), path.string(), kind);
  } catch (const Error& e) {
    throw Error(e.what() + hint);
  }
}

void LayoutCache::write(const std::filesystem::path& path) const {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) throw Error::at(path.parent_path().string(), "cannot create the folder: " + ec.message());
  writeFileAtomic(path, toJsonText());
}

}  // namespace lcpr
