// The contact queries of the engine on FCL and Bullet, on the same meshes and points:
//   probe       one full BVH query per point (the engine's fallback when a list overflows)
//   candidates  find_candidates(2 support) then probe_candidates(support), or probe(support)
//               when more than TriangleCandidates::kCapacity triangles were found: what the
//               engine does for a particle whose triangle list is rebuilt
//   sweep       first_crossing of a step of up to dx/2 from each point (the swept test of open
//               surfaces when a particle's cached triangles do not cover its step)
//   build       making the backend (pseudo-normals and BVH)
// Query points lie near the surface, from 1 support behind it to 1.5 supports in front, with
// the support of the default scene (2h = 2 * 1.3 * 3.3e-4 m). One thread.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <iterator>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "collision/contact.h"
#include "collision/triangle_mesh.h"

namespace {

using namespace droplet::collision;

constexpr double kSupport = 2 * 1.3 * 3.3e-4;  // m
constexpr int kPoints = 4096;

using Factory = std::unique_ptr<ContactBackend> (*)(std::vector<TriangleMesh>);

struct MeshCase {
  const char* name;
  TriangleMesh (*make)();
};

// A plate as the default scene makes it (8 x 8 cells, 128 triangles); spheres of 10 mm radius
// with 20480 and 327680 triangles (edges about 0.38 mm and 0.09 mm); the committed CAD part
// (3376 triangles, in mm) and grooved plate (1020); the plate cut finer, 968 to 500000
// triangles (500 x 500 cells of 0.16 x 0.06 mm is finer than the support), so more of them come
// within reach of a point; and plates of 2 mm cells growing in area, 968 to 500000 triangles
// (docs/performance.md).
TriangleMesh committed(const char* file) {
  MeshImportOptions mm;
  mm.scale = 0.001;
  return load_mesh(std::string(DROPLET_SOURCE_DIR) + "/meshes/" + file, mm);
}

const MeshCase kMeshes[] = {
    {"plane128", [] { return make_slope_plate(30, 0.08, 0.03, Vec3::Zero(), 8); }},
    {"sphere20k", [] { return make_icosphere(0.01, 5, Vec3::Zero()); }},
    {"sphere320k", [] { return make_icosphere(0.01, 7, Vec3::Zero()); }},
    {"cad_part", [] { return committed("cad_part.stl"); }},
    {"grooved", [] { return committed("grooved_plate.obj"); }},
    {"plane1k", [] { return make_slope_plate(30, 0.08, 0.03, Vec3::Zero(), 22); }},
    {"plane10k", [] { return make_slope_plate(30, 0.08, 0.03, Vec3::Zero(), 71); }},
    {"plane100k", [] { return make_slope_plate(30, 0.08, 0.03, Vec3::Zero(), 224); }},
    {"plane500k", [] { return make_slope_plate(30, 0.08, 0.03, Vec3::Zero(), 500); }},
    // Square plates of 2 mm cells, growing in area: the triangles near a point stay the same,
    // only the tree gets deeper (the log of the triangle count).
    {"tiles1k", [] { return make_slope_plate(30, 22 * 2e-3, 22 * 2e-3, Vec3::Zero(), 22); }},
    {"tiles10k", [] { return make_slope_plate(30, 71 * 2e-3, 71 * 2e-3, Vec3::Zero(), 71); }},
    {"tiles100k", [] { return make_slope_plate(30, 224 * 2e-3, 224 * 2e-3, Vec3::Zero(), 224); }},
    {"tiles500k", [] { return make_slope_plate(30, 500 * 2e-3, 500 * 2e-3, Vec3::Zero(), 500); }},
};
constexpr int kPlane500k = 8;

const TriangleMesh& mesh(int m) {
  static std::map<int, TriangleMesh> cache;
  auto it = cache.find(m);
  if (it == cache.end()) it = cache.emplace(m, kMeshes[m].make()).first;
  return it->second;
}

const std::vector<Vec3>& points(int m) {
  static std::map<int, std::vector<Vec3>> cache;
  auto it = cache.find(m);
  if (it != cache.end()) return it->second;
  const TriangleMesh& mm = mesh(m);
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> pts;
  for (int i = 0; i < kPoints; ++i) {
    const int t = int(u(rng) * double(mm.triangles.size())) % int(mm.triangles.size());
    const Eigen::Vector3i& f = mm.triangles[t];
    double b1 = u(rng), b2 = u(rng);
    if (b1 + b2 > 1) b1 = 1 - b1, b2 = 1 - b2;
    const Vec3 a = mm.vertices[f[0]], ab = mm.vertices[f[1]] - a, ac = mm.vertices[f[2]] - a;
    const Vec3 normal = ab.cross(ac).normalized();
    pts.push_back(a + b1 * ab + b2 * ac + kSupport * (2.5 * u(rng) - 1) * normal);
  }
  return cache.emplace(m, std::move(pts)).first->second;
}

// Backends are built once per (factory, mesh), outside the timed loops.
const ContactBackend& backend(Factory make, int m) {
  static std::map<std::pair<Factory, int>, std::unique_ptr<ContactBackend>> cache;
  auto& b = cache[{make, m}];
  if (!b) b = make({mesh(m)});
  return *b;
}

void BM_Probe(benchmark::State& state, Factory make, int m) {
  const ContactBackend& b = backend(make, m);
  const std::vector<Vec3>& pts = points(m);
  std::int64_t hits = 0;
  for (auto _ : state) {
    for (const Vec3& p : pts) {
      const SurfaceProbe probe = b.probe(p, kSupport);
      benchmark::DoNotOptimize(probe);
      hits += probe.surface >= 0;
    }
  }
  const double queries = double(state.iterations()) * double(pts.size());
  state.SetItemsProcessed(std::int64_t(queries));
  state.counters["hit"] = double(hits) / queries;
  state.counters["triangles"] = double(mesh(m).triangles.size());
}

void BM_Candidates(benchmark::State& state, Factory make, int m) {
  const ContactBackend& b = backend(make, m);
  const std::vector<Vec3>& pts = points(m);
  std::int64_t overflowed = 0, listed = 0;
  TriangleCandidates c;
  for (auto _ : state) {
    for (const Vec3& p : pts) {
      b.find_candidates(p, 2 * kSupport, c);
      const SurfaceProbe probe =
          c.count < 0 ? b.probe(p, kSupport) : b.probe_candidates(p, kSupport, c);
      benchmark::DoNotOptimize(probe);
      overflowed += c.count < 0;
      listed += c.count < 0 ? 0 : c.count;
    }
  }
  const double queries = double(state.iterations()) * double(pts.size());
  state.SetItemsProcessed(std::int64_t(queries));
  state.counters["overflow"] = double(overflowed) / queries;
  state.counters["listed"] =
      overflowed == std::int64_t(queries) ? 0.0 : double(listed) / (queries - double(overflowed));
  state.counters["triangles"] = double(mesh(m).triangles.size());
}

void BM_Sweep(benchmark::State& state, Factory make, int m) {
  const ContactBackend& b = backend(make, m);
  const std::vector<Vec3>& pts = points(m);
  std::mt19937 rng(99);
  std::normal_distribution<double> gauss;
  std::vector<Vec3> ends;
  for (const Vec3& p : pts)
    ends.push_back(p + 0.25 * kSupport * Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized());
  std::int64_t crossed = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const SegmentCrossing c = b.first_crossing(pts[i], ends[i]);
      benchmark::DoNotOptimize(c);
      crossed += c.surface >= 0;
    }
  }
  const double queries = double(state.iterations()) * double(pts.size());
  state.SetItemsProcessed(std::int64_t(queries));
  state.counters["crossed"] = double(crossed) / queries;
}

void BM_Build(benchmark::State& state, Factory make, int m) {
  const TriangleMesh& mm = mesh(m);
  for (auto _ : state) {
    auto b = make({mm});
    benchmark::DoNotOptimize(b.get());
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(mm.triangles.size()));
}

const int kRegistered = [] {
  const std::pair<const char*, Factory> backends[] = {{"fcl", &make_fcl_backend},
                                                      {"bullet", &make_bullet_backend}};
  for (int m = 0; m < int(std::size(kMeshes)); ++m)
    for (const auto& [name, make] : backends) {
      const std::string suffix = std::string("/") + name + "/" + kMeshes[m].name;
      benchmark::RegisterBenchmark(("probe" + suffix).c_str(), BM_Probe, make, m)
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("candidates" + suffix).c_str(), BM_Candidates, make, m)
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("sweep" + suffix).c_str(), BM_Sweep, make, m)
          ->Unit(benchmark::kMicrosecond);
    }
  for (const int m : {2, kPlane500k})
    for (const auto& [name, make] : backends)
      benchmark::RegisterBenchmark((std::string("build/") + name + "/" + kMeshes[m].name).c_str(),
                                   BM_Build, make, m)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(2);
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
