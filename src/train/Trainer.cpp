#include "train/Trainer.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <iomanip>
#include <ostream>
#include <random>
#include <sstream>
#include <thread>

#include "checkpoint/CheckpointReader.hpp"
#include "checkpoint/CheckpointWriter.hpp"
#include "checkpoint/ReferenceCheckpoint.hpp"
#include "checkpoint/ResNetInit.hpp"
#include "checkpoint/StateDict.hpp"
#include "core/Error.hpp"
#include "core/RetrievalMatches.hpp"
#include "core/StopRequest.hpp"
#include "data/BoundedJson.hpp"
#include "data/FileBytes.hpp"
#include "data/LayoutCache.hpp"
#include "retrieval/PlaceIndex.hpp"
#include "train/AdamStateDict.hpp"
#include "train/Bf16Autocast.hpp"
#include "train/EpochPlan.hpp"
#include "train/FrameFailureText.hpp"
#include "train/ProgressBar.hpp"
#include "train/TrainingLayoutChoice.hpp"
#include "train/TrainingNetwork.hpp"
#include "train/TripletLoss.hpp"

namespace lcpr {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// CPU seconds of the calling thread: with --threads 1 the network runs on it alone, so per step
/// this is the step's compute time whatever else loads the machine.
double threadCpuSeconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

const std::vector<int> kRecallNs = {1, 5, 10, 20};

void putRecall(nlohmann::json& j, const RecallAtN& r) {
  for (std::size_t i = 0; i < r.ns.size(); ++i) j["recall@" + std::to_string(r.ns[i])] = 100.0 * r.recall[i];
  j["validation_queries"] = r.num_evaluated;
}

std::string recallText(const RecallAtN& r) {
  std::string s;
  for (std::size_t i = 0; i < r.ns.size(); ++i)
    s += (i ? " " : "") + std::string("R@") + std::to_string(r.ns[i]) + " " + fixed(100.0 * r.recall[i], 2);
  return s;
}

/// Which settings a resumed run must share with the run it continues (everything that changes
/// what is computed; threads, loader and checkpoint settings, the epoch count and the speed-ups
/// that change rounding only (layout, FusedAdam) may differ).
nlohmann::json protocolOf(const TrainSettings& s, const TrainingSpeedups& speedups, int world_size) {
  nlohmann::json p = {{"variant", variantName(s.model.variant)},
                      {"circular_padding", s.model.circular_padding},
                      {"image_size", {s.resolution.image_height, s.resolution.image_width}},
                      {"range_size", {s.resolution.range_height, s.resolution.range_width}},
                      {"positive_radius", s.positive_radius_m},
                      {"negative_radius", s.negative_radius_m},
                      {"negative_samples", s.mining.negative_samples},
                      {"closest_negatives", s.mining.closest_negatives},
                      {"max_negatives", s.mining.max_negatives},
                      {"margin", s.mining.margin},
                      {"adam", {s.adam_beta1, s.adam_beta2, s.adam_eps}},
                      {"optimise_cache", s.optimise_cache},
                      {"cache_batch", s.cache_batch},
                      {"queries_per_step", s.accumulate * world_size},
                      {"seed", s.seed}};
  if (speedups.bf16_autocast) p["train_precision"] = "bf16";  // absent for fp32 (older runs resume)
  if (s.freeze_batchnorm) p["batchnorm"] = "frozen";  // absent for the reference's (older runs resume)
  if (s.shuffled_positives) p["shuffled_positives"] = true;
  if (s.shuffled_places) p["shuffled_places"] = true;
  return p;
}

/// Every BatchNorm of `net` in eval mode: it normalises with its running statistics (and no longer
/// updates them) while its weight and bias still learn.
void freezeBatchNorm(torch::nn::Module& net) {
  for (const auto& m : net.modules(/*include_self=*/false))
    if (m->as<torch::nn::BatchNorm1d>() || m->as<torch::nn::BatchNorm2d>()) m->eval();
}

}  // namespace

