// lcpr checkpoint-info --checkpoint F: what a PyTorch checkpoint holds, without Python.
#include <CLI/CLI.hpp>
#include <iomanip>
#include <iostream>

#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/StateDict.hpp"
#include "checkpoint/StorageTypes.hpp"
#include "cli/Commands.hpp"
#include "core/Error.hpp"

namespace lcpr::cli {
namespace {

std::string shapeText(const at::Tensor& t) {
  std::string s = "[";
  for (std::int64_t d = 0; d < t.dim(); ++d) s += (d ? ", " : "") + std::to_string(t.size(d));
  return s + "]";
}

// One line per top-level entry; dicts show their size and first keys.
void printTopLevel(const PyValue& root) {
  if (!root.isDict()) {
    std::cout << "top level: " << root.repr() << "\n";
    return;
  }
  std::cout << "top level: " << root.typeName() << " of " << root.asDict().size() << " entries\n";
  for (const auto& [k, v] : root.asDict().items) {
    std::cout << "  " << k.repr() << ": " << v.repr();
    if (v.isDict() && v.asDict().size() > 0) {
      std::cout << " {";
      for (std::size_t i = 0; i < v.asDict().size() && i < 6; ++i)
        std::cout << (i ? ", " : "") << v.asDict().items[i].first.repr();
      std::cout << (v.asDict().size() > 6 ? ", ...}" : "}");
    }
    std::cout << "\n";
  }
}

void printStateDict(const PyValue& sd, const std::string& layout) {
  std::size_t tensors = 0, elements = 0;
  for (const auto& [k, v] : sd.asDict().items)
    if (v.isTensor()) ++tensors, elements += static_cast<std::size_t>(v.asTensor().numel());
  std::cout << "state dict (" << (layout == "bare" ? "the file itself" : "'" + layout + "'")
            << "): " << tensors << " tensors, " << elements << " elements\n";
  for (const auto& [k, v] : sd.asDict().items) {
    std::cout << "  " << std::left << std::setw(56) << (k.isString() ? k.asString() : k.repr());
    if (v.isTensor())
      std::cout << " " << std::setw(9) << StorageTypes::dtypeName(v.asTensor().scalar_type())
                << shapeText(v.asTensor());
    else
      std::cout << " " << v.repr();
    std::cout << "\n";
  }
}

}  // namespace

void addCheckpointInfoCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("checkpoint-info",
                         "Print what a PyTorch checkpoint (torch.save, zip or legacy) holds: its top-level "
                         "entries and the keys, dtypes and shapes of its state dict");
  auto path = std::make_shared<std::string>();
  cmd->add_option("--checkpoint", *path, "The .pth / .pt file")->required();
  cmd->callback([path] {
    const CheckpointReader::Result ck = CheckpointReader::read(*path);
    std::cout << "checkpoint: " << *path << "\n"
              << "format: " << CheckpointReader::formatName(ck.format)
              << (ck.archive.empty() ? "" : " (archive '" + ck.archive + "')") << ", " << ck.storages
              << " storages, " << ck.storage_bytes << " bytes\n";
    printTopLevel(ck.root);
    std::string layout;
    try {
      const PyValue& sd = StateDict::locate(ck.root, *path, &layout);
      printStateDict(sd, layout);
    } catch (const Error&) {
      std::cout << "state dict: none found\n";
    }
  });
}

}  // namespace lcpr::cli
