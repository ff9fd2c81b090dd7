// Multi-resolution correlative scan matching with branch and bound: Olson, "Real-time
// correlative scan matching", ICRA 2009 (the score of a pose is a lookup of each point's
// cell; a coarse grid holding the max of the fine cells it covers bounds the fine score),
// and Hess et al., "Real-time loop closure in 2D LIDAR SLAM", ICRA 2016, §V (the
// precomputation grids, depth-first branch and bound with best-first children).
#include "backend/correlative_scan_matcher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace hslam::backend {
namespace {

using mapping::CellBox;
using mapping::CellIndex;
using mapping::OccupancyGrid;

// Window-relative cells are clamped to this before any integer arithmetic, so that a point
// far outside the grid (a diverged centre) cannot overflow; such a point reads the outside
// value wherever the search moves it.
constexpr double kMaxRelativeCell = 1 << 28;
// Bound on the memory of all levels of one CorrelationGrid.
constexpr std::int64_t kMaxGridBytes = std::int64_t{1} << 27;
// Score sums points in blocks of this many, checking its bound after each.
constexpr int kBlock = 16;

// round(255 · p) of every known log-odds field value, so the build costs one load per cell.
const std::array<std::uint8_t, OccupancyGrid::kKnownBit>& KnownValueTable() {
  static const auto table = [] {
    std::array<std::uint8_t, OccupancyGrid::kKnownBit> t{};
    for (int v = 0; v < OccupancyGrid::kKnownBit; ++v) {
      const double l = OccupancyGrid::ValueToLogOdds(static_cast<OccupancyGrid::Value>(v));
      t[v] =
          static_cast<std::uint8_t>(std::lround(CorrelationGrid::kMaxValue / (1.0 + std::exp(-l))));
    }
    return t;
  }();
  return table;
}

[[noreturn]] void Die(const char* who, const std::string& why) {
  std::fprintf(stderr, "%s: %s\n", who, why.c_str());
  std::abort();
}

}  // namespace

bool CorrelationGridOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(smoothing_sigma_m >= 0.0 && smoothing_sigma_m <= 0.5))
    return fail("smoothing_sigma_m must be in [0, 0.5]");
  if (!(max_side_cells >= 16 && max_side_cells <= 4096))
    return fail("max_side_cells must be in [16, 4096]");
  return true;
}

CorrelationGrid::CorrelationGrid(const CorrelationGridOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) Die("CorrelationGrid: invalid options", why);
}

int CorrelationGrid::Build(const OccupancyGrid& grid, const CorrelativeScanMatcherOptions& search) {
  if (!grid.KnownBounds()) return Build(grid, CellBox{{0, 0}, {-1, -1}}, search);
  return Build(grid, *grid.KnownBounds(), search);
}

int CorrelationGrid::Build(const OccupancyGrid& grid, const CellBox& box,
                           const CorrelativeScanMatcherOptions& search) {
  std::string why;
  if (!search.IsValid(&why)) Die("CorrelationGrid::Build: invalid search options", why);
  SetWindow(grid, box, search);
  known_cells_ = FillFine(grid);
  SmoothFine();
  PadLevels(search.branch_and_bound_depth);
  FillLevels();
  return known_cells_;
}

void CorrelationGrid::SetWindow(const OccupancyGrid& grid, const CellBox& box,
                                const CorrelativeScanMatcherOptions& search) {
  resolution_m_ = grid.resolution_m();
  search_cells_ = static_cast<int>(std::ceil(search.linear_window_m / resolution_m_ - 1e-9));
  const int levels = search.branch_and_bound_depth;
  pad_ = (1 << (levels - 1)) + 2 * search_cells_;
  // The box is clipped to max_side_cells, and further so that all levels fit in
  // kMaxGridBytes: a fine resolution with a wide window could otherwise ask for gigabytes.
  const double fitting_side = std::sqrt(static_cast<double>(kMaxGridBytes) / levels) - 2.0 * pad_;
  if (fitting_side < 16.0)
    Die("CorrelationGrid::Build", "the search window is too wide for the grid's resolution");
  const int side = static_cast<int>(std::min<double>(options_.max_side_cells, fitting_side));
  box_ = box;
  const auto clip = [side](int* lo, int* hi) {
    if (*hi < *lo) {
      *hi = *lo - 1;  // empty
    } else if (static_cast<std::int64_t>(*hi) - *lo + 1 > side) {
      *lo = static_cast<int>((static_cast<std::int64_t>(*lo) + *hi) / 2 - side / 2);
      *hi = *lo + side - 1;
    }
  };
  clip(&box_.min.x, &box_.max.x);
  clip(&box_.min.y, &box_.max.y);
  width_ = std::max(0, box_.width());
  height_ = std::max(0, box_.height());
  if (width_ == 0 || height_ == 0) width_ = height_ = 0;
  stride_ = width_ + 2 * pad_;
  rows_ = height_ + 2 * pad_;

  // The lowest score a cell can have: unknown cells and the outside count as the most
  // certainly free cell, so a scan pushed into unexplored space gains nothing.
  outside_value_ = static_cast<std::uint8_t>(
      std::lround(kMaxValue / (1.0 + std::exp(-grid.options().min_log_odds))));
}

