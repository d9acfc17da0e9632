#include "train/TrainState.hpp"

#include <cstring>

#include "core/Error.hpp"

namespace lcpr {
namespace {

using Ragged = std::vector<std::vector<std::uint32_t>>;

torch::Tensor int64Tensor(const std::vector<std::int64_t>& v) {
  torch::Tensor t = torch::empty({static_cast<int64_t>(v.size())}, torch::kInt64);
  if (!v.empty()) std::memcpy(t.data_ptr<std::int64_t>(), v.data(), v.size() * sizeof(std::int64_t));
  return t;
}

/// A list of index lists as {'offsets': int64 (n + 1), 'values': int64}.
PyValue raggedValue(const Ragged& lists) {
  std::vector<std::int64_t> offsets{0}, values;
  for (const auto& l : lists) {
    values.insert(values.end(), l.begin(), l.end());
    offsets.push_back(static_cast<std::int64_t>(values.size()));
  }
  PyValue::Dict d;
  d.set("offsets", PyValue::tensor(int64Tensor(offsets)));
  d.set("values", PyValue::tensor(int64Tensor(values)));
  return PyValue::dict(std::move(d));
}

std::vector<std::int64_t> int64s(const PyValue& v, const std::string& what) {
  const torch::Tensor& t = v.asTensor();
  if (t.dim() != 1 || t.scalar_type() != torch::kInt64) throw Error(what + ": expected a 1-d int64 tensor");
  const torch::Tensor c = t.contiguous();
  const std::int64_t* p = c.data_ptr<std::int64_t>();
  return std::vector<std::int64_t>(p, p + c.numel());
}

std::vector<std::uint32_t> indices(const std::vector<std::int64_t>& v, std::size_t bound,
                                   const std::string& what) {
  std::vector<std::uint32_t> out;
  out.reserve(v.size());
  for (std::int64_t x : v) {
    if (x < 0 || static_cast<std::size_t>(x) >= bound)
      throw Error(what + ": index " + std::to_string(x) + " outside 0.." + std::to_string(bound - 1));
    out.push_back(static_cast<std::uint32_t>(x));
  }
  return out;
}

Ragged raggedFrom(const PyValue& v, std::size_t count, std::size_t bound, const std::string& what) {
  const std::vector<std::int64_t> offsets = int64s(v.at("offsets"), what + " offsets");
  const std::vector<std::uint32_t> values = indices(int64s(v.at("values"), what + " values"), bound, what);
  if (offsets.size() != count + 1 || offsets.front() != 0 ||
      offsets.back() != static_cast<std::int64_t>(values.size()))
    throw Error(what + ": " + std::to_string(offsets.size()) + " offsets do not describe " +
                std::to_string(count) + " lists of " + std::to_string(values.size()) + " values");
  Ragged out(count);
  for (std::size_t i = 0; i < count; ++i) {
    if (offsets[i + 1] < offsets[i]) throw Error(what + ": offsets decrease");
    out[i].assign(values.begin() + offsets[i], values.begin() + offsets[i + 1]);
  }
  return out;
}

PyValue jsonValue(const nlohmann::json& j) {
  if (j.is_null()) return PyValue::none();
  if (j.is_boolean()) return PyValue::boolean(j.get<bool>());
  if (j.is_number_integer()) return PyValue::integer(j.get<std::int64_t>());
  if (j.is_number()) return PyValue::real(j.get<double>());
  if (j.is_string()) return PyValue::string(j.get<std::string>());
  if (j.is_array()) {
    std::vector<PyValue> items;
    for (const auto& x : j) items.push_back(jsonValue(x));
    return PyValue::list(std::move(items));
  }
  PyValue::Dict d;
  for (const auto& [k, x] : j.items()) d.set(k, jsonValue(x));
  return PyValue::dict(std::move(d));
}

nlohmann::json jsonFrom(const PyValue& v) {
  switch (v.type()) {
    case PyValue::Type::None:
      return nullptr;
    case PyValue::Type::Bool:
      return v.asBool();
    case PyValue::Type::Int:
      return v.asInt();
    case PyValue::Type::Float:
      return v.asFloat();
    case PyValue::Type::String:
      return v.asString();
    case PyValue::Type::List:
    case PyValue::Type::Tuple: {
      nlohmann::json a = nlohmann::json::array();
      for (const PyValue& x : v.items()) a.push_back(jsonFrom(x));
      return a;
    }
    case PyValue::Type::Dict: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& [k, x] : v.asDict().items) o[k.asString()] = jsonFrom(x);
      return o;
    }
    default:
      throw Error("history: unexpected " + v.typeName());
  }
}

PyValue totalsValue(const EpochTotals& t) {
  PyValue::Dict d;
  d.set("steps", PyValue::integer(static_cast<std::int64_t>(t.steps)));
  d.set("queries", PyValue::integer(static_cast<std::int64_t>(t.queries)));
  d.set("loss_sum", PyValue::real(t.loss_sum));
  d.set("failed_triplets", PyValue::integer(static_cast<std::int64_t>(t.failed_triplets)));
  d.set("failed_frames", PyValue::integer(static_cast<std::int64_t>(t.failed_frames)));
  d.set("nan_losses", PyValue::integer(static_cast<std::int64_t>(t.nan_losses)));
  d.set("step_seconds", PyValue::real(t.step_seconds));
  return PyValue::dict(std::move(d));
}