Trainer::Trainer(const TrainSettings& settings, DistributedContext& dist, std::ostream& out,
                 std::ostream& warnings)
    : settings_(settings), dist_(dist), out_(out), warnings_(warnings), rng_(settings.seed) {
  settings_.check();
  speedups_ = settings_.speedups();
  tty_ = ProgressBar::stdoutIsTty();
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  at::set_num_threads(settings_.threads > 0 ? settings_.threads : std::max(1, cores / dist_.worldSize()));

  data_ = TrainingData::load(settings_.dataroot, settings_.splits);
  std::vector<PlaceXY> database_xy = data_.database_xy, train_xy = data_.train_xy;
  if (settings_.shuffled_places) {  // the negative control: mining by wrong places
    std::mt19937_64 shuffle(settings_.seed ^ 0x5eed5eed5eedULL);
    std::shuffle(database_xy.begin(), database_xy.end(), shuffle);
    std::shuffle(train_xy.begin(), train_xy.end(), shuffle);
  }
  hoods_ = QueryNeighbourhoods::build(database_xy, train_xy, settings_.positive_radius_m,
                                      settings_.negative_radius_m);
  state_.negative_cache.assign(data_.train.size(), {});
  state_.fingerprint = fingerprint();
  state_.splits_digest = data_.digest;
  if (settings_.measure_layout) measureLayout();  // before the network: one of them in memory at a time
  buildNetwork();

  DescriptorPipelineSettings ps;
  ps.frames.loader.cameras.height = static_cast<int>(settings_.resolution.image_height);
  ps.frames.loader.cameras.width = static_cast<int>(settings_.resolution.image_width);
  ps.frames.loader.cameras.threads = 1;  // the loader threads run in parallel instead
  ps.frames.range.height = static_cast<int>(settings_.resolution.range_height);
  ps.frames.range.width = static_cast<int>(settings_.resolution.range_width);
  ps.batch_size = settings_.cache_batch;
  ps.loader_threads = settings_.loader_threads;
  ps.prefetch = 2 * settings_.cache_batch;
  ps.optimise = settings_.optimise_cache;
  ps.strict = false;  // strictness is applied after the ranks have gathered their failures
  pipeline_ = std::make_unique<DescriptorPipeline>(net_, ps);
  describer_ = std::make_unique<ShardedDescriber>(*pipeline_, dist_);
  sync_ = std::make_unique<GradientSync>(params_, net_->buffers(), dist_);

  const std::filesystem::path last = settings_.out / "last.pth.tar";
  if (dist_.isMain()) {
    if (!settings_.resume && std::filesystem::exists(last))
      throw Error::at(
          settings_.out.string(),
          "already holds a training run (last.pth.tar): --resume continues it; or choose another --out");
    files_ = std::make_unique<CheckpointFiles>(settings_.out, settings_.keep_checkpoints);
  }
  if (settings_.resume) {
    restore();
  } else {
    sync_->broadcastState();  // every rank starts from rank 0's weights, as DDP does
  }
  if (dist_.isMain()) {
    const std::filesystem::path log_path = settings_.out / "metrics.jsonl";
    const MetricsLog::Position at{state_.completed_epochs, state_.steps_done};
    if (!settings_.resume) std::filesystem::remove(log_path);
    log_ = std::make_unique<MetricsLog>(log_path, settings_.resume ? &at : nullptr);
  }
}

Trainer::~Trainer() = default;

std::string Trainer::fingerprint() const {
  return protocolOf(settings_, speedups_, dist_.worldSize()).dump();
}

void Trainer::measureLayout() {
  std::vector<std::uint8_t> chosen(2, 0);
  if (dist_.isMain()) {
    const std::filesystem::path cache = LayoutCache::defaultPath(TrainingLayoutChoice::cacheKind());
    const TrainingLayoutChoice c = TrainingLayoutChoice::choose(settings_.model, settings_.resolution,
                                                                2 + settings_.mining.max_negatives, speedups_,
                                                                settings_.conv_attention, cache);
    chosen = {c.speedups.channels_last, c.speedups.conv_attention};
    layout_ms_ = c.ms;
    std::string timings;
    for (const auto& [name, ms] : c.ms)
      timings +=
          (timings.empty() ? "" : ", ") + name + " " + std::to_string(std::llround(ms)) + " ms";
    out_ << "training layout " << (c.from_cache ? "measured earlier on this CPU" : "measured on this CPU")
         << ": " << TrainingLayoutChoice::layoutName(c.speedups) << " (a step: " << timings << ")"
         << (cache.empty() ? std::string("; not cached: no LCPR_CACHE_DIR, XDG_CACHE_HOME or HOME")
                           : (c.from_cache ? "; from " : "; cached in ") + cache.string())
         << "\n";
    speedups_.reason = "the fastest layout measured on this CPU (" + timings + ")" +
                       (speedups_.bf16_autocast ? "; bfloat16 autocast" : "");
  }
  if (dist_.enabled()) chosen = dist_.broadcastBytes(chosen);
  speedups_.channels_last = chosen.at(0) != 0;
  speedups_.conv_attention = chosen.at(1) != 0;
}