int CorrelationGrid::FillFine(const OccupancyGrid& grid) {
  // Fine probabilities (as 0..255 floats) of the window, row-major.
  // Locals: the byte stores below could alias members, which would keep the loops scalar.
  const int width = width_, height = height_;
  const std::uint8_t outside = outside_value_;
  const size_t cells = static_cast<size_t>(width) * height;
  scratch_.resize(2 * cells);
  float* fine = scratch_.data();
  std::fill(fine, fine + cells, static_cast<float>(outside));
  // The score of every cell value without InsertScan's marker, unknown ones scoring as the
  // outside, so that the loop over the cells below has no branch.
  if (value_table_outside_ != outside) {
    const auto& table = KnownValueTable();
    value_table_.assign(2 * OccupancyGrid::kKnownBit, outside);
    for (int v = 0; v < OccupancyGrid::kKnownBit; ++v)
      value_table_[OccupancyGrid::kKnownBit + v] = std::max(table[v], outside);
    value_table_outside_ = outside;
  }
  const std::uint8_t* values = value_table_.data();
  int known = 0;
  constexpr int kTile = OccupancyGrid::kTileSize;
  for (int y = 0; y < height; ++y) {
    const int gy = box_.min.y + y;
    for (int x = 0; x < width;) {
      const int gx = box_.min.x + x;
      const int run = std::min(width - x, kTile - OccupancyGrid::OffsetInTile(gx));
      const OccupancyGrid::Value* tile =
          grid.TileData(OccupancyGrid::TileOf(gx), OccupancyGrid::TileOf(gy));
      if (tile != nullptr) {
        const OccupancyGrid::Value* row =
            tile + OccupancyGrid::OffsetInTile(gy) * kTile + OccupancyGrid::OffsetInTile(gx);
        float* out = fine + static_cast<size_t>(y) * width + x;
        for (int i = 0; i < run; ++i) {
          const int v = row[i] & 0x7fff;  // bit 15: InsertScan's marker
          known += (v & OccupancyGrid::kKnownBit) != 0;
          out[i] = values[v];
        }
      }
      x += run;
    }
  }

  return known;
}

void CorrelationGrid::SmoothFine() {
  const int width = width_, height = height_;
  const size_t cells = static_cast<size_t>(width) * height;
  float* fine = scratch_.data();
  // Near misses: a weighted max over a (2R+1)² neighbourhood. The kernel exp(-|d|²/2σ²) is a
  // product of a kernel in x and one in y, and every term is non-negative, so the max
  // separates into a pass along rows and one along columns.
  if (options_.smoothing_sigma_m > 0.0 && cells > 0) {
    const double sigma_cells = options_.smoothing_sigma_m / resolution_m_;
    const int radius = std::min(8, static_cast<int>(std::ceil(2.0 * sigma_cells)));
    float weights[9];
    for (int d = 0; d <= radius; ++d)
      weights[d] = static_cast<float>(std::exp(-0.5 * d * d / (sigma_cells * sigma_cells)));
    float* tmp = scratch_.data() + cells;
    // Pass 1 along rows into tmp, pass 2 along columns back into fine; both run over
    // contiguous rows (the compiler vectorises them).
    std::copy(fine, fine + cells, tmp);
    for (int y = 0; y < height; ++y) {
      const float* in = fine + static_cast<size_t>(y) * width;
      float* out = tmp + static_cast<size_t>(y) * width;
      for (int d = 1; d <= radius && d < width; ++d) {
        const float w = weights[d];
        for (int x = d; x < width; ++x) out[x] = std::max(out[x], w * in[x - d]);
        for (int x = 0; x + d < width; ++x) out[x] = std::max(out[x], w * in[x + d]);
      }
    }
    std::copy(tmp, tmp + cells, fine);
    for (int y = 0; y < height; ++y) {
      float* out = fine + static_cast<size_t>(y) * width;
      for (int d = 1; d <= radius; ++d) {
        const float w = weights[d];
        for (int other : {y - d, y + d}) {
          if (other < 0 || other >= height) continue;
          const float* in = tmp + static_cast<size_t>(other) * width;
          for (int x = 0; x < width; ++x) out[x] = std::max(out[x], w * in[x]);
        }
      }
    }
  }
}

