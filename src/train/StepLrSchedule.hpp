#pragma once
#include <cstdint>
#include <string>

#include "checkpoint/PyValue.hpp"

namespace lcpr {

/// PyTorch's lr_scheduler.StepLR, stepped once per epoch as the reference does: after k steps the
/// learning rate is the initial one multiplied by gamma once for every step_size steps (computed
/// as PyTorch's chainable form does, one multiplication at a time, so the values agree to the
/// last bit).
class StepLrSchedule {
 public:
  StepLrSchedule(double base_lr, int step_size, double gamma);

  /// The initial learning rate (PyTorch's base_lrs[0], the optimiser group's initial_lr).
  double baseLr() const { return base_lr_; }
  int stepSize() const { return step_size_; }
  double gamma() const { return gamma_; }
  /// The learning rate for the next epoch.
  double lr() const { return lr_; }
  /// Epochs stepped so far (PyTorch's last_epoch).
  std::int64_t lastEpoch() const { return last_epoch_; }
  /// scheduler.step() at the end of an epoch.
  void step();

  /// scheduler.state_dict() as PyTorch 1.13 writes it: {'step_size', 'gamma', 'base_lrs',
  /// 'last_epoch', 'verbose', '_step_count', '_get_lr_called_within_step', '_last_lr'}, so that
  /// StepLR.load_state_dict accepts it.
  PyValue toValue() const;
  /// Reads one (ours or PyTorch's). Throws lcpr::Error naming `source` for a missing or mistyped
  /// entry.
  static StepLrSchedule fromValue(const PyValue& value, const std::string& source);

 private:
  double base_lr_;
  int step_size_;
  double gamma_;
  std::int64_t last_epoch_ = 0;
  double lr_;
};

}  // namespace lcpr
