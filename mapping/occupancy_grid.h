#ifndef HSLAM_MAPPING_OCCUPANCY_GRID_H_
#define HSLAM_MAPPING_OCCUPANCY_GRID_H_

#include <Eigen/Core>
#include <climits>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/pose2.h"
#include "core/sensor_data.h"
#include "mapping/map_io.h"

namespace hslam::mapping {

// Integer cell coordinates. Cell (x, y) covers the world square
// [x·r, (x+1)·r) × [y·r, (y+1)·r) for resolution r: cell (0, 0) has its lower-left corner
// at the world origin, and negative indices extend the grid to negative coordinates.
struct CellIndex {
  int x = 0;
  int y = 0;
  bool operator==(const CellIndex& other) const { return x == other.x && y == other.y; }
  bool operator!=(const CellIndex& other) const { return !(*this == other); }
};

// An inclusive rectangle of cells.
struct CellBox {
  CellIndex min;
  CellIndex max;
  int width() const { return max.x - min.x + 1; }
  int height() const { return max.y - min.y + 1; }
  bool Contains(const CellIndex& c) const {
    return c.x >= min.x && c.x <= max.x && c.y >= min.y && c.y <= max.y;
  }
};

struct OccupancyGridOptions {
  // Side of one square cell, metres.
  double resolution_m = 0.05;
  // Log-odds added to the end cell of a beam that hit something (logit(0.7)).
  double hit_log_odds = 0.85;
  // Log-odds added to each cell a beam passed through (logit(0.4)); negative.
  double miss_log_odds = -0.4;
  // Clamp of a cell's log-odds (p ≈ 0.12 .. 0.97), so the map can still change its mind;
  // |limits| < 4 (kMaxAbsLogOdds, the 16-bit encoding's range).
  double min_log_odds = -2.0;
  double max_log_odds = 3.5;
  // Returns farther than this are treated as no-returns, and no ray is traced beyond it:
  // it bounds the time and memory one (possibly bogus) beam can cost. At most 8192 cells.
  double max_range_m = 30.0;
  // The largest map side (metres) a run may span, its poses' box plus max_range_m around:
  // a trajectory beyond it (a scan-matching failure, odometry of another unit) is refused
  // before its map is allocated (5 km at 5 cm is a 10^10-cell image).
  double max_extent_m = 5000.0;
  // No-return beams (reading >= range_max, or beyond max_range_m) mark free the first
  // min(this, range_max, max_range_m) metres and set no hit; 0 disables. Capped because
  // no-returns also come from glass and dark surfaces, and far along a ray a small heading
  // error sweeps whole cells.
  double no_return_clear_m = 5.0;
  // Misses near the surface a beam hit are weaker: the cells of the beam's last
  // miss_margin_m / sin(incidence) metres, i.e. those within miss_margin_m of the surface
  // across it, get miss_margin_scale · miss_log_odds. A beam grazing a wall runs alongside it
  // for metres, and when another pass saw that wall a few centimetres off, full misses there
  // would erase it. The incidence comes from the neighbouring beams' end points. 0 disables.
  // The front end's ACES error fell from 0.12-0.18 to 0.041-0.043 m (5 seeds) with these.
  double miss_margin_m = 0.25;
  double miss_margin_scale = 0.25;

