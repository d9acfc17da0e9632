#include "checkpoint/CheckpointReader.hpp"

#include <ATen/ATen.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <unordered_map>

#include "checkpoint/StorageTypes.hpp"
#include "checkpoint/Unpickler.hpp"
#include "checkpoint/ZipReader.hpp"
#include "core/Error.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {
namespace {

// torch/serialization.py: MAGIC_NUMBER = 0x1950a86a20f9469cfc6c, as pickle's LONG1 bytes.
const std::string kLegacyMagic("\x6c\xfc\x9c\x46\xf9\x20\x6a\xa8\x50\x19", 10);
constexpr std::int64_t kLegacyProtocolVersion = 1001;

std::uint64_t storageBytes(const Unpickler::StorageRef& ref, const std::string& source) {
  const std::uint64_t item = c10::elementSize(ref.dtype);
  if (static_cast<std::uint64_t>(ref.numel) > UINT64_MAX / item)
    throw Error::at(
        source, "storage '" + ref.key + "' of " + std::to_string(ref.numel) + " elements: size overflows");
  return static_cast<std::uint64_t>(ref.numel) * item;
}

at::Tensor emptyStorage(const Unpickler::StorageRef& ref) {
  return at::empty({ref.numel}, at::TensorOptions().dtype(ref.dtype));
}

bool isTar(const std::uint8_t* data, std::size_t size) {
  return size >= 262 && std::memcmp(data + 257, "ustar", 5) == 0;
}

// One small pickle of the legacy header, with no storages.
PyValue headerPickle(const std::uint8_t* data, std::size_t size, std::size_t& pos, const std::string& source,
                     const char* what, const UnpickleLimits& limits) {
  Unpickler u(data + pos, size - pos, source + " (" + what + " at byte " + std::to_string(pos) + ")", limits);
  pos += u.parse();
  if (!u.storages().empty()) throw Error::at(source, std::string("the ") + what + " refers to storages");
  return u.build([](const Unpickler::StorageRef&) -> at::Tensor { throw Error("unreachable"); });
}

// The whole file read straight into one buffer of its exact size (readFileBytes, which reads any
// stream, goes through a small bounce buffer and reads to the end whatever the size was). A file
// that changes size while it is read is an error.
std::vector<std::uint8_t> readWhole(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error::at(path.string(), std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return readFileBytes(path);  // not a regular file (a pipe, ...): read it as a stream
  }
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(st.st_size));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = n < 0 ? std::strerror(errno) : "the file shrank while it was read";
      ::close(fd);
      throw Error::at(path.string(), "read failed: " + why);
    }
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return bytes;
}

}  // namespace

const char* CheckpointReader::formatName(Format f) {
  return f == Format::Zip ? "zip" : "legacy";
}

CheckpointReader::Result CheckpointReader::read(const std::filesystem::path& path,
                                                const UnpickleLimits& limits) {
  const std::vector<std::uint8_t> bytes = readWhole(path);
  return parse(bytes.data(), bytes.size(), path.string(), limits);
}

CheckpointReader::Result CheckpointReader::parse(const std::uint8_t* data, std::size_t size,
                                                 const std::string& source, const UnpickleLimits& limits) {
  if (size == 0) throw Error::at(source, "empty file, not a PyTorch checkpoint");
  if (ZipReader::looksLikeZip(data, size)) return parseZip(data, size, source, limits);
  if (isTar(data, size))
    throw Error::at(source, "a tar archive: the tar checkpoint format of PyTorch < 0.1.10 is not supported");
  if (data[0] != 0x80)
    throw Error::at(source,
                    "not a PyTorch checkpoint (neither a zip archive nor a legacy torch.save pickle)");
  return parseLegacy(data, size, source, limits);
}

