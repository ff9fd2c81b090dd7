#include "mapping/occupancy_grid.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>

#include "mapping/ray_casting.h"

namespace hslam::mapping {
namespace {

using Value = OccupancyGrid::Value;

// Cells flagged during one InsertScan carry this bit; valid values stay below it.
constexpr Value kUpdateMarker = 0x8000;
constexpr int kGrowMarginTiles = 4;
// Longest ray, in cells (410 m at 5 cm): bounds the per-scan tile window of InsertScan.
constexpr int kMaxRangeCells = 8192;

// "8.192 m": the shortest text that reads back as the value.
std::string FormatMetres(double value) {
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, error == std::errc() ? end : buffer) + " m";
}
constexpr double kMaxCellCoordinate = double{1 << 30};
// A laser farther than this from the world origin is treated as a diverged pose.
constexpr double kMaxWorldCoordinateM = 1e7;

// TileOf relies on >> flooring negative numbers (guaranteed from C++20, GCC/Clang do it).
static_assert((-1 >> 1) == -1, "arithmetic right shift required");

// Fixed-point log-odds; clamped first so that a huge weight cannot overflow an int.
int ToUnits(double log_odds) {
  const double limit = 4.0 * OccupancyGrid::kMaxAbsLogOdds;
  return static_cast<int>(
      std::lround(std::clamp(log_odds, -limit, limit) * OccupancyGrid::kUnitsPerLogOdds));
}

double Logit(double p) { return std::log(p / (1.0 - p)); }

// p(v) for every value, so Probability() costs one load instead of an exp.
const std::array<float, 1 << 15>& ProbabilityTable() {
  static const std::array<float, 1 << 15> table = [] {
    std::array<float, 1 << 15> t{};
    for (int v = 0; v < (1 << 15); ++v) {
      const auto value = static_cast<Value>(v);
      const double l =
          OccupancyGrid::IsKnownValue(value) ? OccupancyGrid::ValueToLogOdds(value) : 0.0;
      t[v] = static_cast<float>(1.0 / (1.0 + std::exp(-l)));
    }
    return t;
  }();
  return table;
}

// Largest known value whose probability is <= p (kKnownBit, below every known value, when
// there is none).
Value FreeThresholdValue(double p) {
  const double units =
      std::floor(Logit(std::clamp(p, 1e-9, 1.0 - 1e-9)) * OccupancyGrid::kUnitsPerLogOdds);
  const double field =
      std::clamp(OccupancyGrid::kZeroUnits + units, 0.0, double{2 * OccupancyGrid::kZeroUnits - 1});
  return static_cast<Value>(OccupancyGrid::kKnownBit + static_cast<int>(field));
}

// sin of the angle between beam i and the surface it hit, from the segments to its
// neighbours' end points: of two neighbours that hit, the steeper segment (at a jump edge
// the other one spans the gap); 1 (head-on) when neither hit. With a = Δangle, the segment
// from r_i to r_j makes sin β = r_j sin a / |p_j − p_i| with the beam.
template <typename IsHit>
double SinIncidence(const LaserScan& scan, int i, double sin_a, double cos_a, const IsHit& is_hit) {
  const double r = scan.ranges_m[i];
  double best = -1.0;
  for (const int j : {i - 1, i + 1}) {
    if (j < 0 || j >= scan.size() || !is_hit(j)) continue;
    const double rj = scan.ranges_m[j];
    const double chord = std::sqrt(std::max(r * r + rj * rj - 2.0 * r * rj * cos_a, 1e-12));
    best = std::max(best, rj * sin_a / chord);
  }
  return best < 0.0 ? 1.0 : std::clamp(best, 1e-3, 1.0);
}

}  // namespace

double OccupancyGrid::CellEdgeM(int cell, double resolution_m) {
  const double cells_per_m = std::round(1.0 / resolution_m);
  if (std::abs(cells_per_m * resolution_m - 1.0) < 1e-12) return cell / cells_per_m;
  return cell * resolution_m;
}

