#include "train/StepLrSchedule.hpp"

#include <cmath>

#include "core/Error.hpp"

namespace lcpr {

StepLrSchedule::StepLrSchedule(double base_lr, int step_size, double gamma)
    : base_lr_(base_lr), step_size_(step_size), gamma_(gamma), lr_(base_lr) {
  if (!(base_lr > 0.0) || !std::isfinite(base_lr)) throw Error("training: the learning rate must be > 0");
  if (step_size < 1) throw Error("training: the learning-rate step size must be >= 1 epoch");
  if (!(gamma > 0.0) || !std::isfinite(gamma)) throw Error("training: the learning-rate gamma must be > 0");
}

void StepLrSchedule::step() {
  // StepLR.get_lr: lr * gamma when last_epoch is a positive multiple of step_size, else unchanged.
  ++last_epoch_;
  if (last_epoch_ % step_size_ == 0) lr_ *= gamma_;
}

PyValue StepLrSchedule::toValue() const {
  PyValue::Dict d;
  d.set("step_size", PyValue::integer(step_size_));
  d.set("gamma", PyValue::real(gamma_));
  d.set("base_lrs", PyValue::list({PyValue::real(base_lr_)}));
  d.set("last_epoch", PyValue::integer(last_epoch_));
  d.set("verbose", PyValue::boolean(false));
  d.set("_step_count", PyValue::integer(last_epoch_ + 1));
  d.set("_get_lr_called_within_step", PyValue::boolean(false));
  d.set("_last_lr", PyValue::list({PyValue::real(lr_)}));
  return PyValue::dict(std::move(d));
}

StepLrSchedule StepLrSchedule::fromValue(const PyValue& value, const std::string& source) {
  const std::string where = source + ": 'scheduler'";
  if (!value.isDict()) throw Error::at(where, "a " + value.typeName() + ", not a StepLR state dict");
  try {
    const PyValue& base = value.at("base_lrs");
    const PyValue& last = value.at("_last_lr");
    if (base.items().size() != 1 || last.items().size() != 1)
      throw Error("one parameter group expected, base_lrs has " + std::to_string(base.items().size()));
    StepLrSchedule s(base.items()[0].asFloat(), static_cast<int>(value.at("step_size").asInt()),
                     value.at("gamma").asFloat());
    s.last_epoch_ = value.at("last_epoch").asInt();
    if (s.last_epoch_ < 0) throw Error("last_epoch " + std::to_string(s.last_epoch_) + " is negative");
    s.lr_ = last.items()[0].asFloat();
    if (!(s.lr_ > 0.0) || !std::isfinite(s.lr_)) throw Error("_last_lr is not a positive number");
    return s;
  } catch (const Error& e) {
    throw Error::at(where, e.what());
  }
}

}  // namespace lcpr