void Trainer::buildNetwork() {
  torch::manual_seed(settings_.seed);
  net_ = LcprNet(settings_.model);
  if (!settings_.pretrained.empty()) {
    const ResNetInit::Report r = ResNetInit::applyFile(*net_, settings_.pretrained);
    if (dist_.isMain())
      out_ << "initialised " << r.image_keys << " image-branch and " << r.lidar_keys
           << " LiDAR-branch entries from " << settings_.pretrained.string() << "\n";
  }
  prepareForTraining(*net_, speedups_);  // before the first step: Adam's moments take the layout
  params_ = net_->parameters();
  optimizer_ = makeAdam(speedups_, params_,
                        torch::optim::AdamOptions(settings_.lr)
                            .betas({settings_.adam_beta1, settings_.adam_beta2})
                            .eps(settings_.adam_eps));
  schedule_ = std::make_unique<StepLrSchedule>(settings_.lr, settings_.lr_step_size, settings_.lr_gamma);
  if (settings_.init.empty()) return;
  const CheckpointReader::Result file = CheckpointReader::read(settings_.init);
  StateDict::load(*net_, file.root, settings_.init.string());
  if (settings_.init_scheduler) {
    // The reference's resume_path + resume_scheduler: its epoch count and schedule, a fresh Adam.
    const ReferenceCheckpoint ck = ReferenceCheckpoint::fromValue(file.root, settings_.init.string());
    *schedule_ = StepLrSchedule::fromValue(ck.scheduler, settings_.init.string());
    state_.completed_epochs = ck.epoch;
  }
  if (dist_.isMain())
    out_ << "initialised the network from " << settings_.init.string()
         << (settings_.init_scheduler ? " (continuing its epoch count and schedule)" : "") << "\n";
}

void Trainer::restore() {
  const std::filesystem::path path = settings_.out / "last.pth.tar";
  const std::string src = path.string();
  std::vector<std::uint8_t> bytes;
  if (dist_.isMain()) {
    if (!std::filesystem::exists(path)) throw Error::at(src, "nothing to resume: the file does not exist");
    bytes = readFileBytes(path);
  }
  bytes = dist_.broadcastBytes(bytes);  // ranks on other machines need not see rank 0's disk
  const CheckpointReader::Result file = CheckpointReader::parse(bytes.data(), bytes.size(), src);
  const ReferenceCheckpoint ck = ReferenceCheckpoint::fromValue(file.root, src);
  const PyValue* optimizer = file.root.find("optimizer");
  const PyValue* train = file.root.find("lcpr_train");
  if (!optimizer || !train)
    throw Error::at(src,
                    "has no 'optimizer' / 'lcpr_train' state, so it cannot be resumed exactly "
                    "(--init starts from its weights)");
  TrainState state = TrainState::fromValue(*train, src, data_.train.size(), data_.database.size());
  // The checkpoint's settings, bounded in depth because they are copied below (a copy recurses
  // once per level); text that is not JSON compares as different settings.
  nlohmann::json was;
  try {
    was = parseBoundedJson(state.fingerprint.data(), state.fingerprint.size(), src);
  } catch (const Error&) {
    was = nullptr;
  }
  const nlohmann::json now = nlohmann::json::parse(state_.fingerprint);
  if (was.is_object()) was.erase("channels_last");  // older runs recorded the layout (rounding only)
  if (was != now) {
    std::string diff;
    const auto text = [](const nlohmann::json& j, const std::string& k) {
      return j.is_object() && j.contains(k) ? j[k].dump() : std::string("?");
    };
    nlohmann::json keys = now;
    if (was.is_object()) keys.update(was);
    for (const auto& [k, v] : keys.items())
      if (text(was, k) != text(now, k))
        diff += (diff.empty() ? "" : ", ") + k + " (was " + text(was, k) + ", now " + text(now, k) + ")";
    throw Error::at(src, "was written with other settings: " + diff);
  }
  if (state.splits_digest != state_.splits_digest)
    throw Error::at(src, "was trained on other splits than " + settings_.splits.string());
  if (ck.epoch != state.completed_epochs) throw Error::at(src, "'epoch' disagrees with its training state");
  StateDict::load(*net_, ck.net, src);
  AdamStateDict::load(*optimizer_, params_, *optimizer, src);
  *schedule_ = StepLrSchedule::fromValue(ck.scheduler, src);
  const TrainSettings::ScheduleGiven& given = settings_.schedule_given;
  if ((given.lr && schedule_->baseLr() != settings_.lr) ||
      (given.step_size && schedule_->stepSize() != settings_.lr_step_size) ||
      (given.gamma && schedule_->gamma() != settings_.lr_gamma)) {
    std::ostringstream msg;
    msg << "continues a run with lr " << schedule_->baseLr() << ", step_size " << schedule_->stepSize()
        << ", gamma " << schedule_->gamma() << "; the";
    if (given.lr) msg << " lr " << settings_.lr;
    if (given.step_size) msg << " step_size " << settings_.lr_step_size;
    if (given.gamma) msg << " gamma " << settings_.lr_gamma;
    msg << " given would be ignored (--resume keeps the run's schedule; --init starts a new one from "
           "its weights)";
    throw Error::at(src, msg.str());
  }
  rng_.setState(state.rng_state, src);
  if (state.torch_rng_state.defined()) {
    auto gen = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(gen.mutex());
    gen.set_state(state.torch_rng_state);
  }
  state_ = std::move(state);
  last_written_ = "epoch " + std::to_string(state_.completed_epochs) +
                  (state_.steps_done ? " + " + std::to_string(state_.steps_done) + " steps" : "");
  if (dist_.isMain())
    out_ << "resuming " << src << ": " << last_written_ << " done, lr " << schedule_->lr() << "\n";
}

