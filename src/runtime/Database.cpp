// lcpr::Database (include/lcpr/Database.hpp): the place database of lcpr index / lcpr query
// (retrieval/PlaceDatabase) behind the public types.
#include "lcpr/Database.hpp"

#include <utility>

#include "core/Error.hpp"
#include "retrieval/PlaceDatabase.hpp"

namespace lcpr {
namespace {

std::vector<Match> publicMatches(const std::vector<PlaceMatch>& matches) {
  std::vector<Match> out;
  out.reserve(matches.size());
  for (const PlaceMatch& m : matches) out.push_back({static_cast<std::size_t>(m.id), m.distance});
  return out;
}

/// Throws unless a descriptor has the database's dimension.
void checkLength(const std::vector<float>& descriptor, int dim) {
  if (descriptor.size() != static_cast<std::size_t>(dim))
    throw Error("descriptor: " + std::to_string(descriptor.size()) + " values, the database holds " +
                std::to_string(dim) + "-dimensional descriptors");
}

/// Throws unless `id` is an entry of a database of `size` entries.
void checkId(const char* what, std::size_t id, std::size_t size) {
  if (id >= size)
    throw Error(std::string(what) + " " + std::to_string(id) + ": the database holds " +
                std::to_string(size) + " entries");
}

}  // namespace

struct Database::Impl {
  PlaceDatabase db;
};

Database::Database(int dim) : impl_(std::make_unique<Impl>(Impl{PlaceDatabase(dim)})) {}
Database::Database(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Database::~Database() = default;
Database::Database(Database&&) noexcept = default;
Database& Database::operator=(Database&&) noexcept = default;

void Database::add(const float* descriptors, const std::vector<Place>& places) {
  if (!descriptors && !places.empty())
    throw Error("descriptors: a null pointer for " + std::to_string(places.size()) + " places");
  std::vector<PlaceRecord> records;
  records.reserve(places.size());
  for (const Place& p : places) records.push_back({p.token, {p.x, p.y}, p.timestamp});
  impl_->db.add(descriptors, records);
}

void Database::add(const std::vector<float>& descriptor, const Place& place) {
  checkLength(descriptor, dim());
  add(descriptor.data(), {place});
}

std::vector<Match> Database::search(const std::vector<float>& descriptor, std::size_t k) const {
  checkLength(descriptor, dim());
  return publicMatches(impl_->db.query(descriptor.data(), k));
}

std::vector<std::vector<Match>> Database::search(const float* descriptors, std::size_t n,
                                                 std::size_t k) const {
  if (!descriptors && n > 0) throw Error("descriptors: a null pointer for " + std::to_string(n) + " queries");
  std::vector<std::vector<Match>> out;
  for (const std::vector<PlaceMatch>& m : impl_->db.query(descriptors, n, k)) out.push_back(publicMatches(m));
  return out;
}

std::size_t Database::size() const {
  return impl_->db.size();
}

int Database::dim() const {
  return impl_->db.dim();
}

Place Database::place(std::size_t id) const {
  checkId("place", id, size());
  const PlaceRecord& r = impl_->db.record(id);
  return {r.token, r.xy.x, r.xy.y, r.timestamp_us};
}

std::vector<float> Database::descriptor(std::size_t id) const {
  checkId("descriptor", id, size());
  const float* row = impl_->db.descriptors() + id * static_cast<std::size_t>(dim());
  return std::vector<float>(row, row + dim());
}

void Database::save(const std::string& path) const {
  impl_->db.save(path);
}

Database Database::load(const std::string& path) {
  return Database(std::make_unique<Impl>(Impl{PlaceDatabase::load(path)}));
}

}  // namespace lcpr
