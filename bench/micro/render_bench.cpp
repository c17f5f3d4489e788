// Offscreen rendering cost: one 640 x 480 top frame of the 30-obstacle demo scene (2x supersampled,
// i.e. 1280 x 960 drawn and box-filtered), and the polytope vertex enumeration it uses.
#include <benchmark/benchmark.h>

// Only when spot_render is built (SPOT_BUILD_RENDER=ON): its headers are on the path then.
#if __has_include("spot/render/renderer.hpp")

#include <cmath>

#include "spot/render/demo_scene.hpp"
#include "spot/render/polytope_mesh.hpp"
#include "spot/render/renderer.hpp"

namespace {

void BM_RenderTopFrame30Obstacles(benchmark::State& state) {
  const spot::render::Scene scene = spot::render::MakeDemoScene(30, 1);
  spot::render::RenderOptions options;  // 640 x 480, supersample 2
  spot::render::Renderer renderer;
  spot::render::Image img;
  for (auto _ : state) {
    renderer.render(scene, spot::render::View::kTop, options, &img);
    benchmark::DoNotOptimize(img.rgba.data());
  }
}
BENCHMARK(BM_RenderTopFrame30Obstacles)->Unit(benchmark::kMillisecond);

void BM_RenderChaseFrame30Obstacles(benchmark::State& state) {
  const spot::render::Scene scene = spot::render::MakeDemoScene(30, 1);
  spot::render::RenderOptions options;
  spot::render::Renderer renderer;
  spot::render::Image img;
  for (auto _ : state) {
    renderer.render(scene, spot::render::View::kChase, options, &img);
    benchmark::DoNotOptimize(img.rgba.data());
  }
}
BENCHMARK(BM_RenderChaseFrame30Obstacles)->Unit(benchmark::kMillisecond);

void BM_PolytopeMesh(benchmark::State& state) {
  // A 6-face box plus n extra tangent-ish faces.
  spot::Aabb box;
  box.lo = spot::Vec3(-1, -1, -1);
  box.hi = spot::Vec3(1, 1, 1);
  spot::HPolytope p = spot::HPolytope::FromAabb(box);
  const int extra = static_cast<int>(state.range(0));
  for (int i = 0; i < extra; ++i) {
    const double a = 2.0 * 3.14159265358979 * i / extra;
    p.add_halfspace(spot::Vec3(std::cos(a), std::sin(a), 0.3), 1.0);
  }
  for (auto _ : state) {
    const spot::render::PolytopeMesh m = spot::render::BuildPolytopeMesh(p);
    benchmark::DoNotOptimize(m.faces.size());
  }
}
BENCHMARK(BM_PolytopeMesh)->Arg(10)->Arg(30)->Unit(benchmark::kMicrosecond);

}  // namespace

#endif  // spot/render available