void Trainer::logLine(const nlohmann::json& line) {
  if (!log_) return;
  try {
    log_->write(line);
  } catch (const Error& e) {
    if (!log_failed_) warnings_ << "lcpr: warning: " << e.what() << "; training goes on\n";
    log_failed_ = true;
  }
}

void Trainer::reportFailures(const std::vector<FrameFailure>& failures, std::int64_t epoch, std::int64_t step,
                             const std::string& phase) {
  failed_frames_ += failures.size();
  if (!dist_.isMain()) return;
  for (const FrameFailure& f : failures) {
    warnings_ << "lcpr: warning: " << phase << ": frame " << f.token << " skipped: " << f.message << "\n";
    logLine({{"kind", "frame_failure"},
             {"phase", phase},
             {"epoch", epoch},
             {"step", step},
             {"token", f.token},
             {"message", f.message}});
  }
}

SharedDescriptors Trainer::describe(const std::vector<const SampleRecord*>& samples,
                                    const std::string& label) {
  std::unique_ptr<ProgressBar> bar;
  if (dist_.isMain()) {
    const std::size_t world = static_cast<std::size_t>(dist_.worldSize());
    const std::size_t shard = std::min(samples.size(), (samples.size() + world - 1) / world);
    bar = std::make_unique<ProgressBar>(out_, tty_, label, shard, "frame");
  }
  SharedDescriptors d = describer_->describe(samples, settings_.strict, [&](const DescriptorProgress& p) {
    if (bar) bar->update(p.done, p.failed ? std::to_string(p.failed) + " failed" : "");
    // One process stops here at once; ranks of a data-parallel run agree on stopping after a step.
    if (!dist_.enabled())
      throwIfStopRequested("training stopped while describing frames (" + label + "); " + keptText());
  });
  if (bar) bar->finish();
  return d;
}

RecallAtN Trainer::validateInitial() {
  const std::optional<RecallAtN> r = validate(0);
  if (!r) throw Error::at(settings_.splits.string(), "has no validation query to validate with");
  nlohmann::json line = {{"kind", "validation"}, {"epoch", 0}};
  putRecall(line, *r);
  logLine(line);
  return *r;
}