bool OccupancyGridOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(resolution_m >= 1e-4 && resolution_m <= 10.0))
    return fail("resolution_m must be in [1e-4, 10] m");
  const double limit = OccupancyGrid::kMaxAbsLogOdds;
  if (!(min_log_odds < 0.0 && min_log_odds >= -limit))
    return fail("min_log_odds must be in [-" + std::to_string(limit) + ", 0)");
  if (!(max_log_odds > 0.0 && max_log_odds <= limit))
    return fail("max_log_odds must be in (0, " + std::to_string(limit) + "]");
  if (!(hit_log_odds > 0.0 && hit_log_odds <= max_log_odds - min_log_odds))
    return fail("hit_log_odds must be > 0 and at most max_log_odds - min_log_odds");
  if (!(miss_log_odds < 0.0 && miss_log_odds >= min_log_odds - max_log_odds))
    return fail("miss_log_odds must be < 0 and at least min_log_odds - max_log_odds");
  if (!(max_range_m > 0.0 && max_range_m <= kMaxRangeCells * resolution_m))
    return fail("max_range_m (" + FormatMetres(max_range_m) + ") must be > 0 and at most " +
                std::to_string(kMaxRangeCells) + " cells of resolution_m (" +
                FormatMetres(resolution_m) + "): " + FormatMetres(kMaxRangeCells * resolution_m) +
                "; coarsen resolution_m or lower max_range_m");
  if (!(no_return_clear_m >= 0.0)) return fail("no_return_clear_m must be >= 0");
  if (!(max_extent_m > 2.0 * max_range_m) || !std::isfinite(max_extent_m))
    return fail("max_extent_m must be finite and above twice max_range_m");
  if (!(miss_margin_m >= 0.0 && miss_margin_m <= max_range_m))
    return fail("miss_margin_m must be in [0, max_range_m]");
  if (!(miss_margin_scale > 0.0 && miss_margin_scale <= 1.0))
    return fail("miss_margin_scale must be in (0, 1]");
  return true;
}

OccupancyGrid::OccupancyGrid(const OccupancyGridOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "OccupancyGrid: invalid options: %s\n", why.c_str());
    std::abort();
  }
  min_field_ = ToUnits(options_.min_log_odds) + kZeroUnits;
  max_field_ = ToUnits(options_.max_log_odds) + kZeroUnits;
}

OccupancyGrid::Tile::Tile() { std::fill(std::begin(cells), std::end(cells), kUnknownValue); }

OccupancyGrid OccupancyGrid::Clone() const {
  OccupancyGrid clone(options_);
  clone.tiles_ = tiles_;  // copies pointers only: the tiles are shared
  clone.tile_min_x_ = tile_min_x_;
  clone.tile_min_y_ = tile_min_y_;
  clone.tiles_width_ = tiles_width_;
  clone.tiles_height_ = tiles_height_;
  clone.known_bounds_ = known_bounds_;
  return clone;
}

CellIndex OccupancyGrid::WorldToCell(double x_m, double y_m) const {
  const auto to_cell = [this](double v) {
    const double c = std::floor(v / options_.resolution_m);
    if (!(c > -kMaxCellCoordinate)) return -static_cast<int>(kMaxCellCoordinate);  // and NaN
    if (c > kMaxCellCoordinate) return static_cast<int>(kMaxCellCoordinate);
    return static_cast<int>(c);
  };
  return {to_cell(x_m), to_cell(y_m)};
}

Eigen::Vector2d OccupancyGrid::CellCenter(const CellIndex& cell) const {
  return {(cell.x + 0.5) * options_.resolution_m, (cell.y + 0.5) * options_.resolution_m};
}

const OccupancyGrid::Tile* OccupancyGrid::FindTile(int tile_x, int tile_y) const {
  const unsigned i = static_cast<unsigned>(tile_x - tile_min_x_);
  const unsigned j = static_cast<unsigned>(tile_y - tile_min_y_);
  if (i >= static_cast<unsigned>(tiles_width_) || j >= static_cast<unsigned>(tiles_height_))
    return nullptr;
  return tiles_[static_cast<std::size_t>(j) * tiles_width_ + i].get();
}

