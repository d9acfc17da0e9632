#include "cli/ModelLoading.hpp"
#include "cli/PlaceInputs.hpp"
#include "cli/SplitDescriptors.hpp"
#include "core/Error.hpp"

namespace lcpr::cli {

PlaceInputs placeInputsFromModel(const ModelOptions& model, const std::string& dataroot,
                                 const std::string& splits, const std::string& role, bool quiet) {
  applyModelOptions(model);
  if (model.checkpoints.size() != 1) throw Error("--checkpoint: give exactly one");
  if (dataroot.empty() || splits.empty()) throw Error("--checkpoint needs --dataroot and --splits");
  const LoadedModel m = loadModelOf(model);
  SplitDescriptors s = describeSplit(m, model, dataroot, splits, role, quiet);
  PlaceInputs in;
  in.dim = s.dim;
  in.descriptors = std::move(s.descriptors);
  for (std::size_t i = 0; i < s.samples.size(); ++i)
    in.records.push_back({s.samples[i].token, s.xy[i], s.samples[i].timestamp});
  in.model_settings = modelSettingsJson(m, model);
  in.model_settings["location"] = s.location;
  in.model_settings["role"] = role;
  return in;
}

}  // namespace lcpr::cli
