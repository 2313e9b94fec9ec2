// Inflation and A* against brute-force references on small random grids.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "host/nav/astar.hpp"
#include "host/nav/inflation.hpp"
#include "tests/support/alloc_guard.hpp"

namespace ge::nav {
namespace {

struct OwnedMap {
  std::vector<std::int8_t> cells;
  LocalMap map;
  OwnedMap(std::int32_t w, std::int32_t h, double cell = 50)
      : cells(static_cast<std::size_t>(w * h), 0) {
    map.width = w;
    map.height = h;
    map.cell_mm = cell;
    map.cells = cells;
  }
  std::int8_t& at(std::int32_t x, std::int32_t y) {
    return cells[static_cast<std::size_t>(y * map.width + x)];
  }
};

OwnedMap random_map(std::mt19937& rng, std::int32_t w, std::int32_t h, double p_occ, double p_unk) {
  OwnedMap m(w, h);
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<int> pct(0, 100);
  for (auto& c : m.cells) {
    const double r = u(rng);
    c = r < p_occ ? static_cast<std::int8_t>(90 + pct(rng) % 11)
                  : (r < p_occ + p_unk ? std::int8_t{-1} : static_cast<std::int8_t>(pct(rng) % 90));
  }
  return m;
}

TEST(Inflation, MatchesBruteForceDiscOnRandomMaps) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const double radius = 40.0 + 15.0 * (trial % 20);  // 0.8 .. 6.5 cells
    // The second half with a caution band 0.5 .. 3 cells wider (kCaution).
    const double caution = trial < 20 ? 0.0 : radius + 25.0 + 6.0 * (trial - 20);
    Inflator inf({50, radius, 90, 40 * 30, caution});
    OwnedMap m = random_map(rng, 23, 17, 0.05, 0.2);
    ASSERT_TRUE(inf.inflate(m.map));
    const CostGrid& g = inf.grid();
    for (std::int32_t y = 0; y < 17; ++y) {
      for (std::int32_t x = 0; x < 23; ++x) {
        const std::int8_t p = m.at(x, y);
        std::uint8_t want = p < 0 ? kUnknown : (p >= 90 ? kOccupied : kFree);
        if (want != kOccupied) {
          for (std::int32_t oy = 0; oy < 17; ++oy) {
            for (std::int32_t ox = 0; ox < 23; ++ox) {
              const double d2 = 2500.0 * ((ox - x) * (ox - x) + (oy - y) * (oy - y));
              if (m.at(ox, oy) < 90) continue;
              if (d2 <= radius * radius + 1e-6) {
                want = kInflated;
              } else if (d2 <= caution * caution + 1e-6 && want != kInflated) {
                want = kCaution;
              }
            }
          }
        }
        ASSERT_EQ(g.at({x, y}), want) << "trial " << trial << " cell " << x << "," << y;
      }
    }
  }
}

TEST(Inflation, ThresholdSplitsOccupiedFromFreeAndKeepsUnknown) {
  Inflator inf({50, 0, 90, 16});
  OwnedMap m(3, 1);
  m.cells = {89, 90, -1};
  m.map.cells = m.cells;
  ASSERT_TRUE(inf.inflate(m.map));
  EXPECT_EQ(inf.grid().at({0, 0}), kFree);
  EXPECT_EQ(inf.grid().at({1, 0}), kOccupied);
  EXPECT_EQ(inf.grid().at({2, 0}), kUnknown);
}

TEST(Inflation, RejectsMapOfOtherCellSizeOrTooLarge) {
  Inflator inf({50, 100, 90, 100});
  OwnedMap wrong_cell(5, 5, 100);
  EXPECT_FALSE(inf.inflate(wrong_cell.map));
  OwnedMap too_big(11, 10);
  EXPECT_FALSE(inf.inflate(too_big.map));
  OwnedMap fits(10, 10);
  EXPECT_TRUE(inf.inflate(fits.map));
  EXPECT_THROW(Inflator({0, 100, 90, 100}), std::invalid_argument);
}

// Reference: Dijkstra by exhaustive relaxation over all cells, the same move rules written
// out independently of astar.cpp.
struct Reference {
  std::vector<std::uint64_t> dist;
  static constexpr std::uint64_t kInf = std::numeric_limits<std::uint64_t>::max();
};