  // True when every field is usable; otherwise false with the reason in `why`.
  bool IsValid(std::string* why) const;
};

// How ToMapImage classifies cells into the map_server values.
struct MapExportOptions {
  double occupied_thresh = 0.65;  // known, p >= this: 0 (occupied)
  double free_thresh = 0.196;     // known, p <= this: 254 (free); otherwise 205 (unknown)
  int margin_cells = 0;           // unknown border added around the known cells
};

// A log-odds occupancy grid without fixed bounds: square tiles of kTileSize² cells are
// allocated the first time a cell in them is written. Cells are 16-bit fixed-point
// log-odds (Cartographer-style small integers: half the memory and cache footprint of
// float, exact additive updates), with a flag for "observed at least once".
//
// Tiles are reached through a dense 2D array of tile pointers that grows (with a margin)
// to cover every tile written so far. A lookup is two subtractions and one load from a
// small array (a 250 m × 200 m building at 5 cm is ~5 000 pointers, 80 KB, in L2), where
// a hash map would hash and probe on every tile switch; each tile's cells are one
// contiguous 8 KB block, so a ray stays inside one block for up to 64 cells.
//
// Tiles are shared copy-on-write between a grid and its Clone()s: a tile is copied the
// first time one of the grids writes to it, so per-particle grids cost memory only for
// the tiles each particle changed. A grid may be read from many threads while none writes
// it; a grid and its clones may be written from different threads, but a grid must not be
// cloned while it is being written.
class OccupancyGrid {
 public:
  using Value = std::uint16_t;
  static constexpr int kTileSizeLog2 = 6;
  static constexpr int kTileSize = 1 << kTileSizeLog2;  // cells per tile side
  static constexpr int kTileCells = kTileSize * kTileSize;
  // Value encoding: bits 0-13 hold log-odds · kUnitsPerLogOdds + kZeroUnits, bit 14 is set
  // once the cell was observed. An unknown cell is kUnknownValue (log-odds field 0, bit 14
  // clear), so an update needs no special case for it, and every known value is larger
  // than every unknown one. Bit 15 is reserved for InsertScan's bookkeeping.
  static constexpr int kZeroUnits = 1 << 13;
  static constexpr int kUnitsPerLogOdds = 2048;
  static constexpr Value kKnownBit = 1 << 14;
  static constexpr Value kUnknownValue = kZeroUnits;
  static constexpr double kMaxAbsLogOdds = (kZeroUnits - 1) / double{kUnitsPerLogOdds};
  static bool IsKnownValue(Value value) { return (value & kKnownBit) != 0; }
  // The pointer array never exceeds this many tile slots (64 MB of pointers, a 6.5 km
  // square at 5 cm); writes that would need more are dropped, so a diverged pose cannot
  // exhaust memory.
  static constexpr std::int64_t kMaxTileSlots = std::int64_t{1} << 22;

  // The options must be valid (IsValid); invalid options abort with the reason, since
  // they are a programming or configuration-loading error.
  explicit OccupancyGrid(const OccupancyGridOptions& options = {});
  OccupancyGrid(OccupancyGrid&&) noexcept = default;
  OccupancyGrid& operator=(OccupancyGrid&&) noexcept = default;
  OccupancyGrid(const OccupancyGrid&) = delete;
  OccupancyGrid& operator=(const OccupancyGrid&) = delete;

  // A grid with the same content that shares every tile copy-on-write with this one.
  OccupancyGrid Clone() const;

  const OccupancyGridOptions& options() const { return options_; }
  double resolution_m() const { return options_.resolution_m; }

  // World ↔ cell. Coordinates beyond ±2^30 cells saturate.
  CellIndex WorldToCell(double x_m, double y_m) const;
  CellIndex WorldToCell(const Eigen::Vector2d& p_world) const {
    return WorldToCell(p_world.x(), p_world.y());
  }
  Eigen::Vector2d CellCenter(const CellIndex& cell) const;

  // Adds `delta_log_odds` to the cell (an unknown cell starts at 0, p = 0.5), clamped to
  // [min_log_odds, max_log_odds]; the tile is allocated on demand. Returns false and
  // changes nothing when delta is not finite or the grid may not grow that far.
  bool Update(const CellIndex& cell, double delta_log_odds);

  // Ray-casts the scan from the laser's world pose T_world_robot · T_robot_laser with
  // Bresenham: traversed cells get weight·miss_log_odds (those of a hit's margin, see the
  // options, weight·miss_margin_scale·miss_log_odds) and the end cell of each hit
  // weight·hit_log_odds (Eq. 2 of the PSM-FastSLAM paper inserts every particle's scan
  // with its normalised weight). Each cell changes at most once per call and hits take
  // precedence, so a wall cell grazed by neighbouring beams keeps its hit. Invalid beams
  // (NaN, <= range_min) are skipped, no-returns clear as described in the options. A
  // weight <= 0 or not finite, or a non-finite pose, inserts nothing. Not thread-safe for
  // one grid (scratch buffers are reused to avoid allocating per beam).
  void InsertScan(const LaserScan& scan, const Pose2& T_world_robot, double weight = 1.0);

