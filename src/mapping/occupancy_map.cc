#include "quadstep/mapping/occupancy_map.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "quadstep/core/error.h"

namespace quadstep::mapping {
namespace {

constexpr size_t kInitialCapacity = size_t{1} << 15;

size_t hash_slot(uint32_t key, int shift) {
  return static_cast<size_t>((static_cast<uint64_t>(key) * 0x9E3779B97F4A7C15ull) >> shift);
}

}  // namespace

OccupancyMapParams OccupancyMapParams::from_config(const Config& cfg) {
  OccupancyMapParams p;
  const std::string s = "mapping.occupancy.";
  p.resolution = cfg.get_positive(s + "resolution");
  p.prob_hit = cfg.get_positive(s + "prob_hit");
  p.prob_miss = cfg.get_positive(s + "prob_miss");
  p.clamp_min = cfg.get_positive(s + "clamp_min");
  p.clamp_max = cfg.get_positive(s + "clamp_max");
  p.clear_distance = cfg.get<double>(s + "clear_distance");
  p.surface_margin = cfg.get<double>(s + "surface_margin");
  p.change_tolerance = cfg.get<double>(s + "change_tolerance");
  p.max_points_per_voxel = cfg.get<int>(s + "max_points_per_voxel");
  p.min_hits = cfg.get<int>(s + "min_hits");
  const std::string file = cfg.file_of(s + "resolution");
  if (!(p.prob_hit > 0.5 && p.prob_hit < 1.0))
    throw_input_error(file, 0, s + "prob_hit", "must lie in (0.5, 1)");
  if (!(p.prob_miss > 0.0 && p.prob_miss < 0.5))
    throw_input_error(file, 0, s + "prob_miss", "must lie in (0, 0.5)");
  if (!(p.clamp_min < 0.5 && p.clamp_max > 0.5 && p.clamp_max < 1.0))
    throw_input_error(file, 0, s + "clamp_min", "need clamp_min < 0.5 < clamp_max < 1");
  if (p.clear_distance < 0 || p.surface_margin < 0 || p.change_tolerance < 0)
    throw_input_error(file, 0, s + "clear_distance",
                      "clear_distance, surface_margin and change_tolerance must be >= 0");
  if (p.max_points_per_voxel < 1 || p.max_points_per_voxel > 60000)
    throw_input_error(file, 0, s + "max_points_per_voxel", "must lie in [1, 60000]");
  if (p.min_hits < 1 || p.min_hits > 255)
    throw_input_error(file, 0, s + "min_hits", "must lie in [1, 255]");
  return p;
}

Vec3 OccupancyMap::Voxel::mean(double res, int kx, int ky) const {
  const double inv = n > 0 ? 1.0 / n : 0.0;
  return Vec3((kx + 0.5) * res + sum[0] * inv, (ky + 0.5) * res + sum[1] * inv,
              (kz + 0.5) * res + sum[2] * inv);
}

const OccupancyMap::Voxel* OccupancyMap::Column::top() const {
  for (int i = 0; i < count; ++i)
    if (v[i].occupied) return &v[i];
  return nullptr;
}

OccupancyMap::OccupancyMap(const OccupancyMapParams& p)
    : p_(p), tree_(std::make_unique<octomap::OcTree>(p.resolution)) {
  tree_->setProbHit(p_.prob_hit);
  tree_->setProbMiss(p_.prob_miss);
  tree_->setClampingThresMin(p_.clamp_min);
  tree_->setClampingThresMax(p_.clamp_max);
  grow(kInitialCapacity);
}

OccupancyMap::~OccupancyMap() = default;

OccupancyMap::Column* OccupancyMap::find(uint32_t key) {
  const size_t mask = slots_.size() - 1;
  for (size_t i = hash_slot(key, shift_);; i = (i + 1) & mask) {
    if (slots_[i].key == key) return &slots_[i];
    if (slots_[i].key == kEmpty) return nullptr;
  }
}

const OccupancyMap::Column* OccupancyMap::find(uint32_t key) const {
  return const_cast<OccupancyMap*>(this)->find(key);
}

OccupancyMap::Column* OccupancyMap::find_or_insert(uint32_t key) {
  const size_t mask = slots_.size() - 1;
  for (size_t i = hash_slot(key, shift_);; i = (i + 1) & mask) {
    if (slots_[i].key == key) return &slots_[i];
    if (slots_[i].key == kEmpty) {
      slots_[i] = Column{};
      slots_[i].key = key;
      ++size_;
      return &slots_[i];
    }
  }
}

void OccupancyMap::grow(size_t min_capacity) {
  size_t cap = std::max<size_t>(slots_.size(), kInitialCapacity);
  while (cap < min_capacity) cap *= 2;
  if (cap == slots_.size()) return;
  std::vector<Column> old = std::move(slots_);
  slots_.assign(cap, Column{});
  shift_ = 64 - std::countr_zero(cap);
  size_ = 0;
  for (const Column& c : old) {
    if (c.key == kEmpty) continue;
    *find_or_insert(c.key) = c;
  }
}

OccupancyMap::Voxel* OccupancyMap::voxel_of(Column& c, int kz, bool create) {
  int i = 0;
  while (i < c.count && c.v[i].kz > kz) ++i;
  if (i < c.count && c.v[i].kz == kz) return &c.v[i];
  if (!create) return nullptr;
  if (c.count == kMaxVoxelsPerColumn) {
    // Full: drop the lowest free voxel, else the lowest one (a wall deeper than the index: its
    // bottom does not matter for a walking surface); a new voxel below them all is ignored.
    int drop = -1;
    for (int j = c.count - 1; j >= 0 && drop < 0; --j)
      if (!c.v[j].occupied) drop = j;
    if (drop < 0) {
      if (kz < c.v[c.count - 1].kz) return nullptr;
      drop = c.count - 1;
    }
    for (int j = drop; j < c.count - 1; ++j) c.v[j] = c.v[j + 1];
    --c.count;
    i = 0;
    while (i < c.count && c.v[i].kz > kz) ++i;
  }
  for (int j = c.count; j > i; --j) c.v[j] = c.v[j - 1];
  c.v[i] = Voxel{};
  c.v[i].kz = static_cast<int16_t>(kz);
  ++c.count;
  return &c.v[i];
}

void OccupancyMap::mark_changed(Column& c) {
  if (c.changed) return;
  c.changed = 1;
  changed_.push_back(c.key);
}

void OccupancyMap::clear_changes() {
  for (uint32_t k : changed_)
    if (Column* c = find(k)) c->changed = 0;
  changed_.clear();
}

void OccupancyMap::apply(Column& c, Voxel& v, bool hit, int kx, int ky) {
  const octomap::OcTreeKey key(static_cast<uint16_t>(kx + kKeyOffset),
                               static_cast<uint16_t>(ky + kKeyOffset),
                               static_cast<uint16_t>(v.kz + kKeyOffset));
  const octomap::OcTreeNode* node = tree_->updateNode(key, hit, /*lazy_eval=*/true);
  const bool occ = node != nullptr && tree_->isNodeOccupied(node);
  bool changed = occ != static_cast<bool>(v.occupied);
  v.occupied = occ;
  if (!occ && changed) {
    // The surface left this voxel (a moved obstacle): forget its points and hits.
    v.n = 0;
    v.hits = 0;
    std::fill(std::begin(v.sum), std::end(v.sum), 0.0f);
  }
  // One more scan hit it; reaching min_hits makes it count for the terrain map (a change).
  if (hit && v.hits < UINT16_MAX && ++v.hits == p_.min_hits && occ) changed = true;
  if (occ && v.n > 0) {
    const float inv = 1.0f / v.n;
    float d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const float m = v.sum[a] * inv;
      d2 += (m - v.reported[a]) * (m - v.reported[a]);
    }
    if (changed || d2 > p_.change_tolerance * p_.change_tolerance) {
      for (int a = 0; a < 3; ++a) v.reported[a] = v.sum[a] * inv;
      changed = true;
    }
  }
  if (changed) {
    ++stats_.changed;
    mark_changed(c);
  }
}

