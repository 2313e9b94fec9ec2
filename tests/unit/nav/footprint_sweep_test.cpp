// The footprint sweep (footprint_sweep.hpp) against a reference written independently: the
// rectangle's corners and edges tested at 1 ms steps of a closed-form motion; a cell the footprint
// touches already is a contact only once it lies deeper in.

#include "host/nav/footprint_sweep.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace ge::nav {
namespace {

// 2 m x 2 m of 50 mm cells centred on the origin, free.
struct SweepMap {
  std::vector<std::int8_t> cells = std::vector<std::int8_t>(40 * 40, 0);
  LocalMap map{cells, 40, 40, 50, -1000, -1000};
  void set(double x, double y, std::int8_t v) {
    const auto cx = static_cast<int>(std::floor((x + 1000) / 50));
    const auto cy = static_cast<int>(std::floor((y + 1000) / 50));
    cells[static_cast<std::size_t>(cy * 40 + cx)] = v;
  }
  void occupy(double x, double y) { set(x, y, 100); }
};

// Reference motion: speed v until latency, then braking; heading omega * t throughout.
// Position by the closed forms of each phase, integrated at 1 ms (the braking phase has no
// simple closed form with turning). pts: cells outside the footprint at t = 0, a contact
// when one is inside; touching: cells inside at t = 0, a contact when one is deeper in
// (the smaller distance to the edges) by more than kDeeperMm.
double reference_contact(const std::vector<std::array<double, 2>>& pts,
                         const FootprintSweep::Motion& m, double hl, double hw,
                         const std::vector<std::array<double, 2>>& touching = {},
                         double deeper_mm = FootprintSweep::kDeeperMm) {
  auto depth = [&](double fx, double fy) {
    return std::min(hl - std::fabs(fx), hw - std::fabs(fy));
  };
  const double horizon = m.latency_s + std::fabs(m.v_mm_s) / m.decel_mm_s2 + m.extra_s;
  double x = 0, y = 0;
  const double dt = 1e-3;
  for (double t = 0; t < horizon; t += dt) {
    const double u = t < m.latency_s
                         ? m.v_mm_s
                         : std::max(0.0, m.v_mm_s - m.decel_mm_s2 * (t + dt / 2 - m.latency_s));
    const double th = m.omega_rad_s * (t + dt / 2);
    x += u * std::cos(th) * dt;
    y += u * std::sin(th) * dt;
    const double a = m.omega_rad_s * (t + dt);
    for (const auto& p : pts) {
      const double dx = p[0] - x, dy = p[1] - y;
      const double fx = std::cos(a) * dx + std::sin(a) * dy,
                   fy = -std::sin(a) * dx + std::cos(a) * dy;
      if (std::fabs(fx) <= hl && std::fabs(fy) <= hw) return t + dt;
    }
    for (const auto& p : touching) {
      const double dx = p[0] - x, dy = p[1] - y;
      const double fx = std::cos(a) * dx + std::sin(a) * dy,
                   fy = -std::sin(a) * dx + std::cos(a) * dy;
      if (depth(fx, fy) > depth(p[0], p[1]) + deeper_mm) return t + dt;
    }
  }
  return FootprintSweep::kNever;
}

TEST(FootprintSweep, FirstContactMatchesTheFineStepReference) {
  SweepConfig cfg;  // 400 x 350 mm, margin 10 mm
  FootprintSweep sweep(cfg);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-700, 700), speed(0, 500), turn(-1.5, 1.5);
  const double grow = 25 + cfg.margin_mm;
  int contacts = 0, clear = 0, compared = 0, with_touching = 0;
  for (int trial = 0; trial < 200; ++trial) {
    SweepMap m;
    std::vector<std::array<double, 2>> pts, touching;
    for (int k = 0; k < 8; ++k) {
      const double x = pos(rng), y = pos(rng);
      m.occupy(x, y);
      const double cx = std::floor((x + 1000) / 50) * 50 - 1000 + 25;
      const double cy = std::floor((y + 1000) / 50) * 50 - 1000 + 25;
      const bool inside = std::fabs(cx) <= 200 + grow && std::fabs(cy) <= 175 + grow;  // t = 0
      auto& list = inside ? touching : pts;
      bool seen = false;
      for (const auto& p : list) seen |= p[0] == cx && p[1] == cy;
      if (!seen) list.push_back({cx, cy});
    }
    sweep.gather(&m.map, Pose{0, 0, 0}, 1500);
    ASSERT_EQ(sweep.points(), pts.size());
    ASSERT_EQ(sweep.touching(), touching.size());
    const FootprintSweep::Motion mo{speed(rng), turn(rng), 0.1, 1000, 0.25};
    const double got = sweep.first_contact_s(mo);
    const double want = reference_contact(pts, mo, 200 + grow, 175 + grow, touching);
    ++compared;
    (want == FootprintSweep::kNever ? clear : contacts) += 1;
    if (!touching.empty()) {
      // A cell touching already: its depth may rise and fall between the 50 ms steps, and
      // the two integrations differ by a fraction of a millimetre, so the sweep's contact is
      // bracketed: no earlier than the reference's with the footprint 1 mm larger and half
      // a millimetre less allowed, and (when there is one) no later than a step after the
      // reference's with the footprint 5 mm smaller and 5 mm more allowed.
      ++with_touching;
      const double early = reference_contact(pts, mo, 201 + grow, 176 + grow, touching,
                                             FootprintSweep::kDeeperMm - 0.5);
      const double late = reference_contact(pts, mo, 195 + grow, 170 + grow, touching,
                                            FootprintSweep::kDeeperMm + 5);
      if (early == FootprintSweep::kNever) {
        EXPECT_EQ(got, FootprintSweep::kNever) << "trial " << trial;
      }
      if (got != FootprintSweep::kNever) {
        EXPECT_GE(got, early - 1e-9) << "trial " << trial;
      }
      if (late != FootprintSweep::kNever) {
        EXPECT_NE(got, FootprintSweep::kNever) << "trial " << trial;
        EXPECT_LE(got, late + cfg.step_s + 1e-3) << "trial " << trial;
      }
      continue;
    }
    if (want == FootprintSweep::kNever) {
      // A graze the 50 ms steps step over is allowed only within a millimetre or two; a
      // reported contact the reference does not find is not.
      EXPECT_EQ(got, FootprintSweep::kNever) << "trial " << trial;
    } else if (got == FootprintSweep::kNever) {
      // Stepped over: the reference contact must be a graze (shrink the footprint by 5 mm
      // and it goes away).
      EXPECT_EQ(reference_contact(pts, mo, 195 + grow, 170 + grow), FootprintSweep::kNever)
          << "trial " << trial;
    } else {
      EXPECT_GE(got, want - 1e-9) << "trial " << trial;
      EXPECT_LE(got, want + cfg.step_s + 1e-3) << "trial " << trial;
    }
  }
  EXPECT_GT(with_touching, 20);
  EXPECT_GT(contacts, 30);
  EXPECT_GT(clear, 30);
  EXPECT_EQ(compared, 200);
}

