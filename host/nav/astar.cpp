#include "host/nav/astar.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace ge::nav {

namespace {
constexpr std::uint8_t kUnseen = 0, kOpen = 1, kClosed = 2;
constexpr std::int32_t kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr std::int32_t kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
}  // namespace

AStar::AStar(const AStarConfig& config) : config_(config) {
  // Costs are 32-bit: a path of max_cells steps at 1414 x the largest weight must fit.
  const std::uint64_t worst =
      static_cast<std::uint64_t>(config.max_cells) * kDiagonal *
      std::max({config.unknown_weight, config.escape_weight, config.caution_weight, 1u});
  if (config.max_cells == 0 || worst >= 0xFFFFFFFFull / 2) {
    throw std::invalid_argument("nav A*: max_cells " + std::to_string(config.max_cells) +
                                " with these weights overflows 32-bit costs; use a smaller "
                                "local map or smaller unknown/escape weights");
  }
  if (config.unknown_weight < 1 || config.escape_weight < 1 || config.caution_weight < 1) {
    throw std::invalid_argument(
        "nav A*: unknown_weight, escape_weight and caution_weight must be >= 1 (the "
        "octile heuristic assumes no step is cheaper than free)");
  }
  const std::size_t n = config.max_cells + 1;
  g_.assign(n, 0);
  f_.assign(n, 0);
  parent_.assign(n, -1);
  state_.assign(n, kUnseen);
  heap_.assign(n, 0);
  heap_pos_.assign(n, 0);
}

std::uint32_t AStar::octile(Cell a, Cell b) noexcept {
  const auto dx = static_cast<std::uint32_t>(std::abs(a.x - b.x));
  const auto dy = static_cast<std::uint32_t>(std::abs(a.y - b.y));
  const std::uint32_t lo = std::min(dx, dy), hi = std::max(dx, dy);
  return kStraight * (hi - lo) + kDiagonal * lo;
}

std::uint32_t AStar::step_weight(std::uint8_t from, std::uint8_t to,
                                 const AStarConfig& config) noexcept {
  switch (to) {
    case kFree: return 1;
    case kUnknown: return config.unknown_weight;
    case kCaution: return std::max(config.caution_weight, config.unknown_weight);
    case kInflated: return from == kInflated ? config.escape_weight : 0;
    default: return 0;
  }
}

bool AStar::heap_less(std::uint32_t a, std::uint32_t b) const noexcept {
  // Lower f first; on ties the deeper node (larger g), then the lower id: deterministic.
  if (f_[a] != f_[b]) return f_[a] < f_[b];
  if (g_[a] != g_[b]) return g_[a] > g_[b];
  return a < b;
}

void AStar::sift_up(std::size_t i) noexcept {
  const std::uint32_t node = heap_[i];
  while (i > 0) {
    const std::size_t p = (i - 1) / 2;
    if (!heap_less(node, heap_[p])) break;
    heap_[i] = heap_[p];
    heap_pos_[heap_[i]] = static_cast<std::uint32_t>(i);
    i = p;
  }
  heap_[i] = node;
  heap_pos_[node] = static_cast<std::uint32_t>(i);
}

void AStar::sift_down(std::size_t i) noexcept {
  const std::uint32_t node = heap_[i];
  for (;;) {
    std::size_t c = 2 * i + 1;
    if (c >= heap_size_) break;
    if (c + 1 < heap_size_ && heap_less(heap_[c + 1], heap_[c])) ++c;
    if (!heap_less(heap_[c], node)) break;
    heap_[i] = heap_[c];
    heap_pos_[heap_[i]] = static_cast<std::uint32_t>(i);
    i = c;
  }
  heap_[i] = node;
  heap_pos_[node] = static_cast<std::uint32_t>(i);
}

void AStar::heap_push_or_decrease(std::uint32_t node) noexcept {
  if (state_[node] == kOpen) {
    sift_up(heap_pos_[node]);  // f only decreases
    return;
  }
  state_[node] = kOpen;
  heap_[heap_size_] = node;
  sift_up(heap_size_++);
}

std::uint32_t AStar::heap_pop() noexcept {
  const std::uint32_t top = heap_[0];
  --heap_size_;
  if (heap_size_ > 0) {
    heap_[0] = heap_[heap_size_];
    sift_down(0);
  }
  return top;
}

std::size_t AStar::write_path(std::int32_t last, std::span<Cell> path_out) const noexcept {
  const auto w = static_cast<std::uint32_t>(last_grid_->width);
  std::size_t len = 0;
  for (std::int32_t p = last; p >= 0; p = parent_[static_cast<std::size_t>(p)]) ++len;
  len = std::min(len, path_out.size());
  std::size_t i = len;
  for (std::int32_t p = last; p >= 0 && i > 0; p = parent_[static_cast<std::size_t>(p)]) {
    const auto u = static_cast<std::uint32_t>(p);
    path_out[--i] = {static_cast<std::int32_t>(u % w), static_cast<std::int32_t>(u / w)};
  }
  return len;
}

std::size_t AStar::path_to(Cell c, std::span<Cell> path_out) const noexcept {
  if (last_grid_ == nullptr || !last_grid_->inside(c)) {
    return 0;
  }
  const std::uint32_t node =
      static_cast<std::uint32_t>(c.y) * static_cast<std::uint32_t>(last_grid_->width) +
      static_cast<std::uint32_t>(c.x);
  if (state_[node] != kClosed || last_grid_->at(c) == kInflated) return 0;
  return write_path(static_cast<std::int32_t>(node), path_out);
}