CheckpointReader::Result CheckpointReader::parseZip(const std::uint8_t* data, std::size_t size,
                                                    const std::string& source, const UnpickleLimits& limits) {
  const ZipReader zip(data, size, source);
  Result result;
  const ZipReader::Entry* pkl = nullptr;
  for (const auto& e : zip.entries()) {
    const auto slash = e.name.find('/');
    if (slash != std::string::npos && e.name.compare(slash, std::string::npos, "/data.pkl") == 0) {
      if (pkl) throw Error::at(source, "the zip archive holds two data.pkl records");
      pkl = &e;
      result.archive = e.name.substr(0, slash);
    }
  }
  if (!pkl) {
    const bool jit = std::any_of(zip.entries().begin(), zip.entries().end(), [](const ZipReader::Entry& e) {
      return e.name.find("/constants.pkl") != std::string::npos || e.name.find("/code/") != std::string::npos;
    });
    throw Error::at(source, jit ? "a TorchScript archive (torch.jit.save), not a torch.save checkpoint"
                                : "zip archive without <archive>/data.pkl: not a torch.save checkpoint");
  }
  const std::string prefix = result.archive + "/";
  if (const auto* order = zip.find(prefix + "byteorder")) {
    const auto b = zip.read(*order);
    if (std::string(b.begin(), b.end()) != "little")
      throw Error::at(source, "the checkpoint was written on a big-endian machine (not supported)");
  }
  const std::vector<std::uint8_t> pickle = zip.read(*pkl);
  Unpickler u(pickle.data(), pickle.size(), source + " (" + pkl->name + ")", limits);
  u.parse();
  result.root = u.build([&](const Unpickler::StorageRef& ref) {
    const std::string name = prefix + "data/" + ref.key;
    const ZipReader::Entry* rec = zip.find(name);
    if (!rec) throw Error::at(source, "storage record '" + name + "' is missing");
    zip.requireStored(*rec);  // its size is then bounded by the file, so allocating it is safe
    if (rec->size != storageBytes(ref, source))
      throw Error::at(source, "storage record '" + name + "' has " + std::to_string(rec->size) +
                                  " bytes, but the pickle declares " + std::to_string(ref.numel) + " x " +
                                  StorageTypes::dtypeName(ref.dtype) + " (" +
                                  std::to_string(storageBytes(ref, source)) + " bytes)");
    at::Tensor t = emptyStorage(ref);
    zip.extract(*rec, t.data_ptr());
    return t;
  });
  result.storages = u.storages().size();
  for (const auto& ref : u.storages()) result.storage_bytes += storageBytes(ref, source);
  return result;
}

CheckpointReader::Result CheckpointReader::parseLegacy(const std::uint8_t* data, std::size_t size,
                                                       const std::string& source,
                                                       const UnpickleLimits& limits) {
  std::size_t pos = 0;
  const PyValue magic = headerPickle(data, size, pos, source, "magic number", limits);
  if (magic.type() != PyValue::Type::BigInt || magic.bigIntBytes() != kLegacyMagic)
    throw Error::at(source, "invalid magic number: not a PyTorch checkpoint (corrupt file?)");
  const PyValue version = headerPickle(data, size, pos, source, "protocol version", limits);
  if (version.type() != PyValue::Type::Int || version.asInt() != kLegacyProtocolVersion)
    throw Error::at(source, "legacy protocol version " + version.repr() + " (only 1001 exists)");
  const PyValue sys_info = headerPickle(data, size, pos, source, "sys_info", limits);
  const PyValue* little = sys_info.find("little_endian");
  if (!little || little->type() != PyValue::Type::Bool || !little->asBool())
    throw Error::at(source, "the checkpoint was not written on a little-endian machine (not supported)");

  Unpickler u(data + pos, size - pos, source + " (object pickle at byte " + std::to_string(pos) + ")",
              limits);
  pos += u.parse();
  const PyValue keys = headerPickle(data, size, pos, source, "storage key list", limits);

  // Each listed storage: int64 element count, then its bytes.
  std::unordered_map<std::string, const Unpickler::StorageRef*> declared;
  for (const auto& ref : u.storages()) declared.emplace(ref.key, &ref);
  std::unordered_map<std::string, std::size_t> offsets;
  if (!keys.isSequence()) throw Error::at(source, "the storage key list is a " + keys.typeName());
  for (const PyValue& k : keys.items()) {
    if (!k.isString()) throw Error::at(source, "a storage key is a " + k.typeName());
    const auto it = declared.find(k.asString());
    if (it == declared.end())
      throw Error::at(source, "storage '" + k.asString() + "' is listed but never used");
    if (size - pos < 8) throw Error::at(source, "truncated: storage '" + k.asString() + "' has no size");
    std::int64_t numel;
    std::memcpy(&numel, data + pos, 8);
    pos += 8;
    if (numel != it->second->numel)
      throw Error::at(source, "storage '" + k.asString() + "' holds " + std::to_string(numel) +
                                  " elements, the pickle declares " + std::to_string(it->second->numel));
    const std::uint64_t nbytes = storageBytes(*it->second, source);
    if (nbytes > size - pos)
      throw Error::at(source, "truncated: storage '" + k.asString() + "' needs " + std::to_string(nbytes) +
                                  " bytes, " + std::to_string(size - pos) + " left");
    if (!offsets.emplace(k.asString(), pos).second)
      throw Error::at(source, "storage '" + k.asString() + "' is listed twice");
    pos += static_cast<std::size_t>(nbytes);
  }
  Result result;
  result.format = Format::Legacy;
  result.root = u.build([&](const Unpickler::StorageRef& ref) {
    const auto it = offsets.find(ref.key);
    if (it == offsets.end()) throw Error::at(source, "storage '" + ref.key + "' has no data in the file");
    at::Tensor t = emptyStorage(ref);
    if (ref.numel > 0)
      std::memcpy(t.data_ptr(), data + it->second, static_cast<std::size_t>(storageBytes(ref, source)));
    return t;
  });
  result.storages = u.storages().size();
  for (const auto& ref : u.storages()) result.storage_bytes += storageBytes(ref, source);
  return result;
}

}  // namespace lcpr