TEST(FootprintSweep, ATurnOnTheSpotSwingsARearCornerIntoACellBesideIt) {
  SweepMap m;
  m.occupy(-175, -225);  // beside the right flank, near the rear: not touching yet
  FootprintSweep sweep(SweepConfig{});
  sweep.gather(&m.map, Pose{0, 0, 0}, 1000);
  ASSERT_EQ(sweep.points(), 1u);
  EXPECT_NE(sweep.first_contact_s({0, 1.0, 0.1, 1000, 0.5}), FootprintSweep::kNever)
      << "counter-clockwise, the rear right corner swings into it";
  EXPECT_EQ(sweep.first_contact_s({0, -1.0, 0.1, 1000, 0.5}), FootprintSweep::kNever)
      << "clockwise it swings away";
  EXPECT_EQ(sweep.first_contact_s({400, 0, 0.1, 1000, 0.25}), FootprintSweep::kNever)
      << "straight ahead passes it";
}

TEST(FootprintSweep, AnUnseenCellBesideAnOccupiedOneIsTheObstaclesHiddenBody) {
  // A box's face seen at (-175, -275), out of the rear right corner's reach (326 mm from
  // the centre; the grown corner reaches 315 mm); the cell between it and the flank unseen,
  // as the camera leaves the part of a box behind its face. Issue 8's trials (seed 7 trial
  // 13, seed 11 trial 6): a corner turned into such a hidden part. It counts as the
  // obstacle; an unseen cell with nothing occupied beside it does not (unknown is
  // traversable, inflation.hpp).
  const FootprintSweep::Motion ccw{0, 1.0, 0.1, 1000, 0.5};
  FootprintSweep sweep(SweepConfig{});
  SweepMap m;
  m.occupy(-175, -275);
  sweep.gather(&m.map, Pose{0, 0, 0}, 1000);
  ASSERT_EQ(sweep.points(), 1u);
  EXPECT_EQ(sweep.first_contact_s(ccw), FootprintSweep::kNever) << "the face: out of reach";
  m.set(-175, -225, -1);
  sweep.gather(&m.map, Pose{0, 0, 0}, 1000);
  ASSERT_EQ(sweep.points(), 2u);
  EXPECT_NE(sweep.first_contact_s(ccw), FootprintSweep::kNever) << "the body behind it";
  SweepMap lone;
  lone.set(-175, -225, -1);
  sweep.gather(&lone.map, Pose{0, 0, 0}, 1000);
  EXPECT_EQ(sweep.points(), 0u);
}