std::optional<RecallAtN> Trainer::validate(std::int64_t epoch) {
  if (data_.validation.empty()) return std::nullopt;
  const std::string label =
      "epoch " + std::to_string(epoch) + "/" + std::to_string(settings_.epochs) + " validation";
  SharedDescriptors db = describe(data_.database, label + ": database");
  SharedDescriptors vq = describe(data_.validation, label + ": queries");
  reportFailures(db.failures, epoch, 0, "validation");
  reportFailures(vq.failures, epoch, 0, "validation");
  state_.totals.failed_frames += db.failures.size() + vq.failures.size();
  // Only described frames take part; failed queries are left out (and were reported).
  std::vector<std::int64_t> db_ids;
  std::vector<float> rows;
  const DescriptorRows d = db.rows();
  for (std::size_t i = 0; i < d.rows; ++i)
    if (d.isValid(i)) {
      db_ids.push_back(static_cast<std::int64_t>(i));
      rows.insert(rows.end(), d.row(i), d.row(i) + d.dim);
    }
  if (db_ids.empty()) throw Error("validation: no database frame could be described");
  PlaceIndex index(static_cast<int>(d.dim));
  index.add(rows.data(), db_ids.size());
  rows.clear();
  std::vector<PlaceXY> query_xy;
  const DescriptorRows q = vq.rows();
  for (std::size_t i = 0; i < q.rows; ++i)
    if (q.isValid(i)) {
      rows.insert(rows.end(), q.row(i), q.row(i) + q.dim);
      query_xy.push_back(data_.validation_xy[i]);
    }
  if (query_xy.empty()) {
    if (dist_.isMain())
      warnings_ << "lcpr: warning: " << label << ": no validation frame could be described\n";
    return std::nullopt;
  }
  TopK top = index.search(rows.data(), query_xy.size(), static_cast<std::size_t>(kRecallNs.back()));
  for (std::int64_t& id : top.ids)
    if (id >= 0) id = db_ids[static_cast<std::size_t>(id)];
  const RetrievalMatches matches =
      matchRetrievals(top, query_xy, data_.database_xy, settings_.positive_radius_m);
  const RecallAtN recall = computeRecallAtN(matches, kRecallNs);
  fresh_database_ = std::move(db);
  if (dist_.isMain())
    out_ << label << ": " << recallText(recall) << " (" << recall.num_evaluated << " queries)\n";
  return recall;
}

void Trainer::beginEpoch(std::int64_t epoch) {
  const auto t0 = Clock::now();
  for (auto& g : optimizer_->param_groups())
    static_cast<torch::optim::AdamOptions&>(g.options()).lr(schedule_->lr());
  const std::string label =
      "epoch " + std::to_string(epoch) + "/" + std::to_string(settings_.epochs) + " cache";
  SharedDescriptors db =
      fresh_database_ ? std::move(*fresh_database_) : describe(data_.database, label + ": database");
  fresh_database_.reset();
  const SharedDescriptors tq = describe(data_.train, label + ": training queries");
  reportFailures(db.failures, epoch, 0, "cache");
  reportFailures(tq.failures, epoch, 0, "cache");
  state_.totals = EpochTotals{};
  state_.totals.failed_frames = db.failures.size() + tq.failures.size();
  EpochPlan plan = planEpoch(db.rows(), tq.rows(), hoods_, state_.negative_cache, rng_, settings_.mining);
  if (settings_.shuffled_positives && plan.triplets.size() > 1) {  // the negative control
    const std::uint32_t first = plan.triplets.front().positive;
    for (std::size_t i = 0; i + 1 < plan.triplets.size(); ++i)
      plan.triplets[i].positive = plan.triplets[i + 1].positive;
    plan.triplets.back().positive = first;
  }
  state_.rng_state = rng_.state();
  state_.steps_done = 0;
  if (dist_.isMain())
    out_ << "epoch " << epoch << "/" << settings_.epochs << ": lr " << schedule_->lr() << ", "
         << plan.triplets.size() << " of " << plan.order.size()
         << " training queries used (skipped: " << plan.skipped_no_violation
         << " no negative within the margin, " << plan.skipped_no_positive << " no positive, "
         << plan.skipped_invalid_query << " unreadable); cache " << fixed(secondsSince(t0), 1) << " s\n";
  state_.plan = std::move(plan);
}

