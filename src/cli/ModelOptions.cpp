#include "cli/ModelOptions.hpp"

#include <CLI/CLI.hpp>

#include "cli/CountLimits.hpp"

namespace lcpr::cli {

void addModelOptions(CLI::App* cmd, ModelOptions& o, bool several, bool required) {
  auto* ck =
      cmd->add_option("--checkpoint", o.checkpoints,
                      several ? "PyTorch checkpoint (torch.save; reference layout, bare or module.-prefixed "
                                "state dict); repeat for an ablation table"
                              : "PyTorch checkpoint (torch.save; reference layout, bare or module.-prefixed "
                                "state dict)");
  auto* variant = cmd->add_option("--variant", o.variants,
                                  "lcpr, lcpr-i or lcpr-l (default: read from the checkpoint's keys)");
  if (several) {
    ck->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    variant->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  } else {
    ck->expected(1);
    variant->expected(1);
  }
  if (required) ck->required();
  cmd->add_flag("--circular-padding", o.circular_padding,
                "circular instead of zero padding across the panorama (exactly yaw-invariant; the published "
                "weights use zero padding)");
  cmd->add_option("--image-size", o.image_size, "camera image size HxW after the resize")
      ->capture_default_str();
  cmd->add_option("--range-size", o.range_size, "range image size HxW")->capture_default_str();
  cmd->add_option("--threads", o.threads, "threads for the network (0: every core not reading frames)")
      ->check(threadCount(0));
  cmd->add_option("--batch-size", o.batch_size, "frames per forward pass")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--loader-threads", o.loader_threads,
                  "threads reading and preprocessing frames ahead of the network")
      ->check(loaderThreadCount())
      ->capture_default_str();
  cmd->add_option("--precision", o.precision,
                  "arithmetic of the network: fp32 (the reference's), bf16 (backbone and fusion in bfloat16, "
                  "descriptor cosine >= 0.999 to fp32; needs AVX-512), int8 (ResNet stages in int8; needs "
                  "--calibration) or auto (the fastest that meets its accuracy bar here: int8 with a "
                  "calibration of cosine >= 0.995, bf16 where the CPU has AVX512_BF16, else fp32)")
      ->check(CLI::IsMember({"fp32", "bf16", "int8", "auto"}))
      ->capture_default_str();
  cmd->add_option("--calibration", o.calibration,
                  "int8 calibration of the checkpoint (JSON written by lcpr calibrate)");
  cmd->add_option(
         "--layout", o.layout,
         "inference layout of the network: cpu (chosen by this CPU's vector extensions) or measured "
         "(the fastest of the candidates timed here at these sizes, batch and threads, once: kept in "
         "$LCPR_CACHE_DIR, $XDG_CACHE_HOME/lcpr or ~/.cache/lcpr); the same descriptors within "
         "float rounding")
      ->check(CLI::IsMember({"cpu", "measured"}))
      ->capture_default_str();
  cmd->add_flag("--strict", o.strict, "stop at the first unreadable frame (default: skip it and report it)");
}

}  // namespace lcpr::cli