void CorrelationGrid::PadLevels(int levels) {
  const int width = width_, height = height_, stride = stride_, pad = pad_;
  const std::uint8_t outside = outside_value_;
  // Levels beyond this build's depth keep their buffers for a deeper build to come.
  if (static_cast<int>(levels_.size()) < levels) levels_.resize(levels);
  level_count_ = levels;
  // Every level is outside_value_ but where its loop below writes: level h the windows
  // starting in [-(2^h - 1), width) × [-(2^h - 1), height). Only the rest is filled: the
  // padding is most of a level, but a wide search's level holds megabytes.
  const size_t total = static_cast<size_t>(stride) * rows_;
  for (int h = 0; h < levels; ++h) {
    std::vector<std::uint8_t>& level = levels_[h];
    level.resize(total);
    std::uint8_t* data = level.data();
    const int first = pad - ((1 << h) - 1);  // first written row and column
    const int end_row = pad + height, end_col = pad + width;
    std::fill(data, data + static_cast<size_t>(first) * stride, outside);
    for (int row = first; row < end_row; ++row) {
      std::uint8_t* line = data + static_cast<size_t>(row) * stride;
      std::fill(line, line + first, outside);
      std::fill(line + end_col, line + stride, outside);
    }
    std::fill(data + static_cast<size_t>(end_row) * stride, data + total, outside);
  }
}

void CorrelationGrid::FillLevels() {
  const int width = width_, height = height_, stride = stride_, pad = pad_;
  const std::uint8_t outside = outside_value_;
  const int levels = level_count_;
  const float* fine = scratch_.data();
  for (int y = 0; y < height; ++y) {
    std::uint8_t* out = levels_[0].data() + static_cast<size_t>(y + pad) * stride + pad;
    const float* in = fine + static_cast<size_t>(y) * width;
    for (int x = 0; x < width; ++x)
      out[x] = std::max(outside, static_cast<std::uint8_t>(in[x] + 0.5f));  // in [0, 255]
  }

  // Level h from level h-1: the 2^h window starting at x is the union of the 2^(h-1)
  // windows starting at x and x + 2^(h-1), so a level costs three max per cell (the
  // doubling form of the sliding-window max, O(n) per level). Only windows starting in
  // [-(2^h - 1), width) reach into the box; the others keep outside_value_.
  for (int h = 1; h < levels; ++h) {
    const int s = 1 << (h - 1);
    const int reach = (1 << h) - 1;
    const std::uint8_t* prev = levels_[h - 1].data();
    std::uint8_t* level = levels_[h].data();
    for (int y = -reach; y < height; ++y) {
      const size_t row = static_cast<size_t>(y + pad) * stride + pad;
      const std::uint8_t* a = prev + row;
      const std::uint8_t* b = prev + row + static_cast<size_t>(s) * stride;
      std::uint8_t* out = level + row;
      for (int x = -reach; x < width; ++x)
        out[x] = std::max(std::max(a[x], a[x + s]), std::max(b[x], b[x + s]));
    }
  }
}

int CorrelationGrid::Value(int level, const CellIndex& cell) const {
  if (level < 0 || level >= levels()) Die("CorrelationGrid::Value", "level out of range");
  const auto stored = [this](int c, int min, int size) {
    return static_cast<int>(std::clamp(static_cast<double>(c) - min + pad_, 0.0, size - 1.0));
  };
  // Cells beyond the stored range score as its border, outside_value_.
  const int x = stored(cell.x, box_.min.x, stride_);
  const int y = stored(cell.y, box_.min.y, rows_);
  return levels_[level][static_cast<size_t>(y) * stride_ + x];
}

bool CorrelativeScanMatcherOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(linear_window_m >= 0.0 && linear_window_m <= 100.0))
    return fail("linear_window_m must be in [0, 100]");
  if (!(angular_window_rad >= 0.0 && angular_window_rad <= M_PI))
    return fail("angular_window_rad must be in [0, pi]");
  if (!(max_range_m > 0.0 && max_range_m <= 100.0)) return fail("max_range_m must be in (0, 100]");
  if (!(max_points >= 1 && max_points <= 100000)) return fail("max_points must be in [1, 1e5]");
  if (!(min_points >= 1 && min_points <= max_points))
    return fail("min_points must be in [1, max_points]");
  if (!(branch_and_bound_depth >= 1 && branch_and_bound_depth <= 10))
    return fail("branch_and_bound_depth must be in [1, 10]");
  if (!(min_score >= 0.0 && min_score <= 1.0)) return fail("min_score must be in [0, 1]");
  return true;
}

CorrelativeScanMatcher::CorrelativeScanMatcher(const CorrelativeScanMatcherOptions& options)
    : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) Die("CorrelativeScanMatcher: invalid options", why);
  children_.resize(options_.branch_and_bound_depth);
  block_sums_.resize(options_.branch_and_bound_depth);
}

void CorrelativeScanMatcher::SelectPoints(const LaserScan& scan,
                                          std::vector<Eigen::Vector2d>* points_robot) const {
  points_robot->clear();
  const auto usable = [&](int i) {
    return scan.IsHit(i) && scan.ranges_m[i] <= options_.max_range_m;
  };
  int hits = 0;
  for (int i = 0; i < scan.size(); ++i) hits += usable(i);
  if (hits == 0) return;
  const int stride = (hits + options_.max_points - 1) / options_.max_points;
  int seen = 0;
  for (int i = 0; i < scan.size(); ++i) {
    if (!usable(i) || seen++ % stride != 0) continue;
    const double r = scan.ranges_m[i];
    const double b = scan.Bearing(i);
    points_robot->push_back(scan.T_robot_laser * Eigen::Vector2d(r * std::cos(b), r * std::sin(b)));
  }
}