const Value* OccupancyGrid::TileData(int tile_x, int tile_y) const {
  const Tile* tile = FindTile(tile_x, tile_y);
  return tile == nullptr ? nullptr : tile->cells;
}

Value OccupancyGrid::ValueAt(const CellIndex& cell) const {
  const Tile* tile = FindTile(TileOf(cell.x), TileOf(cell.y));
  if (tile == nullptr) return kUnknownValue;
  return tile->cells[OffsetInTile(cell.y) * kTileSize + OffsetInTile(cell.x)];
}

float OccupancyGrid::Probability(const CellIndex& cell) const {
  return ProbabilityTable()[ValueAt(cell)];
}

Value OccupancyGrid::ProbabilityThresholdValue(double p) {
  const double units = std::ceil(Logit(std::clamp(p, 1e-9, 1.0 - 1e-9)) * kUnitsPerLogOdds);
  const double field = std::clamp(kZeroUnits + units, 1.0, double{2 * kZeroUnits - 1});
  return static_cast<Value>(kKnownBit + static_cast<int>(field));
}

int OccupancyGrid::tile_count() const {
  return static_cast<int>(std::count_if(
      tiles_.begin(), tiles_.end(), [](const std::shared_ptr<Tile>& t) { return t != nullptr; }));
}

bool OccupancyGrid::GrowToInclude(int tile_x, int tile_y) {
  int min_x = tile_x - kGrowMarginTiles, max_x = tile_x + kGrowMarginTiles;
  int min_y = tile_y - kGrowMarginTiles, max_y = tile_y + kGrowMarginTiles;
  if (tiles_width_ > 0) {
    // Keep the old extent; extend (with the margin) only the sides that must grow.
    const int old_max_x = tile_min_x_ + tiles_width_ - 1;
    const int old_max_y = tile_min_y_ + tiles_height_ - 1;
    min_x = tile_x < tile_min_x_ ? min_x : tile_min_x_;
    max_x = tile_x > old_max_x ? max_x : old_max_x;
    min_y = tile_y < tile_min_y_ ? min_y : tile_min_y_;
    max_y = tile_y > old_max_y ? max_y : old_max_y;
  }
  const std::int64_t width = std::int64_t{max_x} - min_x + 1;
  const std::int64_t height = std::int64_t{max_y} - min_y + 1;
  if (width * height > kMaxTileSlots) return false;
  std::vector<std::shared_ptr<Tile>> grown(static_cast<std::size_t>(width * height));
  for (int j = 0; j < tiles_height_; ++j) {
    for (int i = 0; i < tiles_width_; ++i) {
      const std::size_t to = static_cast<std::size_t>(tile_min_y_ + j - min_y) * width +
                             static_cast<std::size_t>(tile_min_x_ + i - min_x);
      grown[to] = std::move(tiles_[static_cast<std::size_t>(j) * tiles_width_ + i]);
    }
  }
  tiles_ = std::move(grown);
  tile_min_x_ = min_x;
  tile_min_y_ = min_y;
  tiles_width_ = static_cast<int>(width);
  tiles_height_ = static_cast<int>(height);
  return true;
}

OccupancyGrid::Tile* OccupancyGrid::MutableTile(int tile_x, int tile_y) {
  unsigned i = static_cast<unsigned>(tile_x - tile_min_x_);
  unsigned j = static_cast<unsigned>(tile_y - tile_min_y_);
  if (i >= static_cast<unsigned>(tiles_width_) || j >= static_cast<unsigned>(tiles_height_)) {
    if (!GrowToInclude(tile_x, tile_y)) return nullptr;
    i = static_cast<unsigned>(tile_x - tile_min_x_);
    j = static_cast<unsigned>(tile_y - tile_min_y_);
  }
  std::shared_ptr<Tile>& slot = tiles_[static_cast<std::size_t>(j) * tiles_width_ + i];
  if (slot == nullptr) {
    slot = std::make_shared<Tile>();
  } else if (slot.use_count() > 1) {
    slot = std::make_shared<Tile>(*slot);  // copy-on-write
  } else {
    // Sole owner: pairs with the release in the other owner's reference drop, so its
    // last reads of the tile happen before our writes.
    std::atomic_thread_fence(std::memory_order_acquire);
  }
  return slot.get();
}

