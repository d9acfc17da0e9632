#include "checkpoint/ReferenceCheckpoint.hpp"

#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/CheckpointWriter.hpp"
#include "core/Error.hpp"

namespace lcpr {

PyValue ReferenceCheckpoint::toValue() const {
  PyValue::Dict d;
  d.set("epoch", PyValue::integer(epoch));
  d.set("net", net);
  d.set("scheduler", scheduler);
  for (const auto& [k, v] : extra) d.set(k, v);
  return PyValue::dict(std::move(d));
}

ReferenceCheckpoint ReferenceCheckpoint::fromValue(const PyValue& root, const std::string& source) {
  if (!root.isDict()) throw Error::at(source, "the checkpoint holds a " + root.typeName() + ", not a dict");
  const PyValue* epoch = root.find("epoch");
  const PyValue* net = root.find("net");
  if (!epoch || epoch->type() != PyValue::Type::Int)
    throw Error::at(source, "not the reference layout: no int 'epoch' entry");
  if (!net || !net->isDict()) throw Error::at(source, "not the reference layout: no dict 'net' entry");
  ReferenceCheckpoint ck;
  ck.epoch = epoch->asInt();
  ck.net = *net;
  if (const PyValue* s = root.find("scheduler")) ck.scheduler = *s;
  for (const auto& [k, v] : root.asDict().items) {
    if (!k.isString()) throw Error::at(source, "a top-level key is a " + k.typeName() + ", not a str");
    const std::string& name = k.asString();
    if (name != "epoch" && name != "net" && name != "scheduler") ck.extra.emplace_back(name, v);
  }
  return ck;
}

void ReferenceCheckpoint::write(const std::filesystem::path& path) const {
  CheckpointWriter::write(path, toValue());
}

ReferenceCheckpoint ReferenceCheckpoint::read(const std::filesystem::path& path) {
  return fromValue(CheckpointReader::read(path).root, path.string());
}

}  // namespace lcpr