bool Trainer::trainEpoch(std::int64_t epoch) {
  const EpochPlan& plan = *state_.plan;
  const std::size_t per_rank = static_cast<std::size_t>(settings_.accumulate);
  const std::size_t per_step = per_rank * static_cast<std::size_t>(dist_.worldSize());
  const std::int64_t steps = static_cast<std::int64_t>((plan.triplets.size() + per_step - 1) / per_step);
  std::vector<TripletFrames> mine;
  for (std::int64_t s = state_.steps_done; s < steps; ++s)
    for (std::size_t a = 0; a < per_rank; ++a) {
      const std::size_t i =
          static_cast<std::size_t>(s) * per_step + static_cast<std::size_t>(dist_.rank()) * per_rank + a;
      if (i >= plan.triplets.size()) break;
      const PlannedTriplet& t = plan.triplets[i];
      TripletFrames f;
      for (std::uint32_t n : t.negatives) f.samples.push_back(data_.database[n]);
      f.samples.push_back(data_.database[t.positive]);
      f.samples.push_back(data_.train[t.query]);
      mine.push_back(std::move(f));
    }
  TripletPrefetcher prefetcher(pipeline_->preparer(), settings_.resolution, speedups_.channels_last,
                               std::move(mine), settings_.loader_threads,
                               static_cast<std::size_t>(settings_.prefetch_steps) * per_rank);
  net_->train();
  if (settings_.freeze_batchnorm) freezeBatchNorm(*net_);
  net_->setChannelsLast(speedups_.channels_last);
  std::unique_ptr<ProgressBar> bar;
  if (dist_.isMain())
    bar = std::make_unique<ProgressBar>(
        out_, tty_, "epoch " + std::to_string(epoch) + "/" + std::to_string(settings_.epochs),
        static_cast<std::size_t>(steps), "step", static_cast<std::size_t>(state_.steps_done));
  for (std::int64_t s = state_.steps_done; s < steps; ++s) {
    trainStep(epoch, s, steps, prefetcher);
    if (bar) {
      const EpochTotals& t = state_.totals;
      bar->update(static_cast<std::size_t>(s + 1),
                  t.queries ? "loss " + fixed(t.loss_sum / static_cast<double>(t.queries), 4) : "");
    }
    if (stop_requested_) {  // a signal: keep this step's work, then stop
      if (bar && tty_) out_ << "\n";
      writeCheckpoint(false);
      throw Interrupted(stopSignal() != 0 ? stopSignal() : SIGTERM,
                        "training stopped in epoch " + std::to_string(epoch) + " after step " +
                            std::to_string(s + 1) + " of " + std::to_string(steps) + "; " + keptText());
    }
    if (settings_.max_steps > 0 && ++steps_this_run_ >= settings_.max_steps) {
      stopped_ = true;
      if (s + 1 < steps) {
        if (bar && tty_) out_ << "\n";
        writeCheckpoint(false);
        return false;
      }
    }
  }
  if (bar)
    bar->finish(state_.totals.queries ? "loss " + fixed(state_.totals.loss_sum / state_.totals.queries, 4)
                                      : "");
  return true;
}