std::uint32_t ref_weight(std::uint8_t from, std::uint8_t to, const AStarConfig& c) {
  if (to == kFree) return 1;
  if (to == kUnknown) return c.unknown_weight;
  if (to == kCaution) return std::max(c.caution_weight, c.unknown_weight);
  if (to == kInflated && from == kInflated) return c.escape_weight;
  return 0;
}

Reference dijkstra(const CostGrid& g, Cell start, const AStarConfig& c) {
  const std::int32_t w = g.width, h = g.height;
  Reference r;
  r.dist.assign(static_cast<std::size_t>(w * h), Reference::kInf);
  std::vector<bool> done(r.dist.size(), false);
  r.dist[static_cast<std::size_t>(start.y * w + start.x)] = 0;
  for (;;) {
    std::size_t best = r.dist.size();
    for (std::size_t i = 0; i < r.dist.size(); ++i) {
      if (!done[i] && r.dist[i] != Reference::kInf &&
          (best == r.dist.size() || r.dist[i] < r.dist[best]))
        best = i;
    }
    if (best == r.dist.size()) break;
    done[best] = true;
    const Cell cur{static_cast<std::int32_t>(best) % w, static_cast<std::int32_t>(best) / w};
    for (std::int32_t dy = -1; dy <= 1; ++dy) {
      for (std::int32_t dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const Cell nb{cur.x + dx, cur.y + dy};
        if (!g.inside(nb)) continue;
        const std::uint32_t wt = ref_weight(g.at(cur), g.at(nb), c);
        if (wt == 0) continue;
        if (dx != 0 && dy != 0 &&
            (ref_weight(g.at(cur), g.at({nb.x, cur.y}), c) == 0 ||
             ref_weight(g.at(cur), g.at({cur.x, nb.y}), c) == 0)) {
          continue;
        }
        const std::uint64_t nd = r.dist[best] + (dx != 0 && dy != 0 ? 1414u : 1000u) * wt;
        auto& d = r.dist[static_cast<std::size_t>(nb.y * w + nb.x)];
        if (nd < d) d = nd;
      }
    }
  }
  return r;
}

std::uint64_t path_cost(const CostGrid& g, std::span<const Cell> p, const AStarConfig& c) {
  std::uint64_t cost = 0;
  for (std::size_t i = 1; i < p.size(); ++i) {
    const std::int32_t dx = p[i].x - p[i - 1].x, dy = p[i].y - p[i - 1].y;
    EXPECT_TRUE(std::abs(dx) <= 1 && std::abs(dy) <= 1 && (dx != 0 || dy != 0)) << "step " << i;
    const std::uint32_t wt = ref_weight(g.at(p[i - 1]), g.at(p[i]), c);
    EXPECT_NE(wt, 0u) << "path enters a forbidden cell at step " << i;
    cost += (dx != 0 && dy != 0 ? 1414u : 1000u) * wt;
  }
  return cost;
}

// A random 2..16 x 2..16 grid of every cost class (40% free, 20% unknown, 10% caution,
// inflated, occupied 10% and 20%), its cells in cells, and a random start and goal on it.
struct PlanCase {
  CostGrid grid;
  Cell start, goal;
};
PlanCase random_plan_case(std::mt19937& rng, std::vector<std::uint8_t>& cells) {
  std::uniform_int_distribution<std::int32_t> size(2, 16);
  const std::int32_t w = size(rng), h = size(rng);
  cells.assign(static_cast<std::size_t>(w * h), kFree);
  std::uniform_int_distribution<int> kind(0, 9);
  for (auto& c : cells) {
    const int k = kind(rng);
    c = k < 4 ? kFree : (k < 6 ? kUnknown : (k < 7 ? kCaution : (k < 8 ? kInflated : kOccupied)));
  }
  std::uniform_int_distribution<std::int32_t> xs(0, w - 1), ys(0, h - 1);
  const Cell start{xs(rng), ys(rng)};
  const Cell goal{xs(rng), ys(rng)};
  return PlanCase{CostGrid{cells, w, h, 50, 0, 0}, start, goal};
}