std::size_t count(const PyValue& d, const char* key) {
  const std::int64_t v = d.at(key).asInt();
  if (v < 0) throw Error(std::string(key) + " is negative");
  return static_cast<std::size_t>(v);
}

EpochTotals totalsFrom(const PyValue& d) {
  EpochTotals t;
  t.steps = count(d, "steps");
  t.queries = count(d, "queries");
  t.loss_sum = d.at("loss_sum").asFloat();
  t.failed_triplets = count(d, "failed_triplets");
  t.failed_frames = count(d, "failed_frames");
  t.nan_losses = count(d, "nan_losses");
  t.step_seconds = d.at("step_seconds").asFloat();
  return t;
}

PyValue planValue(const EpochPlan& p) {
  std::vector<std::int64_t> order(p.order.begin(), p.order.end()), query, positive;
  Ragged negatives;
  for (const PlannedTriplet& t : p.triplets) {
    query.push_back(t.query);
    positive.push_back(t.positive);
    negatives.push_back(t.negatives);
  }
  PyValue::Dict d;
  d.set("order", PyValue::tensor(int64Tensor(order)));
  d.set("query", PyValue::tensor(int64Tensor(query)));
  d.set("positive", PyValue::tensor(int64Tensor(positive)));
  d.set("negatives", raggedValue(negatives));
  d.set("skipped_no_violation", PyValue::integer(static_cast<std::int64_t>(p.skipped_no_violation)));
  d.set("skipped_no_positive", PyValue::integer(static_cast<std::int64_t>(p.skipped_no_positive)));
  d.set("skipped_invalid_query", PyValue::integer(static_cast<std::int64_t>(p.skipped_invalid_query)));
  return PyValue::dict(std::move(d));
}

EpochPlan planFrom(const PyValue& v, std::size_t num_queries, std::size_t database_size) {
  EpochPlan p;
  p.order = indices(int64s(v.at("order"), "plan order"), num_queries, "plan order");
  const auto query = indices(int64s(v.at("query"), "plan query"), num_queries, "plan query");
  const auto positive = indices(int64s(v.at("positive"), "plan positive"), database_size, "plan positive");
  if (positive.size() != query.size()) throw Error("plan: query and positive counts differ");
  const Ragged negatives = raggedFrom(v.at("negatives"), query.size(), database_size, "plan negatives");
  for (std::size_t i = 0; i < query.size(); ++i) {
    if (negatives[i].empty()) throw Error("plan: triplet " + std::to_string(i) + " has no negative");
    p.triplets.push_back({query[i], positive[i], negatives[i]});
  }
  p.skipped_no_violation = count(v, "skipped_no_violation");
  p.skipped_no_positive = count(v, "skipped_no_positive");
  p.skipped_invalid_query = count(v, "skipped_invalid_query");
  return p;
}

}  // namespace

PyValue TrainState::toValue() const {
  PyValue::Dict d;
  d.set("format", PyValue::string("lcpr-train-state"));
  d.set("format_version", PyValue::integer(kFormatVersion));
  d.set("completed_epochs", PyValue::integer(completed_epochs));
  d.set("steps_done", PyValue::integer(steps_done));
  d.set("rng_state", PyValue::string(rng_state));
  d.set("torch_rng_state", torch_rng_state.defined() ? PyValue::tensor(torch_rng_state) : PyValue::none());
  d.set("negative_cache", raggedValue(negative_cache));
  d.set("plan", plan ? planValue(*plan) : PyValue::none());
  d.set("totals", totalsValue(totals));
  d.set("history", jsonValue(history));
  d.set("fingerprint", PyValue::string(fingerprint));
  d.set("splits_digest", PyValue::string(splits_digest));
  return PyValue::dict(std::move(d));
}

TrainState TrainState::fromValue(const PyValue& value, const std::string& source, std::size_t num_queries,
                                 std::size_t database_size) {
  const std::string where = source + ": 'lcpr_train'";
  try {
    if (value.at("format").asString() != "lcpr-train-state") throw Error("not an lcpr training state");
    if (value.at("format_version").asInt() != kFormatVersion)
      throw Error("format version " + std::to_string(value.at("format_version").asInt()) +
                  ", this lcpr reads " + std::to_string(kFormatVersion));
    TrainState s;
    s.completed_epochs = value.at("completed_epochs").asInt();
    s.steps_done = value.at("steps_done").asInt();
    if (s.completed_epochs < 0 || s.steps_done < 0) throw Error("negative epoch or step count");
    s.rng_state = value.at("rng_state").asString();
    const PyValue& trng = value.at("torch_rng_state");
    if (!trng.isNone()) s.torch_rng_state = trng.asTensor();
    s.negative_cache = raggedFrom(value.at("negative_cache"), num_queries, database_size, "negative cache");
    if (!value.at("plan").isNone()) s.plan = planFrom(value.at("plan"), num_queries, database_size);
    if (s.steps_done > 0 && !s.plan) throw Error("steps done in an epoch without its plan");
    s.totals = totalsFrom(value.at("totals"));
    s.history = jsonFrom(value.at("history"));
    s.fingerprint = value.at("fingerprint").asString();
    s.splits_digest = value.at("splits_digest").asString();
    return s;
  } catch (const Error& e) {
    throw Error::at(where, e.what());
  }
}

}  // namespace lcpr
