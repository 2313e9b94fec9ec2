// The simulator's renderer (hal/sim/renderer.hpp): one frame of the default world with
// YUYV, labels and depth, on one core. Issue 3 asks for >= 200 frames/s at 320x240, so
// that trials are fast; the median is in the closing note. Also 640x480 (the demo robot's
// capture size) and a room full of chairs (many thin primitives).

#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "hal/sim/camera_model.hpp"
#include "hal/sim/random_world.hpp"
#include "hal/sim/renderer.hpp"
#include "hal/sim/scene.hpp"
#include "hal/sim/world_file.hpp"

namespace {

namespace sim = ge::hal::sim;

void render_world(benchmark::State& state, const sim::World& world) {
  const auto w = static_cast<std::uint32_t>(state.range(0));
  const auto h = static_cast<std::uint32_t>(state.range(1));
  sim::CameraModel cam = sim::pinhole_for_fov(w, h, 60.0);
  cam.height_mm = 300;
  cam.pitch_deg = 20;
  const sim::Scene scene(world);
  sim::Renderer renderer(cam, scene, world.seed, world.camera);
  std::vector<std::uint8_t> yuyv(static_cast<std::size_t>(w) * h * 2),
      labels(static_cast<std::size_t>(w) * h);
  std::vector<std::uint16_t> depth(static_cast<std::size_t>(w) * h);
  std::uint64_t frame = 0;
  for (auto _ : state) {
    // Drive forward a little each frame, so culling and textures see changing views.
    const double x = world.start.x_mm + static_cast<double>(frame % 200) * 10.0;
    const sim::CameraPose pose =
        sim::camera_pose(cam, x, world.start.y_mm, world.start.yaw_deg * 0.0174533);
    const sim::RenderStats s =
        renderer.render(scene, pose, {}, 0.0f, frame++, {yuyv, labels, depth});
    benchmark::DoNotOptimize(s);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_SimRender_DefaultWorld(benchmark::State& state) {
  const sim::BaseModel robot;
  render_world(state, sim::default_world(robot));
}

void BM_SimRender_RandomRoom(benchmark::State& state) {
  const sim::BaseModel robot;
  render_world(state, sim::random_world(7, 3, robot));
}

}  // namespace

BENCHMARK(BM_SimRender_DefaultWorld)
    ->Args({320, 240})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_SimRender_RandomRoom)
    ->Args({320, 240})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

BENCHMARK_MAIN();