TEST(AStar, SameCostAsExhaustiveDijkstraOnRandomGrids) {
  std::mt19937 rng(11);
  const AStarConfig config{16 * 16, 3, 8, 5};
  AStar astar(config);
  std::vector<Cell> path(config.max_cells);
  int found = 0, none = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<std::uint8_t> cells;
    const auto [g, start, goal] = random_plan_case(rng, cells);
    const std::int32_t w = g.width;
    const PlanResult r = astar.plan(g, start, goal, path);
    if (g.at(start) == kOccupied) {
      EXPECT_EQ(r.status, PlanStatus::kStartBlocked);
      continue;
    }
    const Reference ref = dijkstra(g, start, config);
    const std::uint64_t want = ref.dist[static_cast<std::size_t>(goal.y * w + goal.x)];
    const bool goal_ok = g.at(goal) == kFree || g.at(goal) == kUnknown || g.at(goal) == kCaution;
    if (want == Reference::kInf || !goal_ok) {
      EXPECT_EQ(r.status, PlanStatus::kNoPath) << "trial " << trial;
      ++none;
      continue;
    }
    ASSERT_EQ(r.status, PlanStatus::kFound) << "trial " << trial;
    EXPECT_EQ(r.cost, want) << "trial " << trial;
    ASSERT_GE(r.length, 1u);
    EXPECT_EQ(path[0], start);
    EXPECT_EQ(path[r.length - 1], goal);
    EXPECT_EQ(path_cost(g, {path.data(), r.length}, config), want) << "trial " << trial;
    ++found;
  }
  // Both outcomes are exercised.
  EXPECT_GT(found, 100);
  EXPECT_GT(none, 20);
}

TEST(AStar, NoPathFallsBackToTheReachableCellNearestTheGoal) {
  // nearest_on_failure against the exhaustive reference: when the goal cannot be reached
  // (no path, or its cell inflated or occupied), the path ends on the reachable cell the
  // robot may stand in (not kInflated) with the smallest octile distance to the goal (of
  // equals the cheapest), and is an optimal path to it; a reachable goal is still kFound.
  std::mt19937 rng(23);
  const AStarConfig config{16 * 16, 3, 8, 5};
  AStar astar(config);
  std::vector<Cell> path(config.max_cells), other(config.max_cells);
  int partial = 0, found = 0, kept = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<std::uint8_t> cells;
    const auto [g, start, goal] = random_plan_case(rng, cells);
    const std::int32_t w = g.width, h = g.height;
    if (g.at(start) == kOccupied) continue;
    const PlanResult r = astar.plan(g, start, goal, path, true);
    const Reference ref = dijkstra(g, start, config);
    const auto dist = [&](Cell c) { return ref.dist[static_cast<std::size_t>(c.y * w + c.x)]; };
    const bool goal_ok = g.at(goal) == kFree || g.at(goal) == kUnknown || g.at(goal) == kCaution;
    if (goal_ok && dist(goal) != Reference::kInf) {
      ASSERT_EQ(r.status, PlanStatus::kFound) << "trial " << trial;
      EXPECT_EQ(r.cost, dist(goal));
      ++found;
      continue;
    }
    ASSERT_EQ(r.status, PlanStatus::kPartial) << "trial " << trial;
    // The reference's choice: smallest octile to the goal, then the smallest cost.
    std::uint32_t want_h = std::numeric_limits<std::uint32_t>::max();
    std::uint64_t want_cost = Reference::kInf;
    for (std::int32_t y = 0; y < h; ++y) {
      for (std::int32_t x = 0; x < w; ++x) {
        if (dist({x, y}) == Reference::kInf || g.at({x, y}) == kInflated) continue;
        const std::uint32_t hc = AStar::octile({x, y}, goal);
        if (hc < want_h || (hc == want_h && dist({x, y}) < want_cost)) {
          want_h = hc;
          want_cost = dist({x, y});
        }
      }
    }
    if (want_cost == Reference::kInf) {  // only inflated cells reachable: the start itself
      want_h = AStar::octile(start, goal);
      want_cost = 0;
    }
    EXPECT_EQ(r.end_h, want_h) << "trial " << trial;
    EXPECT_EQ(AStar::octile(r.end, goal), want_h) << "trial " << trial;
    EXPECT_EQ(r.cost, want_cost) << "trial " << trial;
    ASSERT_GE(r.length, 1u);
    EXPECT_EQ(path[0], start);
    EXPECT_EQ(path[r.length - 1], r.end);
    EXPECT_EQ(path_cost(g, {path.data(), r.length}, config), want_cost) << "trial " << trial;
    // path_to: the optimal path to any other reachable cell of that search; none to a cell
    // it did not reach or one inside an inflated zone.
    for (std::int32_t y = 0; y < h; ++y) {
      for (std::int32_t x = 0; x < w; ++x) {
        const std::size_t len = astar.path_to({x, y}, other);
        if (dist({x, y}) == Reference::kInf || g.at({x, y}) == kInflated) {
          EXPECT_EQ(len, 0u) << "trial " << trial << " cell " << x << "," << y;
          continue;
        }
        ASSERT_GE(len, 1u) << "trial " << trial << " cell " << x << "," << y;
        EXPECT_EQ(other[len - 1], (Cell{x, y}));
        EXPECT_EQ(path_cost(g, {other.data(), len}, config), dist({x, y}));
        ++kept;
      }
    }
    ++partial;
  }
  EXPECT_GT(partial, 50);
  EXPECT_GT(found, 50);
  EXPECT_GT(kept, 500);
  // Without the flag the same failure is kNoPath, as before.
  std::vector<std::uint8_t> wall(100, kFree);
  for (std::int32_t y = 0; y < 10; ++y) wall[static_cast<std::size_t>(y * 10 + 5)] = kOccupied;
  CostGrid g{wall, 10, 10, 50, 0, 0};
  EXPECT_EQ(astar.plan(g, {1, 1}, {8, 8}, path).status, PlanStatus::kNoPath);
  const PlanResult r = astar.plan(g, {1, 1}, {8, 8}, path, true);
  ASSERT_EQ(r.status, PlanStatus::kPartial);
  EXPECT_EQ(r.end, (Cell{4, 8}));  // beside the wall, on the goal's row
}