PlanResult AStar::plan(const CostGrid& grid, Cell start, Cell goal, std::span<Cell> path_out,
                       bool nearest_on_failure) noexcept {
  PlanResult r;
  last_grid_ = nullptr;
  const auto w = grid.width, h = grid.height;
  const std::size_t n = static_cast<std::size_t>(std::max(w, 0)) * std::max(h, 0);
  if (n == 0 || n > config_.max_cells || grid.cells.size() < n) {
    r.status = PlanStatus::kTooLarge;
    return r;
  }
  if (!grid.inside(start) || grid.at(start) == kOccupied) {
    r.status = PlanStatus::kStartBlocked;
    return r;
  }
  r.goal_outside = !grid.inside(goal);
  const bool goal_blocked =
      !r.goal_outside && (grid.at(goal) == kOccupied || grid.at(goal) == kInflated);
  if (goal_blocked && !nearest_on_failure) {
    r.status = PlanStatus::kNoPath;
    return r;
  }
  last_grid_ = &grid;
  const auto virtual_goal = static_cast<std::uint32_t>(n);
  std::fill_n(state_.begin(), n + 1, kUnseen);
  heap_size_ = 0;
  auto id = [w](Cell c) {
    return static_cast<std::uint32_t>(c.y) * static_cast<std::uint32_t>(w) +
           static_cast<std::uint32_t>(c.x);
  };
  const std::uint32_t s = id(start);
  // A blocked goal is never the target (a robot inside an inflated zone could otherwise
  // reach an inflated goal through it): the search runs until the open list is empty.
  const std::uint32_t target = r.goal_outside ? virtual_goal
                               : goal_blocked ? virtual_goal + 1
                                              : id(goal);
  g_[s] = 0;
  f_[s] = octile(start, goal);
  parent_[s] = -1;
  heap_push_or_decrease(s);
  // The nearest reachable cell so far (nearest_on_failure): smallest h, then smallest g.
  std::uint32_t best = s;
  std::uint32_t best_h = f_[s];
  bool best_standable = grid.at(start) != kInflated;

  auto relax = [&](std::uint32_t from, std::uint32_t to, std::uint32_t step, std::uint32_t hval) {
    if (state_[to] == kClosed) return;
    const std::uint32_t g = g_[from] + step;
    if (state_[to] == kOpen && g >= g_[to]) return;
    g_[to] = g;
    f_[to] = g + hval;
    parent_[to] = static_cast<std::int32_t>(from);
    heap_push_or_decrease(to);
  };

  bool found = false;
  while (heap_size_ > 0) {
    const std::uint32_t cur = heap_pop();
    state_[cur] = kClosed;
    ++r.expanded;
    if (cur == target) {
      found = true;
      break;
    }
    const Cell c{static_cast<std::int32_t>(cur % static_cast<std::uint32_t>(w)),
                 static_cast<std::int32_t>(cur / static_cast<std::uint32_t>(w))};
    const std::uint8_t here = grid.at(c);
    if (nearest_on_failure && here != kInflated) {
      const std::uint32_t hc = f_[cur] - g_[cur];
      if (!best_standable || hc < best_h || (hc == best_h && g_[cur] < g_[best])) {
        best = cur;
        best_h = hc;
        best_standable = true;
      }
    }
    if (r.goal_outside && here != kInflated &&
        (c.x == 0 || c.y == 0 || c.x == w - 1 || c.y == h - 1)) {
      relax(cur, virtual_goal, octile(c, goal), 0);
    }
    for (int k = 0; k < 8; ++k) {
      const Cell nb{c.x + kDx[k], c.y + kDy[k]};
      if (!grid.inside(nb)) continue;
      const std::uint32_t wgt = step_weight(here, grid.at(nb), config_);
      if (wgt == 0) continue;
      if (k >= 4 && (step_weight(here, grid.at({nb.x, c.y}), config_) == 0 ||
                     step_weight(here, grid.at({c.x, nb.y}), config_) == 0)) {
        continue;
      }
      relax(cur, id(nb), (k < 4 ? kStraight : kDiagonal) * wgt, octile(nb, goal));
    }
  }
  if (!found) {
    if (!nearest_on_failure) {
      r.status = PlanStatus::kNoPath;
      return r;
    }
    r.status = PlanStatus::kPartial;
    r.cost = g_[best];
    r.end = {static_cast<std::int32_t>(best % static_cast<std::uint32_t>(w)),
             static_cast<std::int32_t>(best / static_cast<std::uint32_t>(w))};
    r.end_h = best_h;
    r.goal_outside = false;  // the path ends at r.end, not on the way out
    r.length = write_path(static_cast<std::int32_t>(best), path_out);
    return r;
  }
  r.status = PlanStatus::kFound;
  r.cost = g_[target];
  // Walk back from the target (the virtual goal's parent is the border cell).
  const std::int32_t last = r.goal_outside ? parent_[target] : static_cast<std::int32_t>(target);
  r.length = write_path(last, path_out);
  if (r.length > 0) r.end = path_out[r.length - 1];
  r.end_h = r.goal_outside ? octile(r.end, goal) : 0;
  return r;
}

}  // namespace ge::nav