void OccupancyGrid::ExtendKnownBounds(const CellIndex& cell) {
  if (!known_bounds_) {
    known_bounds_ = CellBox{cell, cell};
    return;
  }
  CellBox& box = *known_bounds_;
  box.min.x = std::min(box.min.x, cell.x);
  box.min.y = std::min(box.min.y, cell.y);
  box.max.x = std::max(box.max.x, cell.x);
  box.max.y = std::max(box.max.y, cell.y);
}

bool OccupancyGrid::Update(const CellIndex& cell, double delta_log_odds) {
  if (!std::isfinite(delta_log_odds)) return false;
  Tile* tile = MutableTile(TileOf(cell.x), TileOf(cell.y));
  if (tile == nullptr) return false;
  Value& value = tile->cells[OffsetInTile(cell.y) * kTileSize + OffsetInTile(cell.x)];
  const int field = (value & (kKnownBit - 1)) + ToUnits(delta_log_odds);
  value = static_cast<Value>(std::clamp(field, min_field_, max_field_) | kKnownBit);
  ExtendKnownBounds(cell);
  return true;
}

OccupancyGrid::Tile* OccupancyGrid::MutableTileOrDiscard(int tile_x, int tile_y) {
  Tile* tile = MutableTile(tile_x, tile_y);
  if (tile != nullptr) return tile;
  if (discard_tile_ == nullptr) discard_tile_ = std::make_unique<Tile>();
  return discard_tile_.get();
}