  bool IsKnown(const CellIndex& cell) const { return IsKnownValue(ValueAt(cell)); }
  // Log-odds of the cell; 0 for an unknown cell.
  float LogOdds(const CellIndex& cell) const { return ValueToLogOdds(ValueAt(cell)); }
  // Occupancy probability from a lookup table (no exp per call); 0.5 for an unknown cell.
  float Probability(const CellIndex& cell) const;
  // The raw cell value (see the encoding above).
  Value ValueAt(const CellIndex& cell) const;

  // Row-major kTileSize² values of tile (tile_x, tile_y) — the tile holding cells
  // [tile_x·kTileSize, (tile_x+1)·kTileSize) × … — or nullptr if it was never written.
  // For readers that walk many neighbouring cells (ray casting, distance maps).
  const Value* TileData(int tile_x, int tile_y) const;
  // World coordinate of the lower (left) edge of `cell`; divides by the cells per metre
  // when that is a whole number (0.05 m: 20), so a map YAML says -14.35, not
  // -14.350000000000001.
  static double CellEdgeM(int cell, double resolution_m);
  static int TileOf(int cell) { return cell >> kTileSizeLog2; }
  static int OffsetInTile(int cell) { return cell & (kTileSize - 1); }

  // The smallest box holding every known cell; nullopt for an empty grid.
  const std::optional<CellBox>& KnownBounds() const { return known_bounds_; }
  // Number of allocated tiles (shared ones included).
  int tile_count() const;

  // The known area (plus the margin) as a map_server image: row 0 is the top (largest y),
  // origin the lower-left corner of the box. An empty grid gives a 1×1 unknown image at
  // the world origin; a box wider or taller than kMaxMapImageSide an empty image.
  MapImage ToMapImage(const MapExportOptions& options = {}) const;

  static float ValueToLogOdds(Value value) {
    return static_cast<float>(static_cast<int>(value & (kKnownBit - 1)) - kZeroUnits) /
           kUnitsPerLogOdds;
  }
  // Smallest known value whose probability is >= p (p in (0, 1)): `value >= threshold`
  // tests occupancy on raw values (unknown cells never pass).
  static Value ProbabilityThresholdValue(double p);

 private:
  struct Tile {
    Tile();
    Value cells[kTileCells];
    bool has_markers = false;  // cells carry InsertScan's update marker (only during a call)
  };
  const Tile* FindTile(int tile_x, int tile_y) const;
  // The tile, made unique (copy-on-write) and allocated on demand; nullptr when the
  // pointer array may not grow to cover the tile.
  Tile* MutableTile(int tile_x, int tile_y);
  bool GrowToInclude(int tile_x, int tile_y);
  // MutableTile, or a scratch tile that absorbs writes the grid may not store, so the
  // per-cell loop of InsertScan needs no null check.
  Tile* MutableTileOrDiscard(int tile_x, int tile_y);
  void ExtendKnownBounds(const CellIndex& cell);

  OccupancyGridOptions options_;
  int min_field_ = 0;  // clamp limits in the encoding's log-odds field
  int max_field_ = 0;
  // Tile (tile_min_x_ + i, tile_min_y_ + j) lives at tiles_[j * tiles_width_ + i].
  std::vector<std::shared_ptr<Tile>> tiles_;
  int tile_min_x_ = 0;
  int tile_min_y_ = 0;
  int tiles_width_ = 0;
  int tiles_height_ = 0;
  std::optional<CellBox> known_bounds_;

  // Scratch of InsertScan, kept between calls to avoid allocations.
  struct RayEnd {
    CellIndex cell;
    CellIndex margin_start;  // first cell of the weak-miss margin (== cell: no margin)
    bool hit;
  };
  std::vector<RayEnd> ray_ends_;
  std::vector<Tile*> tile_window_;  // the tiles under the scan's box, fetched on first use
  std::vector<Tile*> touched_tiles_;
  std::unique_ptr<Tile> discard_tile_;
};

}  // namespace hslam::mapping

#endif  // HSLAM_MAPPING_OCCUPANCY_GRID_H_
