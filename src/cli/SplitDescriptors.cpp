#include "cli/SplitDescriptors.hpp"

#include <iostream>
#include <optional>

#include "cli/ProgressPrinter.hpp"
#include "cli/SignalHandling.hpp"
#include "core/Error.hpp"
#include "core/StopRequest.hpp"
#include "data/NuScenesDataset.hpp"
#include "data/SplitsFile.hpp"

namespace lcpr::cli {

RoleSamples readRoleSamples(const std::string& dataroot, const std::string& splits_path,
                            const std::string& role) {
  const SplitsFile splits = SplitsFile::read(splits_path);
  std::optional<SplitRole> wanted;
  if (role != "all") {
    wanted = splitRoleFromName(role);
    if (!wanted)
      throw Error("--role: expected database, train, val, test, dropped or all, got '" + role + "'");
  }
  NuScenesOptions opts;
  opts.dataroot = dataroot;
  opts.versions = splits.versions;
  opts.locations = {splits.location};
  const NuScenesDataset dataset = NuScenesDataset::load(opts);
  splits.checkAgainst(dataset, splits_path);
  const auto by_token = dataset.indexByToken();
  RoleSamples r;
  r.location = splits.location;
  for (const SplitsFile::Entry& e : splits.samples) {
    if (wanted && e.role != *wanted) continue;
    const auto it = by_token.find(e.token);
    if (it == by_token.end())
      throw Error::at(splits_path, "sample " + e.token + " is not in the tables under " + dataroot);
    r.samples.push_back(dataset.samples[it->second]);
    r.xy.push_back({e.x, e.y});
  }
  if (r.samples.empty()) throw Error::at(splits_path, "has no sample with role '" + role + "'");
  return r;
}

SplitDescriptors describeSplit(const LoadedModel& model, const ModelOptions& options,
                               const std::string& dataroot, const std::string& splits_path,
                               const std::string& role, bool quiet) {
  const RoleSamples role_samples = readRoleSamples(dataroot, splits_path, role);
  const std::vector<SampleRecord>& samples = role_samples.samples;
  const std::vector<PlaceXY>& xy = role_samples.xy;
  DescriptorPipeline pipeline(model.net, pipelineSettings(options));
  std::vector<const SampleRecord*> ptrs;
  for (const SampleRecord& s : samples) ptrs.push_back(&s);
  ProgressPrinter printer(quiet);
  const StopPoint stop_point;
  const DescriptorSet set = pipeline.describe(ptrs, {}, [&](const DescriptorProgress& p) {
    printer.update(role, p.done, p.total, p.failed, p.seconds);
    throwIfStopRequested("stopped while describing the " + role + " frames; nothing was written");
  });
  SplitDescriptors out;
  out.location = role_samples.location;
  out.dim = static_cast<int>(set.descriptors.size(1));
  out.failures = set.failures;
  const torch::Tensor d = set.descriptors.contiguous();
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!set.valid[i]) continue;
    const float* row = d.data_ptr<float>() + i * static_cast<std::size_t>(out.dim);
    out.descriptors.insert(out.descriptors.end(), row, row + out.dim);
    out.samples.push_back(samples[i]);
    out.xy.push_back(xy[i]);
  }
  for (const FrameFailure& f : out.failures)
    std::cerr << "lcpr: skipped " << f.token << ": " << f.message << "\n";
  if (out.samples.empty())
    throw Error::at(splits_path, "none of the " + std::to_string(samples.size()) + " frames could be read");
  return out;
}

}  // namespace lcpr::cli
