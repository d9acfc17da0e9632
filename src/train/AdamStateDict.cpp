#include "train/AdamStateDict.hpp"

#include <memory>

#include "core/Error.hpp"

namespace lcpr {
namespace {

std::string keyOf(const torch::Tensor& p) {
  return c10::guts::to_string(p.unsafeGetTensorImpl());
}

std::string shapeText(const torch::Tensor& t) {
  std::string s;
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? "x" : "") + std::to_string(t.size(i));
  return s.empty() ? "scalar" : s;
}

torch::Tensor momentOf(const PyValue& entry, const char* name, const torch::Tensor& param,
                       std::size_t index) {
  const torch::Tensor& t = entry.at(name).asTensor();
  if (!t.sizes().equals(param.sizes()))
    throw Error("state " + std::to_string(index) + " '" + name + "' has shape " + shapeText(t) +
                ", its parameter " + shapeText(param));
  // In the parameter's memory layout (a run resumed on a CPU whose training layout differs from
  // the one it was saved on), so that FusedAdam streams parameter and moments alike.
  return torch::empty_like(param, torch::MemoryFormat::Preserve).copy_(t);
}

}  // namespace

PyValue AdamStateDict::of(const torch::optim::Adam& optimizer, const std::vector<torch::Tensor>& params,
                          double initial_lr) {
  PyValue::Dict state;
  for (std::size_t i = 0; i < params.size(); ++i) {
    const auto it = optimizer.state().find(keyOf(params[i]));
    if (it == optimizer.state().end()) continue;  // never stepped (PyTorch leaves it out too)
    const auto& s = static_cast<const torch::optim::AdamParamState&>(*it->second);
    PyValue::Dict entry;
    entry.set("step", PyValue::tensor(torch::tensor(static_cast<float>(s.step()))));
    entry.set("exp_avg", PyValue::tensor(s.exp_avg().detach()));
    entry.set("exp_avg_sq", PyValue::tensor(s.exp_avg_sq().detach()));
    state.set(PyValue::integer(static_cast<std::int64_t>(i)), PyValue::dict(std::move(entry)));
  }
  const auto& o = static_cast<const torch::optim::AdamOptions&>(optimizer.param_groups().at(0).options());
  PyValue::Dict group;
  group.set("lr", PyValue::real(o.lr()));
  group.set("betas",
            PyValue::tuple({PyValue::real(std::get<0>(o.betas())), PyValue::real(std::get<1>(o.betas()))}));
  group.set("eps", PyValue::real(o.eps()));
  group.set("weight_decay", PyValue::real(o.weight_decay()));
  group.set("amsgrad", PyValue::boolean(o.amsgrad()));
  group.set("maximize", PyValue::boolean(false));
  group.set("foreach", PyValue::none());
  group.set("capturable", PyValue::boolean(false));
  group.set("differentiable", PyValue::boolean(false));
  group.set("fused", PyValue::boolean(false));
  group.set("initial_lr", PyValue::real(initial_lr));
  std::vector<PyValue> ids;
  for (std::size_t i = 0; i < params.size(); ++i)
    ids.push_back(PyValue::integer(static_cast<std::int64_t>(i)));
  group.set("params", PyValue::list(std::move(ids)));
  PyValue::Dict root;
  root.set("state", PyValue::dict(std::move(state)));
  root.set("param_groups", PyValue::list({PyValue::dict(std::move(group))}));
  return PyValue::dict(std::move(root));
}

void AdamStateDict::load(torch::optim::Adam& optimizer, const std::vector<torch::Tensor>& params,
                         const PyValue& value, const std::string& source) {
  const std::string where = source + ": 'optimizer'";
  try {
    const auto& groups = value.at("param_groups").items();
    if (groups.size() != 1) throw Error(std::to_string(groups.size()) + " parameter groups, expected 1");
    const PyValue& group = groups[0];
    if (group.at("params").items().size() != params.size())
      throw Error("the optimiser holds " + std::to_string(group.at("params").items().size()) +
                  " parameters, the network " + std::to_string(params.size()));
    if (group.at("amsgrad").asBool()) throw Error("amsgrad state is not supported");
    const auto& betas = group.at("betas").items();
    if (betas.size() != 2) throw Error("'betas' must hold two numbers");
    // Build everything first, then swap it in: a bad entry changes nothing.
    std::vector<std::pair<std::string, std::unique_ptr<torch::optim::AdamParamState>>> states;
    for (const auto& [k, entry] : value.at("state").asDict().items) {
      const std::int64_t i = k.asInt();
      if (i < 0 || static_cast<std::size_t>(i) >= params.size())
        throw Error("state index " + std::to_string(i) + " is outside " + std::to_string(params.size()) +
                    " parameters");
      const torch::Tensor& p = params[static_cast<std::size_t>(i)];
      auto s = std::make_unique<torch::optim::AdamParamState>();
      const PyValue& step = entry.at("step");
      s->step(step.isTensor() ? static_cast<int64_t>(step.asTensor().item<double>()) : step.asInt());
      s->exp_avg(momentOf(entry, "exp_avg", p, static_cast<std::size_t>(i)));
      s->exp_avg_sq(momentOf(entry, "exp_avg_sq", p, static_cast<std::size_t>(i)));
      states.emplace_back(keyOf(p), std::move(s));
    }
    auto& o = static_cast<torch::optim::AdamOptions&>(optimizer.param_groups().at(0).options());
    o.lr(group.at("lr").asFloat());
    o.betas({betas[0].asFloat(), betas[1].asFloat()});
    o.eps(group.at("eps").asFloat());
    o.weight_decay(group.at("weight_decay").asFloat());
    optimizer.state().clear();
    for (auto& [key, s] : states) optimizer.state()[key] = std::move(s);
  } catch (const Error& e) {
    throw Error::at(where, e.what());
  }
}

}  // namespace lcpr
