#pragma once
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace lcpr {

/// The k nearest database entries of each of a batch of queries, as a nearest-neighbour search
/// returns them (FAISS's layout). Distances are squared Euclidean (L2^2) distances between
/// descriptors, FAISS's convention for METRIC_L2 and what the reference's F1 threshold sweep
/// runs over; every producer and consumer in lcpr keeps to that.
struct TopK {
  std::size_t num_queries = 0;
  std::size_t k = 0;
  std::vector<std::int64_t>
      ids;  ///< num_queries x k, row-major, nearest first; -1 where the database has fewer than k entries
  std::vector<float> distances;  ///< num_queries x k, squared L2, ascending per row; +inf where the id is -1

  TopK() = default;
  TopK(std::size_t queries, std::size_t neighbours)
      : num_queries(queries),
        k(neighbours),
        ids(queries * neighbours, -1),
        distances(queries * neighbours, std::numeric_limits<float>::infinity()) {}

  std::int64_t id(std::size_t query, std::size_t rank) const { return ids[query * k + rank]; }
  float distance(std::size_t query, std::size_t rank) const { return distances[query * k + rank]; }
};

}  // namespace lcpr