void OccupancyMap::insert(const PointCloud& cloud) {
  stats_ = InsertStats{};
  stats_.points = static_cast<int>(cloud.points.size());
  // Grow first, so column pointers stay valid for the hit pass (worst case: every point opens a
  // column). The clearing pass opens columns for the space it crosses and grows as it goes.
  if (2 * (size_ + cloud.points.size()) > slots_.size()) grow(2 * (size_ + cloud.points.size()));
  if (++stamp_ == 0) stamp_ = 1;  // stamp 0 means "never"
  hits_.clear();
  frees_.clear();
  const double res = p_.resolution;
  const int cap = p_.max_points_per_voxel;

  // 1. Hits: accumulate each point into its voxel's running mean; one OctoMap hit per voxel.
  for (const Vec3& pt : cloud.points) {
    octomap::OcTreeKey k;
    if (!tree_->coordToKeyChecked(pt.x(), pt.y(), pt.z(), k)) continue;
    const int kx = k[0] - kKeyOffset, ky = k[1] - kKeyOffset, kz = k[2] - kKeyOffset;
    Column* c = find_or_insert(pack(kx, ky));
    Voxel* v = voxel_of(*c, kz, true);
    if (v == nullptr) continue;
    if (v->n >= cap) {
      // Past the window the mean becomes an exponential average, so a voxel follows a slowly
      // moving surface.
      const float keep = static_cast<float>(cap - 1) / cap;
      for (float& s : v->sum) s *= keep;
      v->n = static_cast<uint16_t>(cap - 1);
    }
    v->sum[0] += static_cast<float>(pt.x() - (kx + 0.5) * res);
    v->sum[1] += static_cast<float>(pt.y() - (ky + 0.5) * res);
    v->sum[2] += static_cast<float>(pt.z() - (kz + 0.5) * res);
    ++v->n;
    if (v->hit_stamp != stamp_) {
      v->hit_stamp = stamp_;
      hits_.push_back({c->key, static_cast<int16_t>(kz)});
    }
  }
  stats_.hit_voxels = static_cast<int>(hits_.size());

  // 2. Clearing near the surface: the last clear_distance of the ray, stopping surface_margin
  // (vertically) above the hit; only occupied voxels not hit in this scan get a miss. Every
  // column crossed records the lowest voxel crossed (pass_kz); a column without an occupied
  // voxel reports it as a change when it goes lower.
  if (p_.clear_distance > 0) {
    for (const Vec3& pt : cloud.points) {
      const Vec3 ray = pt - cloud.origin;
      const double len = ray.norm();
      if (len < 1e-6) continue;
      const Vec3 u = ray / len;
      const double span = std::min(p_.clear_distance, len);
      const double down = std::max(-u.z(), 1e-3);
      const double margin = std::max(p_.surface_margin / down, res);
      if (margin >= span) continue;
      const Vec3 a = pt - u * span, b = pt - u * margin;
      if (!tree_->computeRayKeys(octomap::point3d(a.x(), a.y(), a.z()),
                                 octomap::point3d(b.x(), b.y(), b.z()), ray_))
        continue;
      Column* c = nullptr;
      uint32_t ckey = kEmpty;
      for (const octomap::OcTreeKey& k : ray_) {
        ++stats_.ray_keys;
        const int kx = k[0] - kKeyOffset, ky = k[1] - kKeyOffset;
        const uint32_t key = pack(kx, ky);
        if (key != ckey) {
          ckey = key;
          c = find(key);
          if (c == nullptr) {
            if (2 * (size_ + 1) > slots_.size()) grow(2 * slots_.size());
            c = find_or_insert(key);
          }
        }
        const int kz = k[2] - kKeyOffset;
        if (kz < c->pass_kz) {
          c->pass_kz = static_cast<int16_t>(kz);
          // Reported where the terrain map sees no surface (no confirmed voxel): its shadows.
          bool surface = false;
          for (int i = 0; i < c->count && !surface; ++i) surface = confirmed(c->v[i]);
          if (!surface) mark_changed(*c);
        }
        Voxel* v = voxel_of(*c, kz, false);
        if (v == nullptr || !v->occupied || v->hit_stamp == stamp_ || v->free_stamp == stamp_)
          continue;
        v->free_stamp = stamp_;
        frees_.push_back({c->key, v->kz});
      }
    }
  }

  // 3. OctoMap updates (lazy), mirrored into the index.
  for (const Ref& r : hits_) {
    Column* c = find(r.key);
    Voxel* v = voxel_of(*c, r.kz, false);
    if (v != nullptr) apply(*c, *v, true, column_ix(r.key), column_iy(r.key));
  }
  for (const Ref& r : frees_) {
    Column* c = find(r.key);
    Voxel* v = voxel_of(*c, r.kz, false);
    if (v == nullptr) continue;
    ++stats_.freed_updates;
    apply(*c, *v, false, column_ix(r.key), column_iy(r.key));
  }
  inner_stale_ = true;
}

const OccupancyMap::Column* OccupancyMap::column(int ix, int iy) const {
  return find(pack(ix, iy));
}

const octomap::OcTree& OccupancyMap::tree() {
  if (inner_stale_) {
    tree_->updateInnerOccupancy();
    inner_stale_ = false;
  }
  return *tree_;
}

bool OccupancyMap::occupied_in_tree(const Vec3& p) const {
  const octomap::OcTreeNode* n = tree_->search(p.x(), p.y(), p.z());
  return n != nullptr && tree_->isNodeOccupied(n);
}

}  // namespace quadstep::mapping