TEST(FootprintSweep, TheHiddenBodyReachesHiddenBodyCellsIntoUnknownCellsOnly) {
  // A seen cell ahead at (425, 25) and a row of unseen cells behind it, (475..725, 25), in
  // a map seen free elsewhere: the flood takes the first hidden_body_cells of them.
  SweepMap m;
  m.occupy(425, 25);
  for (int k = 1; k <= 6; ++k) m.set(425 + 50 * k, 25, -1);
  for (int depth : {0, 1, 4}) {
    SweepConfig c;
    c.hidden_body_cells = depth;
    FootprintSweep sweep(c);
    sweep.gather(&m.map, Pose{0, 0, 0}, 1000);
    EXPECT_EQ(sweep.points(), 1u + static_cast<std::size_t>(depth)) << "depth " << depth;
  }
  // A cell seen free ends it: the unknown cells past it are other space, not this body.
  m.set(525, 25, 0);
  FootprintSweep sweep(SweepConfig{});
  sweep.gather(&m.map, Pose{0, 0, 0}, 1000);
  EXPECT_EQ(sweep.points(), 2u);
  // Diagonal steps count one each (8-connected): (475, 75) .. (625, 225).
  SweepMap d;
  d.occupy(425, 25);
  for (int k = 1; k <= 6; ++k) d.set(425 + 50 * k, 25 + 50 * k, -1);
  sweep.gather(&d.map, Pose{0, 0, 0}, 1000);
  EXPECT_EQ(sweep.points(), 5u);
}

TEST(FootprintSweep, ATurnIntoAnUnseenFlankOfASeenBoxIsNotClear) {
  // Issue 8, seed 7 trial 13: the robot drove along a low box (207 mm, under the rangers'
  // beams) with the box on its right, out of the camera's view, so only the box's far
  // corner was ever seen occupied; turning right, the front right corner swung into the
  // never-seen flank three to four cells from that corner. Here the box is x 0..300,
  // y -450..-200, seen occupied only at (25, -425), the rest unknown, everything else seen
  // free. The clockwise turn's corner reaches (175, -225) (4 diagonal steps from the seen
  // cell) within 0.2 rad.
  SweepMap m;
  for (double x = 25; x < 300; x += 50) {
    for (double y = -425; y < -200; y += 50) m.set(x, y, -1);
  }
  m.occupy(25, -425);
  const FootprintSweep::Motion clockwise{0, -1.0, 0.1, 1000, 0.5};
  SweepConfig beside;  // the rule before: only the unknown cells next to a seen one
  beside.hidden_body_cells = 1;
  FootprintSweep near_only(beside);
  near_only.gather(&m.map, Pose{0, 0, 0}, 1000);
  EXPECT_EQ(near_only.first_contact_s(clockwise), FootprintSweep::kNever)
      << "one cell deep, the flank is open: the collision";
  FootprintSweep sweep(SweepConfig{});  // 4 cells
  sweep.gather(&m.map, Pose{0, 0, 0}, 1000);
  EXPECT_NE(sweep.first_contact_s(clockwise), FootprintSweep::kNever);
  EXPECT_EQ(sweep.first_contact_s({300, 0, 0.1, 1000, 0.25}), FootprintSweep::kNever)
      << "driving straight on passes the flank";
}

