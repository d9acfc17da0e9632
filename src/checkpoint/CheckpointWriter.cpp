#include "checkpoint/CheckpointWriter.hpp"

#include <c10/util/Exception.h>
#include <caffe2/serialize/inline_container.h>

#include <algorithm>
#include <cstring>

#include "checkpoint/Pickler.hpp"
#include "core/Error.hpp"

namespace lcpr {
namespace {

/// The pickle of `root` and its storages, in torch.save's order: data.pkl, then the storages in
/// sorted key order (as strings).
Pickler::Output pickled(const PyValue& root) {
  Pickler::Output p = Pickler::pickle(root);
  std::sort(p.storages.begin(), p.storages.end(),
            [](const Pickler::Storage& a, const Pickler::Storage& b) { return a.key < b.key; });
  return p;
}

/// At least the archive's size: records, 64-byte alignment padding and headers.
std::size_t archiveSizeBound(const Pickler::Output& p) {
  std::size_t bound = p.pickle.size() + 4096;
  for (const Pickler::Storage& s : p.storages) bound += s.data.nbytes() + 256;
  return bound;
}

void writeArchive(const Pickler::Output& p, const ByteSink& sink) {
  try {
    // Every piece counts as taken: writeFilesAtomic's sink drops what follows a failed write and
    // reports it, with the file's name and the system's reason, once the archive is done.
    caffe2::serialize::PyTorchStreamWriter zip([&](const void* data, std::size_t n) {
      sink(data, n);
      return n;
    });
    zip.writeRecord("data.pkl", p.pickle.data(), p.pickle.size());
    for (const Pickler::Storage& s : p.storages) {
      const std::size_t nbytes = s.data.nbytes();
      zip.writeRecord("data/" + s.key, nbytes > 0 ? s.data.data() : "", nbytes);
    }
    zip.writeEndOfFile();
  } catch (const c10::Error& e) {
    throw Error(std::string("cannot write the checkpoint archive: ") + e.what_without_backtrace());
  }
}

}  // namespace

std::vector<std::uint8_t> CheckpointWriter::serialize(const PyValue& root) {
  const Pickler::Output p = pickled(root);
  // Reserved up front so that appending does not regrow and copy a 125 MB buffer.
  std::vector<std::uint8_t> bytes;
  bytes.reserve(archiveSizeBound(p));
  writeArchive(p, [&](const void* data, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(data);
    bytes.insert(bytes.end(), b, b + n);
  });
  return bytes;
}

void CheckpointWriter::serializeTo(const PyValue& root, const ByteSink& sink) {
  writeArchive(pickled(root), sink);
}

void CheckpointWriter::write(const std::filesystem::path& path, const PyValue& root) {
  write(std::vector<std::filesystem::path>{path}, root);
}

void CheckpointWriter::write(const std::vector<std::filesystem::path>& paths, const PyValue& root) {
  const std::string name = paths.empty() ? std::string() : paths.front().string();
  // Pickled before any file is opened: a value a checkpoint cannot hold leaves every file as it was.
  Pickler::Output p;
  try {
    p = pickled(root);
  } catch (const Error& e) {
    throw Error::at(name, e.what());
  }
  writeFilesAtomic(paths, [&](const ByteSink& sink) {
    try {
      writeArchive(p, sink);
    } catch (const Error& e) {
      throw Error::at(name, e.what());
    }
  });
}

}  // namespace lcpr
