#include "checkpoint/CheckpointWriter.hpp"

#include <c10/util/Exception.h>
#include <caffe2/serialize/inline_container.h>

#include <algorithm>
#include <cstring>

#include "checkpoint/Pickler.hpp"
#include "core/Error.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {

std::vector<std::uint8_t> CheckpointWriter::serialize(const PyValue& root) {
  Pickler::Output p = Pickler::pickle(root);
  // torch.save writes data.pkl, then the storages in sorted key order (as strings).
  std::sort(p.storages.begin(), p.storages.end(),
            [](const Pickler::Storage& a, const Pickler::Storage& b) { return a.key < b.key; });
  // Reserve the archive's size (records, 64-byte alignment padding, headers) so that the writer
  // does not regrow and copy a 125 MB buffer as it appends.
  std::size_t estimate = p.pickle.size() + 4096;
  for (const Pickler::Storage& s : p.storages) estimate += s.data.nbytes() + 256;
  std::vector<std::uint8_t> bytes;
  bytes.reserve(estimate);
  try {
    caffe2::serialize::PyTorchStreamWriter zip([&](const void* data, std::size_t n) {
      const auto* b = static_cast<const std::uint8_t*>(data);
      bytes.insert(bytes.end(), b, b + n);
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
  return bytes;
}

void CheckpointWriter::write(const std::filesystem::path& path, const PyValue& root) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = serialize(root);
  } catch (const Error& e) {
    throw Error::at(path.string(), e.what());
  }
  writeFileAtomic(path, bytes.data(), bytes.size());
}

}  // namespace lcpr