bool CorrelativeScanMatcher::Prepare(const CorrelationGrid& grid,
                                     const std::vector<Eigen::Vector2d>& points_robot,
                                     const Pose2& center, const std::optional<Window>& window,
                                     CorrelativeMatchResult* result) {
  *result = CorrelativeMatchResult();
  result->pose = center;
  num_points_ = static_cast<int>(points_robot.size());
  result->points = num_points_;
  if (num_points_ < options_.min_points) {
    result->status = CorrelativeMatchStatus::kTooFewPoints;
    return false;
  }
  if (grid.known_cells() == 0) {
    result->status = CorrelativeMatchStatus::kEmptyGrid;
    return false;
  }
  const double resolution = grid.resolution_m();
  grid_resolution_ = resolution;
  linear_window_m_ = window ? std::clamp(window->linear_m, 0.0, options_.linear_window_m)
                            : options_.linear_window_m;
  angular_window_rad_ = window ? std::clamp(window->angular_rad, 0.0, options_.angular_window_rad)
                               : options_.angular_window_rad;
  linear_cells_ = static_cast<int>(std::ceil(linear_window_m_ / resolution - 1e-9));
  if (grid.levels() < options_.branch_and_bound_depth || grid.search_cells_ < linear_cells_)
    Die("CorrelativeScanMatcher::Match", "the grid was built for a smaller window or depth");
  // Hess et al. Eq. 7: the step that moves the farthest point by at most one cell.
  double max_range = resolution;
  for (const Eigen::Vector2d& p : points_robot) max_range = std::max(max_range, p.norm());
  angular_step_rad_ = std::acos(
      std::clamp(1.0 - resolution * resolution / (2.0 * max_range * max_range), -1.0, 1.0));
  const int half_angles =
      static_cast<int>(std::ceil(angular_window_rad_ / angular_step_rad_ - 1e-9));
  num_angles_ = 2 * half_angles + 1;
  has_exclusion_ = window && window->excluded;
  if (has_exclusion_) {
    excluded_x_ = static_cast<int>(std::lround((window->excluded->x - center.x) / resolution));
    excluded_y_ = static_cast<int>(std::lround((window->excluded->y - center.y) / resolution));
    excluded_angle_ =
        half_angles + static_cast<int>(std::lround(WrapAngle(window->excluded->yaw - center.yaw) /
                                                   angular_step_rad_));
    excluded_cells_ = static_cast<int>(std::ceil(window->excluded_m / resolution));
    excluded_angles_ = static_cast<int>(std::ceil(window->excluded_rad / angular_step_rad_));
  }
  result->angular_step_rad = angular_step_rad_;
  result->linear_window_m = linear_window_m_;
  result->angular_window_rad = angular_window_rad_;
  const double sum_per_score = double{CorrelationGrid::kMaxValue} * num_points_;
  penalty_per_cell_ =
      window ? std::max(0.0, window->score_per_m) * resolution * sum_per_score : 0.0;
  penalty_per_angle_ =
      window ? std::max(0.0, window->score_per_rad) * angular_step_rad_ * sum_per_score : 0.0;

  // Each rotation is applied once, and its points discretised once; a translation of the
  // candidate by whole cells then adds one constant to every point's index. A point whose
  // cell lies farther than the window from every level's reach reads outside_value_ at
  // every candidate: it is summed once. The others, within `window + 2^top` of the box,
  // stay within the grid's padding at every offset of the window, so Score checks nothing.
  stride_ = grid.stride_;
  const int top = options_.branch_and_bound_depth - 1;
  const int low = -((1 << top) - 1) - linear_cells_;
  const int high_x = grid.width_ - 1 + linear_cells_;
  const int high_y = grid.height_ - 1 + linear_cells_;
  const size_t total = static_cast<size_t>(num_angles_) * num_points_;
  indices_.resize(total);
  index_counts_.assign(num_angles_, 0);
  outside_sums_.assign(num_angles_, 0);
  const double inv_resolution = 1.0 / resolution;
  const auto relative = [&](double world, int min_cell) {
    const double cell = std::floor(world * inv_resolution) - min_cell;
    return static_cast<int>(std::clamp(cell, -kMaxRelativeCell, kMaxRelativeCell));
  };
  for (int a = 0; a < num_angles_; ++a) {
    const double yaw = center.yaw + (a - half_angles) * angular_step_rad_;
    const double c = std::cos(yaw), s = std::sin(yaw);
    int* indices = indices_.data() + static_cast<size_t>(a) * num_points_;
    int count = 0;
    for (const Eigen::Vector2d& p : points_robot) {
      const int x = relative(c * p.x() - s * p.y() + center.x, grid.box().min.x);
      const int y = relative(s * p.x() + c * p.y() + center.y, grid.box().min.y);
      if (x < low || x > high_x || y < low || y > high_y) {
        outside_sums_[a] += grid.outside_value_;
      } else {
        indices[count++] = (y + grid.pad_) * stride_ + x + grid.pad_;
      }
    }
    index_counts_[a] = count;
  }
  min_sum_ = static_cast<int>(
      std::ceil(options_.min_score * CorrelationGrid::kMaxValue * num_points_ - 1e-9));
  nodes_scored_ = 0;
  return true;
}

int CorrelativeScanMatcher::Score(const std::uint8_t* cells, int angle, int x, int y, int bound,
                                  const int* bound_suffix, int* block_sums) const {
  const int* indices = indices_.data() + static_cast<size_t>(angle) * num_points_;
  const int count = index_counts_[angle];
  const int shift = y * stride_ + x;
  int sum = outside_sums_[angle];
  for (int b = 0, begin = 0; begin < count; ++b, begin += kBlock) {
    const int end = std::min(begin + kBlock, count);
    int block = 0;
    for (int i = begin; i < end; ++i) block += cells[indices[i] + shift];
    block_sums[b] = block;
    sum += block;
    const int reachable = sum + bound_suffix[b + 1];
    if (reachable <= bound) return reachable;
  }
  return sum;
}