TEST(AStar, GoalOutsideTheGridEndsOnTheBestBorderCell) {
  std::mt19937 rng(5);
  const AStarConfig config{12 * 12, 2, 8};
  AStar astar(config);
  std::vector<Cell> path(config.max_cells);
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<std::uint8_t> cells(144);
    std::uniform_int_distribution<int> kind(0, 9);
    for (auto& c : cells) c = kind(rng) < 7 ? kFree : (kind(rng) < 5 ? kUnknown : kOccupied);
    cells[5 * 12 + 5] = kFree;
    CostGrid g{cells, 12, 12, 50, 0, 0};
    std::uniform_int_distribution<std::int32_t> far(-20, 31);
    Cell goal{far(rng), far(rng)};
    if (g.inside(goal)) goal.x = 40;
    const Reference ref = dijkstra(g, {5, 5}, config);
    std::uint64_t want = Reference::kInf;
    for (std::int32_t y = 0; y < 12; ++y) {
      for (std::int32_t x = 0; x < 12; ++x) {
        const auto d = ref.dist[static_cast<std::size_t>(y * 12 + x)];
        if (d == Reference::kInf || !(x == 0 || y == 0 || x == 11 || y == 11)) continue;
        want = std::min<std::uint64_t>(want, d + AStar::octile({x, y}, goal));
      }
    }
    const PlanResult r = astar.plan(g, {5, 5}, goal, path);
    if (want == Reference::kInf) {
      EXPECT_EQ(r.status, PlanStatus::kNoPath);
      continue;
    }
    ASSERT_EQ(r.status, PlanStatus::kFound) << "trial " << trial;
    EXPECT_TRUE(r.goal_outside);
    EXPECT_EQ(r.cost, want) << "trial " << trial;
    const Cell end = path[r.length - 1];
    EXPECT_TRUE(end.x == 0 || end.y == 0 || end.x == 11 || end.y == 11);
  }
}

