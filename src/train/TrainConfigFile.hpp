#pragma once
// Torch-free: the YAML config of `lcpr train` (yaml-cpp).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "train/TrainSettings.hpp"

namespace lcpr {

/// Reads a training config into settings. It accepts the reference's config/config.yaml as it is
/// (sections `data:` and `runner:`) and our own keys, at the top level or inside a section
/// (`data`, `runner`, `train`, `model`). The mapping (README "Training" has the table):
///   reference key        -> setting
///   data_root_dir        -> dataroot
///   nonTrivPosDistThres  -> positive_radius (m)      posDistThr -> negative_radius (m)
///   nNeg                 -> max_negatives, and closest_negatives = 10 * nNeg (the reference's topk)
///   nNegSample           -> negative_samples         margin     -> margin
///   resize [H, W]        -> image_size               lr, step_size, gamma -> the same
///   num_epochs           -> epochs = num_epochs - 1 (the reference's loop runs 1 .. num_epochs - 1)
///   num_workers_train    -> loader_threads
///   resume_path          -> init                     resume_scheduler -> init_scheduler
/// Reference keys with no meaning here are ignored and listed in Result::ignored: the .npy/.pkl
/// paths (the splits file replaces them), num_workers_test, log (metrics.jsonl is always
/// written), ckpt_dir/result_dir/cache_dir/log_dir (--out holds all outputs).
/// Any other key, a wrong type, a key given twice (also under its other name or in another
/// section) or an unreadable file is an lcpr::Error naming the file, the key and the line. Relative paths are relative to the config file's folder. An empty value (~)
/// leaves the setting as it was.
class TrainConfigFile {
 public:
  struct Result {
    std::vector<std::string> ignored;  ///< reference keys read but without effect, in file order
    /// Where each setting was given: our key name (the reference's aliases mapped onto ours, as
    /// SettingError::keys names them) -> "<file>:<line>: key '<name as written>'".
    std::map<std::string, std::string> where;
  };

  /// Applies the file's keys on top of `settings`.
  static Result apply(const std::filesystem::path& path, TrainSettings& settings);
  /// The same from text; `source` names it in errors, `base` resolves relative paths.
  static Result applyText(const std::string& text, const std::string& source,
                          const std::filesystem::path& base, TrainSettings& settings);
};

}  // namespace lcpr