// Hess et al. Algorithm 3. Each candidate's score at its level is an upper bound of the
// score of every leaf below it (a level-h cell is the max of the fine cells its leaves
// read), so a candidate scoring no more than the best leaf found cannot hold a better one;
// with the candidates sorted, neither can those after it. Children are scored against the
// best so far and dropped when they cannot beat it: the best only grows, so they would be
// pruned when their turn came, and the others keep their order. The same argument per
// block of points: a child's cell lies inside its parent's, so the parent's sum over the
// blocks still to come bounds the child's, and a child falling behind its parent by more
// than the parent's lead over the best stops scoring there.
void CorrelativeScanMatcher::Search(const CorrelationGrid& grid, int level,
                                    std::vector<Candidate>* candidates, Candidate* best) {
  for (const Candidate& candidate : *candidates) {
    if (candidate.score <= best->score) break;
    if (level == 0) {  // a search of depth 1: the roots are leaves
      if (!Excluded(candidate.angle, candidate.x, candidate.y)) *best = candidate;
      continue;
    }
    const int blocks = (index_counts_[candidate.angle] + kBlock - 1) / kBlock;
    const int* sums = block_sums_[level].data() + static_cast<size_t>(candidate.row) * num_blocks_;
    suffix_[blocks] = 0;
    for (int b = blocks - 1; b >= 0; --b) suffix_[b] = suffix_[b + 1] + sums[b];
    std::vector<Candidate>& children = children_[level - 1];
    children.clear();
    int* child_sums = block_sums_[level - 1].data();
    const std::uint8_t* child_cells = grid.levels_[level - 1].data();
    const int half = 1 << (level - 1);
    for (int dx = 0; dx <= half; dx += half) {
      const int x = candidate.x + dx;
      if (x > linear_cells_) break;
      for (int dy = 0; dy <= half; dy += half) {
        const int y = candidate.y + dy;
        if (y > linear_cells_) break;
        ++nodes_scored_;
        const int row = static_cast<int>(children.size());
        const int penalty = Penalty(candidate.angle, x, y, half);
        const int score =
            Score(child_cells, candidate.angle, x, y, best->score + penalty, suffix_.data(),
                  child_sums + static_cast<size_t>(row) * num_blocks_) -
            penalty;
        if (score <= best->score) continue;
        // Leaves in the order a stable sort would give them: the first of the best wins.
        if (level == 1) {
          if (!Excluded(candidate.angle, x, y)) *best = {candidate.angle, x, y, score, row};
        } else {
          children.push_back({candidate.angle, x, y, score, row});
        }
      }
    }
    if (level == 1) continue;
    // At most four children: std::sort sorts so few by insertion, which keeps ties in order.
    std::sort(children.begin(), children.end(),
              [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
    Search(grid, level - 1, &children, best);
  }
}

void CorrelativeScanMatcher::Finish(const Pose2& center, const Candidate& best,
                                    CorrelativeMatchResult* result) const {
  result->nodes_scored = nodes_scored_;
  // The prior chose the pose; its unpenalised score must reach min_score.
  const int raw = best.angle < 0 ? 0 : best.score + Penalty(best.angle, best.x, best.y, 1);
  if (best.angle < 0 || raw < min_sum_) {
    result->status = CorrelativeMatchStatus::kBelowMinScore;
    return;
  }
  const int half_angles = num_angles_ / 2;
  // Angle a rotated the points by center.yaw + (a - half_angles)·step; the offsets are cells.
  result->status = CorrelativeMatchStatus::kMatched;
  result->pose = Pose2(center.x + best.x * grid_resolution_, center.y + best.y * grid_resolution_,
                       center.yaw + (best.angle - half_angles) * angular_step_rad_);
  result->score = static_cast<double>(raw) / (CorrelationGrid::kMaxValue * num_points_);
  result->on_window_edge =
      std::max(std::abs(result->pose.x - center.x), std::abs(result->pose.y - center.y)) >
          linear_window_m_ - grid_resolution_ ||
      std::abs(WrapAngle(result->pose.yaw - center.yaw)) > angular_window_rad_ - angular_step_rad_;
}

CorrelativeScanMatcher::Candidate CorrelativeScanMatcher::NoneFound() const {
  // Prunes every pose whose score, less the largest penalty of the window, cannot reach
  // min_score (without a prior: every pose that cannot reach it).
  Candidate none;
  none.angle = -1;
  none.score = min_sum_ - 1 - Penalty(0, linear_cells_, linear_cells_, 1);
  return none;
}

CorrelativeMatchResult CorrelativeScanMatcher::Match(const CorrelationGrid& grid,
                                                     const LaserScan& scan, const Pose2& center) {
  SelectPoints(scan, &points_scratch_);
  return Match(grid, points_scratch_, center);
}

CorrelativeMatchResult CorrelativeScanMatcher::Match(
    const CorrelationGrid& grid, const std::vector<Eigen::Vector2d>& points_robot,
    const Pose2& center, const std::optional<Window>& window) {
  CorrelativeMatchResult result;
  if (!Prepare(grid, points_robot, center, window, &result)) return result;
  const int top = options_.branch_and_bound_depth - 1;
  const int step = 1 << top;
  const std::uint8_t* top_cells = grid.levels_[top].data();
  const int per_angle = (2 * linear_cells_ / step + 1) * (2 * linear_cells_ / step + 1);
  num_blocks_ = (num_points_ + kBlock - 1) / kBlock;
  for (int level = 0; level < top; ++level)
    block_sums_[level].resize(static_cast<size_t>(4) * num_blocks_);
  block_sums_[top].resize(static_cast<size_t>(num_angles_) * per_angle * num_blocks_);
  suffix_.assign(num_blocks_ + 1, 0);  // roots: no bound, every root is scored in full
  std::vector<Candidate>& roots = children_[top];
  roots.clear();
  for (int a = 0; a < num_angles_; ++a)
    for (int x = -linear_cells_; x <= linear_cells_; x += step)
      for (int y = -linear_cells_; y <= linear_cells_; y += step) {
        const int row = static_cast<int>(roots.size());
        const int score = Score(top_cells, a, x, y, -1, suffix_.data(),
                                block_sums_[top].data() + static_cast<size_t>(row) * num_blocks_) -
                          Penalty(a, x, y, step);
        roots.push_back({a, x, y, score, row});
      }
  nodes_scored_ += static_cast<std::int64_t>(roots.size());
  std::sort(roots.begin(), roots.end(),
            [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  Candidate best = NoneFound();
  Search(grid, top, &roots, &best);
  Finish(center, best, &result);
  return result;
}

CorrelativeMatchResult CorrelativeScanMatcher::MatchExhaustive(
    const CorrelationGrid& grid, const std::vector<Eigen::Vector2d>& points_robot,
    const Pose2& center, const std::optional<Window>& window) {
  CorrelativeMatchResult result;
  if (!Prepare(grid, points_robot, center, window, &result)) return result;
  Candidate best = NoneFound();
  num_blocks_ = (num_points_ + kBlock - 1) / kBlock;
  block_sums_[0].resize(num_blocks_);
  suffix_.assign(num_blocks_ + 1, 0);
  const std::uint8_t* fine = grid.levels_[0].data();
  for (int a = 0; a < num_angles_; ++a)
    for (int x = -linear_cells_; x <= linear_cells_; ++x)
      for (int y = -linear_cells_; y <= linear_cells_; ++y) {
        const int score =
            Score(fine, a, x, y, -1, suffix_.data(), block_sums_[0].data()) - Penalty(a, x, y, 1);
        if (score > best.score && !Excluded(a, x, y)) best = {a, x, y, score, 0};
      }
  nodes_scored_ =
      static_cast<std::int64_t>(num_angles_) * (2 * linear_cells_ + 1) * (2 * linear_cells_ + 1);
  Finish(center, best, &result);
  return result;
}

frontend::ScanToMapResult RefineCorrelativeMatch(const frontend::ScanToMapMatcher& refiner,
                                                 const mapping::OccupancyGrid& submap,
                                                 const frontend::ScanPoints& points,
                                                 const Pose2& coarse,
                                                 mapping::LocalDistanceMap* distance_map) {
  Eigen::Vector2d min_world = coarse.translation();
  Eigen::Vector2d max_world = coarse.translation();
  for (const Eigen::Vector2d& p : points.points_robot) {
    const Eigen::Vector2d q = coarse * p;
    min_world = min_world.cwiseMin(q);
    max_world = max_world.cwiseMax(q);
  }
  // Obstacles up to max_distance beyond the points still shape their distances.
  const double margin = distance_map->options().max_distance_m + 2.0 * submap.resolution_m();
  distance_map->Build(submap, min_world.array() - margin, max_world.array() + margin);
  return refiner.Refine(points, *distance_map, coarse);
}

}  // namespace hslam::backend