void OccupancyGrid::InsertScan(const LaserScan& scan, const Pose2& T_world_robot, double weight) {
  if (!(weight > 0.0) || !std::isfinite(weight)) return;
  const Pose2 T_world_laser = T_world_robot * scan.T_robot_laser;
  if (!(std::abs(T_world_laser.x) < kMaxWorldCoordinateM) ||
      !(std::abs(T_world_laser.y) < kMaxWorldCoordinateM) || !std::isfinite(T_world_laser.yaw))
    return;
  // Scaled once per scan, so the weight costs nothing per cell.
  const int hit_units = ToUnits(options_.hit_log_odds * weight);
  const int miss_units = ToUnits(options_.miss_log_odds * weight);
  const double hit_limit_m = std::min(scan.range_max_m, options_.max_range_m);
  const double clear_m =
      std::min({options_.no_return_clear_m, scan.range_max_m, options_.max_range_m});
  const CellIndex origin = WorldToCell(T_world_laser.x, T_world_laser.y);

  // Pass 1: end cells. Beam directions come from rotating a unit vector by the increment
  // (angle addition) instead of a sin/cos per beam; the drift over 1081 beams is ~1e-13 rad.
  const double first = T_world_laser.yaw + scan.angle_min_rad;
  double dir_x = std::cos(first), dir_y = std::sin(first);
  const double step_cos = std::cos(scan.angle_increment_rad);
  const double step_sin = std::sin(scan.angle_increment_rad);
  ray_ends_.clear();
  CellBox box{origin, origin};  // holds every traced cell: rays are segments from the origin
  const double margin_m = options_.miss_margin_m;
  const auto is_hit = [&](int i) {
    const double r = scan.ranges_m[i];
    return std::isfinite(r) && r > scan.range_min_m && r < hit_limit_m;
  };
  for (int i = 0; i < scan.size(); ++i) {
    const double r = scan.ranges_m[i];
    const bool valid = std::isfinite(r) && r > scan.range_min_m;
    const bool hit = is_hit(i);
    const double length_m = hit ? r : clear_m;
    if (valid && length_m > 0.0) {
      const CellIndex end =
          WorldToCell(T_world_laser.x + length_m * dir_x, T_world_laser.y + length_m * dir_y);
      CellIndex margin_start = end;
      if (hit && margin_m > 0.0) {
        const double margin =
            std::min(r, margin_m / SinIncidence(scan, i, std::abs(step_sin), step_cos, is_hit));
        const double start_m = r - margin;
        margin_start =
            WorldToCell(T_world_laser.x + start_m * dir_x, T_world_laser.y + start_m * dir_y);
      }
      ray_ends_.push_back({end, margin_start, hit});
      box.min.x = std::min(box.min.x, end.x);
      box.min.y = std::min(box.min.y, end.y);
      box.max.x = std::max(box.max.x, end.x);
      box.max.y = std::max(box.max.y, end.y);
    }
    const double next_x = dir_x * step_cos - dir_y * step_sin;
    dir_y = dir_x * step_sin + dir_y * step_cos;
    dir_x = next_x;
  }
  if (ray_ends_.empty()) return;

  // The tiles under the scan's box, fetched (allocated, made unique) at most once per
  // scan: rays fan out from the origin tile, so the cell loop switches tiles a few times per
  // ray. IsValid bounds the box to (2·8192 / 64 + 2)² tiles.
  const int window_x0 = TileOf(box.min.x);
  const int window_y0 = TileOf(box.min.y);
  const int window_width = TileOf(box.max.x) - window_x0 + 1;
  tile_window_.assign(static_cast<std::size_t>(window_width) * (TileOf(box.max.y) - window_y0 + 1),
                      nullptr);
  touched_tiles_.clear();
  const auto fetch_tile = [&](int tile_x, int tile_y) {
    Tile*& slot = tile_window_[static_cast<std::size_t>(tile_y - window_y0) * window_width +
                               (tile_x - window_x0)];
    if (slot == nullptr) {
      slot = MutableTileOrDiscard(tile_x, tile_y);
      if (!slot->has_markers) {  // the discard tile may fill several slots
        slot->has_markers = true;
        touched_tiles_.push_back(slot);
      }
    }
    return slot->cells;
  };

  // The per-cell update, with all state in locals so it stays in registers. It keeps the
  // tile of the last cell (consecutive cells of a ray mostly share it): one unsigned
  // compare of the offsets from the tile's corner both detects a tile change and gives the
  // index. Hits only raise and misses only lower a value, so each needs one side of the
  // clamp. At ~20 instructions per cell this loop is most of the insertion's cost.
  unsigned corner_x = 1u << 31;  // corner cell of the current tile; none yet
  unsigned corner_y = 1u << 31;
  Value* cells = nullptr;
  const auto update_once = [&](int x, int y, int delta_units, auto clamp) {
    unsigned ox = static_cast<unsigned>(x) - corner_x;
    unsigned oy = static_cast<unsigned>(y) - corner_y;
    if ((ox | oy) >= static_cast<unsigned>(kTileSize)) {
      cells = fetch_tile(TileOf(x), TileOf(y));
      corner_x = static_cast<unsigned>(TileOf(x) * kTileSize);
      corner_y = static_cast<unsigned>(TileOf(y) * kTileSize);
      ox = static_cast<unsigned>(x) - corner_x;
      oy = static_cast<unsigned>(y) - corner_y;
    }
    Value& value = cells[(oy << kTileSizeLog2) + ox];
    const Value old = value;
    if (old & kUpdateMarker) return;  // already changed by this scan
    const int field = clamp((old & (kKnownBit - 1)) + delta_units);
    value = static_cast<Value>(field | kKnownBit | kUpdateMarker);
  };
  const int min_field = min_field_;
  const int max_field = max_field_;
  const auto clamp_high = [max_field](int field) { return std::min(field, max_field); };
  const auto clamp_low = [min_field](int field) { return std::max(field, min_field); };
  // Hits first: the marker then protects them from the misses of neighbouring beams.
  for (const RayEnd& end : ray_ends_)
    if (end.hit) update_once(end.cell.x, end.cell.y, hit_units, clamp_high);
  // Then the margins (weak misses), so the full misses of other beams cannot overwrite
  // them, then the rest of each ray.
  if (margin_m > 0.0) {
    const int margin_units = ToUnits(options_.miss_log_odds * options_.miss_margin_scale * weight);
    for (const RayEnd& end : ray_ends_) {
      if (end.margin_start == end.cell) continue;
      TraceLine(end.margin_start.x, end.margin_start.y, end.cell.x, end.cell.y,
                [&](int x, int y) { update_once(x, y, margin_units, clamp_low); });
    }
  }
  for (const RayEnd& end : ray_ends_) {
    TraceLine(origin.x, origin.y, end.margin_start.x, end.margin_start.y,
              [&](int x, int y) { update_once(x, y, miss_units, clamp_low); });
  }
  // Unmark by sweeping every touched tile: a sequential, vectorised pass over 8 KB blocks,
  // instead of remembering each changed cell (8 bytes per cell written in the hot loop).
  for (Tile* tile : touched_tiles_) {
    for (Value& value : tile->cells) value &= static_cast<Value>(~kUpdateMarker);
    tile->has_markers = false;
  }

  // Every cell written lies on a segment from the origin to an end, so the box of those
  // points is the box of the written cells.
  ExtendKnownBounds(box.min);
  ExtendKnownBounds(box.max);
}