void Trainer::trainStep(std::int64_t epoch, std::int64_t step, std::int64_t steps,
                        TripletPrefetcher& prefetcher) {
  const auto t0 = Clock::now();
  const double cpu0 = threadCpuSeconds();
  const std::size_t per_rank = static_cast<std::size_t>(settings_.accumulate);
  const std::size_t per_step = per_rank * static_cast<std::size_t>(dist_.worldSize());
  const std::size_t n = state_.plan->triplets.size();
  optimizer_->zero_grad();
  StepCounts local;
  std::vector<FrameFailure> failures;
  double wait = 0.0;
  for (std::size_t a = 0; a < per_rank; ++a) {
    const std::size_t i =
        static_cast<std::size_t>(step) * per_step + static_cast<std::size_t>(dist_.rank()) * per_rank + a;
    if (i >= n) break;
    const auto w0 = Clock::now();
    TripletInput in = prefetcher.next();
    wait += secondsSince(w0);
    if (!in.batch) {
      ++local.failed;
      failures.insert(failures.end(), in.failures.begin(), in.failures.end());
      continue;
    }
    // One batch: negatives, positive, query (the reference's layout), in train mode.
    torch::Tensor descriptors;
    {
      const Bf16Autocast autocast(speedups_.bf16_autocast);
      descriptors = net_->forward(in.batch->images, in.batch->lidar).to(torch::kFloat32);
    }
    const torch::Tensor loss = tripletLoss(descriptors, settings_.mining.margin);
    const double value = loss.item<double>();
    if (std::isnan(value)) {  // the reference's "something wrong!!!": skipped before backward
      ++local.nan;
      continue;
    }
    loss.backward();
    ++local.queries;
    local.loss_sum += value;
  }
  local.stop = stopSignal() != 0 ? 1.0 : 0.0;  // agreed on by every rank in the reduction
  const StepCounts total = sync_->reduce(local);
  if (total.stop > 0) stop_requested_ = true;
  if (total.failed > 0) {
    std::vector<FrameFailure> all;
    for (const std::string& text : dist_.allgatherText(encodeFrameFailures(failures)))
      decodeFrameFailures(text, all);
    reportFailures(all, epoch, step + 1, "training");
    state_.totals.failed_frames += all.size();
    if (settings_.strict)
      throw Error(all.empty() ? "a training frame could not be read" : all.front().message);
  }
  if (total.queries > 0) optimizer_->step();
  sync_->broadcastBuffers();
  fresh_database_.reset();
  const double seconds = secondsSince(t0);
  EpochTotals& t = state_.totals;
  ++t.steps;
  t.queries += static_cast<std::size_t>(total.queries);
  t.loss_sum += total.loss_sum;
  t.failed_triplets += static_cast<std::size_t>(total.failed);
  t.nan_losses += static_cast<std::size_t>(total.nan);
  t.step_seconds += seconds;
  state_.steps_done = step + 1;
  nlohmann::json line = {{"kind", "step"},
                         {"epoch", epoch},
                         {"step", step + 1},
                         {"steps", steps},
                         {"queries", total.queries},
                         {"lr", schedule_->lr()},
                         {"seconds", seconds},
                         {"wait_seconds", wait},
                         {"main_thread_cpu_seconds", threadCpuSeconds() - cpu0}};
  line["loss"] = total.queries > 0 ? nlohmann::json(total.loss_sum / total.queries) : nlohmann::json(nullptr);
  logLine(line);
  const bool by_steps =
      settings_.checkpoint_every_steps > 0 && (step + 1) % settings_.checkpoint_every_steps == 0;
  const bool by_time = settings_.checkpoint_every_minutes > 0.0 &&
                       secondsSince(last_checkpoint_time_) >= 60.0 * settings_.checkpoint_every_minutes;
  const bool stopping = settings_.max_steps > 0 && steps_this_run_ + 1 >= settings_.max_steps;
  if ((by_steps || by_time) && !stopping && step + 1 < steps) writeCheckpoint(false);
}

void Trainer::finishEpoch(std::int64_t epoch) {
  const double lr = schedule_->lr();
  const EpochPlan plan = std::move(*state_.plan);
  schedule_->step();
  for (auto& g : optimizer_->param_groups())
    static_cast<torch::optim::AdamOptions&>(g.options()).lr(schedule_->lr());
  state_.completed_epochs = epoch;
  state_.plan.reset();
  state_.steps_done = 0;
  const auto t0 = Clock::now();
  const std::optional<RecallAtN> recall = settings_.validate ? validate(epoch) : std::nullopt;
  const EpochTotals t = state_.totals;
  nlohmann::json summary = {
      {"kind", "epoch"},
      {"epoch", epoch},
      {"lr", lr},
      {"loss", t.queries ? nlohmann::json(t.loss_sum / t.queries) : nlohmann::json(nullptr)},
      {"queries", t.queries},
      {"steps", t.steps},
      {"training_queries", plan.order.size()},
      {"skipped_no_violation", plan.skipped_no_violation},
      {"skipped_no_positive", plan.skipped_no_positive},
      {"skipped_unreadable", plan.skipped_invalid_query + t.failed_triplets},
      {"nan_losses", t.nan_losses},
      {"failed_frames", t.failed_frames},
      {"mean_step_seconds", t.steps ? t.step_seconds / t.steps : 0.0},
      {"validation_seconds", recall ? secondsSince(t0) : 0.0}};
  if (recall) putRecall(summary, *recall);
  state_.history.push_back(summary);
  state_.totals = EpochTotals{};
  logLine(summary);
  if (dist_.isMain())
    out_ << "epoch " << epoch << "/" << settings_.epochs << " done: loss "
         << (t.queries ? fixed(t.loss_sum / t.queries, 4) : std::string("-")) << " over " << t.queries
         << " queries" << (recall ? ", validation " + recallText(*recall) : std::string()) << "\n";
  writeCheckpoint(true);
}

std::string Trainer::keptText() const {
  if (!files_) return "nothing written";
  if (checkpoint_failed_)
    return "the last checkpoint could not be written; " + files_->last().string() +
           (last_written_.empty() ? " does not exist" : " holds " + last_written_);
  if (last_written_.empty()) return "no checkpoint was written yet";
  return files_->last().string() + " holds " + last_written_ + " (--resume goes on)";
}

