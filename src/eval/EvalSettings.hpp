#pragma once
#include "core/PlaceMetrics.hpp"
#include "eval/ExperimentSelection.hpp"
#include "pipeline/DescriptorPipeline.hpp"

namespace lcpr {

/// How an evaluation runs.
struct EvalSettings {
  DescriptorPipelineSettings pipeline;  ///< image / range sizes, batch, loader threads, strict
  ExperimentSelection experiments;      ///< which experiments (default: all of the paper's)
  PlaceMetricsSettings metrics;         ///< Recall@1/5/10/20, 9 m, the 1000-threshold sweep
};

}  // namespace lcpr