MapImage OccupancyGrid::ToMapImage(const MapExportOptions& options) const {
  MapImage map;
  map.resolution_m = options_.resolution_m;
  map.occupied_thresh = options.occupied_thresh;
  map.free_thresh = options.free_thresh;
  if (!known_bounds_) {
    map.image = cv::Mat(1, 1, CV_8UC1, cv::Scalar(kUnknownPixel));
    return map;
  }
  const int margin = std::clamp(options.margin_cells, 0, kMaxMapImageSide);
  const CellBox box{{known_bounds_->min.x - margin, known_bounds_->min.y - margin},
                    {known_bounds_->max.x + margin, known_bounds_->max.y + margin}};
  if (std::int64_t{box.max.x} - box.min.x >= kMaxMapImageSide ||
      std::int64_t{box.max.y} - box.min.y >= kMaxMapImageSide)
    return map;  // empty image: too large for map_server files
  map.origin = Pose2(CellEdgeM(box.min.x, options_.resolution_m),
                     CellEdgeM(box.min.y, options_.resolution_m), 0.0);
  map.image = cv::Mat(box.height(), box.width(), CV_8UC1);

  // Thresholds on raw values: known and >= occupied, or known and <= free.
  const Value occupied_value = ProbabilityThresholdValue(options.occupied_thresh);
  const Value free_value = FreeThresholdValue(options.free_thresh);
  for (int row = 0; row < box.height(); ++row) {
    const int y = box.max.y - row;
    std::uint8_t* out = map.image.ptr<std::uint8_t>(row);
    // Walk the row one tile span at a time: one lookup per 64 cells.
    for (int x = box.min.x; x <= box.max.x;) {
      const int span_end = std::min(box.max.x, (TileOf(x) + 1) * kTileSize - 1);
      const Tile* tile = FindTile(TileOf(x), TileOf(y));
      const Value* cells = tile == nullptr ? nullptr : tile->cells + OffsetInTile(y) * kTileSize;
      for (; x <= span_end; ++x) {
        const Value v = cells == nullptr ? kUnknownValue : cells[OffsetInTile(x)];
        std::uint8_t pixel = kUnknownPixel;
        if (IsKnownValue(v)) {
          if (v >= occupied_value) {
            pixel = kOccupiedPixel;
          } else if (v <= free_value) {
            pixel = kFreePixel;
          }
        }
        out[x - box.min.x] = pixel;
      }
    }
  }
  return map;
}

}  // namespace hslam::mapping