void Trainer::writeCheckpoint(bool epoch_end) {
  last_checkpoint_time_ = Clock::now();
  if (!dist_.isMain()) return;
  {
    auto gen = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(gen.mutex());
    state_.torch_rng_state = gen.get_state();
  }
  ReferenceCheckpoint ck;
  ck.epoch = state_.completed_epochs;
  ck.net = StateDict::of(*net_, /*ordered=*/true);
  ck.scheduler = schedule_->toValue();
  ck.extra = {{"optimizer", AdamStateDict::of(*optimizer_, params_, schedule_->baseLr())},
              {"lcpr_train", state_.toValue()}};
  const std::string what = "epoch " + std::to_string(state_.completed_epochs) +
                           (state_.steps_done ? " + " + std::to_string(state_.steps_done) + " steps" : "");
  try {
    const PyValue value = ck.toValue();
    const auto produce = [&](const ByteSink& sink) { CheckpointWriter::serializeTo(value, sink); };
    if (epoch_end)
      files_->writeEpoch(state_.completed_epochs, produce);
    else
      files_->writeLast(produce);
    checkpoint_failed_ = false;
    last_written_ = what;
    logLine({{"kind", "checkpoint"},
             {"epoch", state_.completed_epochs + (epoch_end ? 0 : 1)},
             {"step", state_.steps_done},
             {"path", (epoch_end ? files_->epochFile(state_.completed_epochs) : files_->last()).string()}});
  } catch (const Error& e) {
    checkpoint_failed_ = true;
    warnings_ << "lcpr: warning: checkpoint of " << what << " not written: " << e.what() << "; "
              << files_->last().string()
              << (last_written_.empty() ? " does not exist yet"
                                        : " still holds " + last_written_ + ", intact")
              << "\n";
  }
}

TrainResult Trainer::run(bool validate_initial) {
  TrainResult result;
  if (dist_.isMain()) out_ << "training step: " << speedups_.name() << " (" << speedups_.reason << ")\n";
  if (dist_.isMain())
    logLine({{"kind", "run"},
             {"resumed", settings_.resume},
             {"world_size", dist_.worldSize()},
             {"threads", at::get_num_threads()},
             {"speedups", speedups_.name()},
             {"speedups_reason", speedups_.reason},
             {"training_layout_ms", layout_ms_},
             {"protocol", nlohmann::json::parse(state_.fingerprint)},
             {"epochs", settings_.epochs},
             {"lr", settings_.lr},
             {"lr_step_size", settings_.lr_step_size},
             {"lr_gamma", settings_.lr_gamma}});
  if (validate_initial && !settings_.resume && state_.history.empty()) {
    result.initial_recall = validateInitial();
    writeCheckpoint(true);  // checkpoints/LCPR_epoch_0.pth.tar: the untrained network, for comparisons
  }
  for (std::int64_t epoch = state_.completed_epochs + 1; epoch <= settings_.epochs; ++epoch) {
    if (!state_.plan) beginEpoch(epoch);
    if (!trainEpoch(epoch)) break;
    finishEpoch(epoch);
    if (stopped_) break;
  }
  result.stopped_early = stopped_ && state_.completed_epochs < settings_.epochs;
  result.completed_epochs = state_.completed_epochs;
  result.history = state_.history;
  if (!state_.history.empty() && state_.history.back().contains("recall@1")) {
    RecallAtN r;
    r.ns = kRecallNs;
    for (int n : kRecallNs)
      r.recall.push_back(state_.history.back()["recall@" + std::to_string(n)].get<double>() / 100.0);
    // Checked before it is read: the history may come from a resumed checkpoint, and value() would
    // convert a float there to an integer with undefined behaviour.
    const nlohmann::json& last = state_.history.back();
    if (const auto q = last.find("validation_queries");
        q != last.end() && q->is_number_integer() && (q->is_number_unsigned() || q->get<std::int64_t>() >= 0))
      r.num_evaluated = q->get<std::size_t>();
    result.final_recall = r;
  }
  result.failed_frames = failed_frames_;
  result.checkpoint_failed = checkpoint_failed_;
  if (files_) result.last_checkpoint = files_->last();
  return result;
}

}  // namespace lcpr