TEST(FootprintSweep, ACellTouchingTheFootprintAlreadyMayStayButNotGetDeeper) {
  SweepMap m;
  m.occupy(210, 0);  // centre (225, 25): within half a cell + margin of the front edge
  FootprintSweep sweep(SweepConfig{});
  sweep.gather(&m.map, Pose{0, 0, 0}, 1000);
  EXPECT_EQ(sweep.points(), 0u);
  EXPECT_EQ(sweep.touching(), 1u);
  EXPECT_NE(sweep.first_contact_s({100, 0, 0.1, 1000, 0.25}), FootprintSweep::kNever)
      << "driving into it";
  EXPECT_EQ(sweep.first_contact_s({-100, 0, 0.1, 1000, 0.25}), FootprintSweep::kNever)
      << "backing away";
  EXPECT_NE(sweep.first_contact_s({0, 1.0, 0.1, 1000, 0.5}), FootprintSweep::kNever)
      << "turning on the spot brings a front corner round onto it";
  // Beside the right flank, at the front: turning left takes the flank away from it.
  SweepMap side;
  side.occupy(160, -200);  // centre (175, -175): 35 mm inside the grown right edge
  sweep.gather(&side.map, Pose{0, 0, 0}, 1000);
  ASSERT_EQ(sweep.touching(), 1u);
  EXPECT_NE(sweep.first_contact_s({0, -1.0, 0.1, 1000, 0.5}), FootprintSweep::kNever)
      << "clockwise the front right corner swings into it";
  EXPECT_EQ(sweep.first_contact_s({200, 0, 0.1, 1000, 0.25}), FootprintSweep::kNever)
      << "straight on slides along it, no deeper";
  sweep.gather(nullptr, Pose{0, 0, 0}, 1000);
  EXPECT_EQ(sweep.points(), 0u);
  EXPECT_EQ(sweep.touching(), 0u);
}

TEST(FootprintSweep, TheRobotFrameFollowsThePose) {
  SweepMap m;
  m.occupy(0, 350);  // 350 mm to the world's +y
  FootprintSweep sweep(SweepConfig{});
  // Facing +y the cell is ahead: from 500 mm/s, 50 mm of latency and 125 mm of braking
  // take the grown front edge (235 mm) past the cell's centre at 375 mm.
  sweep.gather(&m.map, Pose{0, 0, 1.5707963}, 1000);
  EXPECT_NE(sweep.first_contact_s({500, 0, 0.1, 1000, 0.25}), FootprintSweep::kNever);
  sweep.gather(&m.map, Pose{0, 0, 0}, 1000);  // facing +x: the cell is beside it
  EXPECT_EQ(sweep.first_contact_s({500, 0, 0.1, 1000, 0.25}), FootprintSweep::kNever);
}

TEST(FootprintSweep, ABadConfigIsRefused) {
  SweepConfig c;
  c.half_width_mm = 0;
  EXPECT_THROW(FootprintSweep{c}, std::invalid_argument);
}

TEST(FootprintSweep, GatherAndTestWithoutAllocating) {
  SweepMap m;
  for (int k = 0; k < 30; ++k) m.occupy(-900 + 60 * k, 400);
  for (int k = 0; k < 30; ++k) m.set(-900 + 60 * k, 450, -1);  // the hidden bodies' flood
  FootprintSweep sweep(SweepConfig{});
  test::expect_no_allocations(
      [&] {
        for (int i = 0; i < test::steady_state_frames(1000); ++i) {
          sweep.gather(&m.map, Pose{0, 0, 0.001 * i}, 1000);
          (void)sweep.first_contact_s({300, 0.5, 0.1, 1000, 0.25});
        }
      },
      "gather + first_contact_s");
}

}  // namespace
}  // namespace ge::nav
