#include "retrieval/SyntheticDescriptors.hpp"

#include <cmath>
#include <random>

#include "core/Error.hpp"

namespace lcpr {
namespace {

void normalise(float* v, std::size_t d) {
  double s = 0;
  for (std::size_t j = 0; j < d; ++j) s += double(v[j]) * v[j];
  const float inv = static_cast<float>(1.0 / std::sqrt(s));
  for (std::size_t j = 0; j < d; ++j) v[j] *= inv;
}

}  // namespace

SyntheticDescriptors::SyntheticDescriptors(SyntheticDescriptorSettings settings) : settings_(settings) {
  if (settings_.num_centres == 0 || settings_.dim < 1)
    throw Error::at("synthetic descriptors", "need centres and dim >= 1");
  const std::size_t d = static_cast<std::size_t>(settings_.dim);
  centres_.resize(settings_.num_centres * d);
  std::mt19937_64 rng(settings_.seed);
  std::normal_distribution<float> normal;
  if (settings_.latent_dim > 0) {
    // centre = P z, P a random dim x m matrix, z ~ N(0, I_m).
    const std::size_t m = static_cast<std::size_t>(settings_.latent_dim);
    std::vector<float> basis(d * m), z(m);
    for (float& v : basis) v = normal(rng);
    for (std::size_t i = 0; i < settings_.num_centres; ++i) {
      for (float& v : z) v = normal(rng);
      for (std::size_t j = 0; j < d; ++j) {
        float s = 0;
        for (std::size_t l = 0; l < m; ++l) s += basis[j * m + l] * z[l];
        centres_[i * d + j] = s;
      }
    }
  } else {
    for (float& v : centres_) v = normal(rng);
  }
  for (std::size_t i = 0; i < settings_.num_centres; ++i) normalise(centres_.data() + i * d, d);
}

std::vector<float> SyntheticDescriptors::draw(std::size_t n, std::uint64_t stream) const {
  const std::size_t d = static_cast<std::size_t>(settings_.dim);
  std::vector<float> out(n * d);
  std::mt19937_64 rng(settings_.seed * 0x9E3779B97F4A7C15ULL + stream + 1);
  std::normal_distribution<float> normal;
  std::uniform_int_distribution<std::size_t> pick(0, settings_.num_centres - 1);
  const float scale = static_cast<float>(settings_.spread / std::sqrt(static_cast<double>(d)));
  for (std::size_t i = 0; i < n; ++i) {
    const float* c = centres_.data() + pick(rng) * d;
    float* v = out.data() + i * d;
    for (std::size_t j = 0; j < d; ++j) v[j] = c[j] + scale * normal(rng);
    normalise(v, d);
  }
  return out;
}

}  // namespace lcpr