TEST(AStar, NoPathIsReportedExplicitly) {
  AStar astar({10 * 10, 2, 8});
  std::vector<Cell> path(100);
  std::vector<std::uint8_t> cells(100, kFree);
  for (std::int32_t y = 0; y < 10; ++y) cells[static_cast<std::size_t>(y * 10 + 5)] = kOccupied;
  CostGrid g{cells, 10, 10, 50, 0, 0};
  EXPECT_EQ(astar.plan(g, {1, 1}, {8, 8}, path).status, PlanStatus::kNoPath);
  EXPECT_EQ(astar.plan(g, {5, 1}, {8, 8}, path).status, PlanStatus::kStartBlocked);
  EXPECT_EQ(astar.plan(g, {-1, 1}, {8, 8}, path).status, PlanStatus::kStartBlocked);
  cells[5 * 10 + 5] = kFree;  // a gap: now there is a way
  EXPECT_EQ(astar.plan(g, {1, 1}, {8, 8}, path).status, PlanStatus::kFound);
  cells[8 * 10 + 8] = kInflated;  // the goal itself in an inflated zone
  EXPECT_EQ(astar.plan(g, {1, 1}, {8, 8}, path).status, PlanStatus::kNoPath);
}

TEST(AStar, EscapesAnInflatedZoneTheRobotStandsIn) {
  AStar astar({10 * 10, 2, 8});
  std::vector<Cell> path(100);
  std::vector<std::uint8_t> cells(100, kFree);
  for (std::int32_t y = 3; y <= 6; ++y) {
    for (std::int32_t x = 3; x <= 6; ++x) cells[static_cast<std::size_t>(y * 10 + x)] = kInflated;
  }
  CostGrid g{cells, 10, 10, 50, 0, 0};
  const PlanResult r = astar.plan(g, {4, 4}, {0, 0}, path);
  ASSERT_EQ(r.status, PlanStatus::kFound);
  // ... but a path from outside never crosses the zone: around it, not through.
  const PlanResult around = astar.plan(g, {0, 4}, {9, 4}, path);
  ASSERT_EQ(around.status, PlanStatus::kFound);
  for (std::size_t i = 0; i < around.length; ++i) EXPECT_NE(g.at(path[i]), kInflated);
}

TEST(AStar, TheCautionBandKeepsPathsAwayFromObstaclesWhereThereIsRoom) {
  // One obstacle cell in the middle of an open 41 x 21 map, start and goal on either side of
  // it on its row. Without a band the path grazes the lethal zone (what a tracked base
  // turning on the spot there would clip); with it, it keeps out of the band.
  const auto min_distance_cells = [](bool band) {
    OwnedMap m(41, 21);
    m.at(20, 10) = 100;
    Inflator inf({50, 150, 90, 41 * 21, band ? 300.0 : 0.0});  // 3 and 6 cells
    EXPECT_TRUE(inf.inflate(m.map));
    AStar astar({41 * 21, 2, 8, 4});
    std::vector<Cell> path(41 * 21);
    const PlanResult r = astar.plan(inf.grid(), {2, 10}, {38, 10}, path);
    EXPECT_EQ(r.status, PlanStatus::kFound);
    double d = 1e9;
    for (std::size_t i = 0; i < r.length; ++i) {
      d = std::min(d, std::hypot(path[i].x - 20.0, path[i].y - 10.0));
    }
    return d;
  };
  EXPECT_LT(min_distance_cells(false), 4.5);  // just outside the 3-cell lethal disc
  EXPECT_GT(min_distance_cells(true), 6.0);   // outside the 6-cell band
}

TEST(AStar, PlansWithoutAllocating) {
  std::mt19937 rng(3);
  AStar astar({80 * 80, 2, 8});
  Inflator inf({50, 200, 90, 80 * 80});
  OwnedMap m = random_map(rng, 80, 80, 0.01, 0.3);
  std::vector<Cell> path(80 * 80);
  m.at(2, 2) = 0;
  m.at(77, 77) = 0;
  test::expect_no_allocations(
      [&] {
        for (int i = 0; i < 20; ++i) {
          ASSERT_TRUE(inf.inflate(m.map));
          (void)astar.plan(inf.grid(), {2, 2}, {77, 77}, path);
        }
      },
      "inflation and A*");
}

}  // namespace
}  // namespace ge::nav
