#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "collision/contact.h"
#include "collision/nearest_triangle.h"
#include "collision/triangle_mesh.h"

namespace droplet::collision {
namespace {

constexpr double kPi = std::numbers::pi;

double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

Vec3 random_direction(std::mt19937& rng) {
  std::normal_distribution<double> gauss;
  return Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
}

TriangleMesh flipped(TriangleMesh mesh) {
  for (Eigen::Vector3i& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

// Axis-aligned cube of half-size h about the origin, outward counter-clockwise faces.
TriangleMesh make_cube(double h) {
  TriangleMesh cube;
  cube.name = "cube";
  for (int i = 0; i < 8; ++i)
    cube.vertices.emplace_back(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h);
  cube.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                    {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return cube;
}

// Regular tetrahedron about the origin: its dihedral angle (70.5 degrees) is sharp enough that
// a face normal alone gives the wrong sign next to its edges and vertices.
TriangleMesh make_tetrahedron(double size) {
  TriangleMesh tet;
  tet.name = "tetrahedron";
  tet.vertices = {size * Vec3(1, 1, 1), size * Vec3(1, -1, -1), size * Vec3(-1, 1, -1),
                  size * Vec3(-1, -1, 1)};
  tet.triangles = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  return tet;
}

Vec3 face_normal(const TriangleMesh& m, int t) {
  const Eigen::Vector3i& f = m.triangles[t];
  return (m.vertices[f[1]] - m.vertices[f[0]])
      .cross(m.vertices[f[2]] - m.vertices[f[0]])
      .normalized();
}

double signed_volume(const TriangleMesh& m) {
  double v = 0;
  for (const Eigen::Vector3i& f : m.triangles)
    v += m.vertices[f[0]].dot(m.vertices[f[1]].cross(m.vertices[f[2]])) / 6;
  return v;
}

// ---------------------------------------------------------------------------------------------
// Mesh builders

TEST(CollisionMesh, SlopePlateGeometry) {
  const double a = 30 * kPi / 180;
  const Vec3 centre(0.1, -0.2, 0.3);
  const TriangleMesh plate = make_slope_plate(30, 0.2, 0.1, centre, 5);
  EXPECT_EQ(plate.vertices.size(), 36u);
  EXPECT_EQ(plate.triangles.size(), 50u);
  const Vec3 normal(std::sin(a), 0, std::cos(a));
  for (int t = 0; t < int(plate.triangles.size()); ++t)
    EXPECT_LT((face_normal(plate, t) - normal).norm(), 1e-12);
  for (const Vec3& v : plate.vertices) EXPECT_NEAR((v - centre).dot(normal), 0, 1e-15);
  // Descends towards +x: the down-slope end is lower by length * sin(a).
  EXPECT_NEAR(plate.bounds_max().z() - plate.bounds_min().z(), 0.2 * std::sin(a), 1e-15);
  EXPECT_NEAR(plate.bounds_max().x() - plate.bounds_min().x(), 0.2 * std::cos(a), 1e-15);
  EXPECT_NEAR(plate.bounds_max().y() - plate.bounds_min().y(), 0.1, 1e-15);
  const auto lowest = std::min_element(plate.vertices.begin(), plate.vertices.end(),
                                       [](const Vec3& p, const Vec3& q) { return p.z() < q.z(); });
  EXPECT_GT(lowest->x(), centre.x());
  EXPECT_EQ(make_slope_plate(0, 1, 1, Vec3::Zero()).triangles.size(), 2u);
}

TEST(CollisionMesh, IcosphereGeometry) {
  const double r = 1e-3;
  const Vec3 centre(0.01, 0.02, -0.03);
  const TriangleMesh sphere = make_icosphere(r, 3, centre);
  EXPECT_EQ(sphere.triangles.size(), 20u * 64);
  EXPECT_EQ(sphere.vertices.size(), 10u * 64 + 2);
  for (const Vec3& v : sphere.vertices) EXPECT_NEAR((v - centre).norm(), r, 1e-15);
  for (int t = 0; t < int(sphere.triangles.size()); ++t)
    EXPECT_GT(face_normal(sphere, t).dot(sphere.vertices[sphere.triangles[t][0]] - centre), 0);
  EXPECT_NEAR((sphere.bounds_max() - centre).norm(), std::sqrt(3.0) * r, 1e-5 * r);
}

TEST(CollisionMesh, TestMeshesAreOutward) {
  EXPECT_NEAR(signed_volume(make_cube(0.5)), 1.0, 1e-15);
  EXPECT_GT(signed_volume(make_tetrahedron(1)), 0);
}

TEST(CollisionTransform, ScaleRotateTranslate) {
  TriangleMesh m;
  m.vertices = {Vec3(1, 0, 0), Vec3(0, 0, 1)};
  transform_mesh(m, 2, Vec3(0, 0, 90), Vec3(10, 20, 30));
  EXPECT_LT((m.vertices[0] - Vec3(10, 22, 30)).norm(), 1e-12);
  EXPECT_LT((m.vertices[1] - Vec3(10, 20, 32)).norm(), 1e-12);
}

TEST(CollisionTransform, NegativeScaleKeepsTheFrontSide) {
  TriangleMesh cube = make_cube(0.5);
  transform_mesh(cube, -2, Vec3::Zero(), Vec3::Zero());
  EXPECT_NEAR(signed_volume(cube), 8.0, 1e-12);
  EXPECT_NEAR(make_fcl_backend({cube})->probe(Vec3(0, 0, 1.5), 1).signed_distance, 0.5, 1e-12);
}

TEST(CollisionTransform, IntrinsicXThenYThenZ) {
  // Intrinsic x-y'-z'' is Rx * Ry * Rz; the extrinsic order would send (0, 0, 1) to (0, -1, 0).
  TriangleMesh m;
  m.vertices = {Vec3(0, 0, 1)};
  transform_mesh(m, 1, Vec3(90, 90, 0), Vec3::Zero());
  EXPECT_LT((m.vertices[0] - Vec3(1, 0, 0)).norm(), 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Plane

class CollisionPlane : public testing::TestWithParam<double> {};

TEST_P(CollisionPlane, MatchesAnalyticPlane) {
  const double slope = GetParam(), a = slope * kPi / 180;
  const double length = 0.2, width = 0.1, range = 2e-3;
  const Vec3 centre(0.05, -0.02, 0.01);
  const auto backend = make_fcl_backend({make_slope_plate(slope, length, width, centre, 4)});
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix();
  const Vec3 normal(std::sin(a), 0, std::cos(a));

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<Vec3> spots;  // plate coordinates, including cell vertices and edges
  for (int i = 0; i < 40; ++i) spots.emplace_back(0.9 * length * u(rng), 0.9 * width * u(rng), 0);
  spots.emplace_back(0, 0, 0);                   // a vertex shared by six triangles
  spots.emplace_back(length / 8, width / 4, 0);  // on a diagonal edge
  spots.emplace_back(length / 8, 0, 0);          // on a cell edge

  for (const Vec3& spot : spots) {
    for (double h : {1.5e-3, 1e-6, 0.0, -1e-6, -1e-3}) {
      const Vec3 p = centre + tilt * (spot + Vec3(0, 0, h));
      const SurfaceProbe probe = backend->probe(p, range);
      ASSERT_EQ(probe.surface, 0) << "h = " << h;
      const double analytic = (p - centre).dot(normal);
      // Relative to the range: the points themselves carry round-off of their coordinates.
      EXPECT_NEAR(probe.signed_distance, analytic, 1e-12 * range) << "h = " << h;
      EXPECT_LT((probe.normal - normal).norm(), 1e-9) << "h = " << h;
    }
    EXPECT_EQ(backend->probe(centre + tilt * (spot + Vec3(0, 0, 2.5e-3)), range).surface, -1);
    EXPECT_EQ(backend->probe(centre + tilt * (spot - Vec3(0, 0, 2.5e-3)), range).surface, -1);
  }
}

TEST_P(CollisionPlane, BeyondTheEdgeMeasuresToTheBoundary) {
  const double a = GetParam() * kPi / 180;
  const double length = 0.2, width = 0.1, range = 2e-3;
  const Vec3 centre(0.05, -0.02, 0.01);
  const auto backend = make_fcl_backend({make_slope_plate(GetParam(), length, width, centre, 4)});
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix();

  struct Case {
    Vec3 spot;     // plate coordinates of the probe
    Vec3 nearest;  // plate coordinates of the closest boundary point
  };
  const double x = length / 2, y = width / 2;
  const std::vector<Case> cases = {
      {{x + 3e-4, 0.01, 4e-4}, {x, 0.01, 0}},        // past the down-slope edge, above
      {{x + 3e-4, 0.01, -4e-4}, {x, 0.01, 0}},       // past it, below
      {{-x - 5e-4, -0.02, 1e-4}, {-x, -0.02, 0}},    // past the up-slope edge
      {{0.03, y + 1e-3, -2e-4}, {0.03, y, 0}},       // past a side edge, below
      {{x + 3e-4, y + 4e-4, 5e-4}, {x, y, 0}},       // past a corner, above
      {{-x - 3e-4, -y - 4e-4, -5e-4}, {-x, -y, 0}},  // past a corner, below
  };
  for (const Case& c : cases) {
    const Vec3 p = centre + tilt * c.spot;
    const Vec3 q = centre + tilt * c.nearest;
    const SurfaceProbe probe = backend->probe(p, range);
    ASSERT_EQ(probe.surface, 0);
    const double side = c.spot.z() < 0 ? -1 : 1;
    EXPECT_NEAR(probe.signed_distance, side * (p - q).norm(), 1e-12 * (p - q).norm());
    EXPECT_LT((probe.normal - side * (p - q).normalized()).norm(), 1e-9);
  }
  EXPECT_EQ(backend->probe(centre + tilt * Vec3(x + 2.1e-3, 0, 0), range).surface, -1);
}

INSTANTIATE_TEST_SUITE_P(Slopes, CollisionPlane, testing::Values(0.0, 30.0));

// ---------------------------------------------------------------------------------------------
// Sphere

struct FacetError {
  double depth;  // max distance between the sphere and the faceted mesh (m)
  double theta;  // max angle between a face normal and the radius to a point of that face
};

// The mesh lies between the sphere and the ball of its smallest face-plane distance.
FacetError facet_error(const TriangleMesh& m, const Vec3& centre, double radius) {
  FacetError e{0, 0};
  for (int t = 0; t < int(m.triangles.size()); ++t) {
    const double plane = face_normal(m, t).dot(m.vertices[m.triangles[t][0]] - centre);
    e.depth = std::max(e.depth, radius - plane);
    e.theta = std::max(e.theta, std::acos(plane / radius));
  }
  return e;
}

TEST(CollisionSphere, MatchesSphereWithinFacetError) {
  const double r = 1e-3, range = 0.6e-3;
  const Vec3 centre(0.01, -0.004, 0.002);
  const TriangleMesh mesh = make_icosphere(r, 4, centre);
  const FacetError err = facet_error(mesh, centre, r);
  ASSERT_LT(err.depth, 2e-3 * r);
  ASSERT_LT(err.theta, 4 * kPi / 180);
  const auto backend = make_fcl_backend({mesh});

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> radius(0.5 * r, 1.5 * r);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 dir = random_direction(rng);
    const double rp = radius(rng);
    const SurfaceProbe probe = backend->probe(centre + rp * dir, range);
    ASSERT_EQ(probe.surface, 0) << "r = " << rp;
    // Signed distance only shrinks as a body grows: ball(R - depth) <= mesh <= ball(R).
    EXPECT_GE(probe.signed_distance, rp - r - 1e-15);
    EXPECT_LE(probe.signed_distance, rp - r + err.depth + 1e-15);
    if (rp < r - err.depth) {
      EXPECT_LT(probe.signed_distance, 0);
    }
    if (rp > r) {
      EXPECT_GT(probe.signed_distance, 0);
    }
    // Outside, moving along the normal keeps the angle to the radius below theta; inside it
    // grows as the point nears the centre (the offset across the radius stays below R sin theta).
    const double tolerance =
        rp >= r ? err.theta : std::asin(std::min(1.0, r * std::sin(err.theta) / rp));
    EXPECT_LE(angle_between(probe.normal, dir), tolerance + 1e-9) << "r = " << rp;
    EXPECT_NEAR(probe.normal.norm(), 1, 1e-12);
  }
}

TEST(CollisionSphere, SignAtVerticesAndEdges) {
  const double r = 1e-3, eps = 1e-6, range = 1e-4;
  const Vec3 centre(0.01, -0.004, 0.002);
  const TriangleMesh mesh = make_icosphere(r, 4, centre);
  const auto outward = make_fcl_backend({mesh});
  const auto inward = make_fcl_backend({flipped(mesh)});  // front side is the inside
  std::vector<Vec3> features = mesh.vertices;
  for (const Eigen::Vector3i& t : mesh.triangles)
    features.push_back((mesh.vertices[t[0]] + mesh.vertices[t[1]]) / 2);
  for (const Vec3& f : features) {
    const Vec3 radial = (f - centre).normalized();
    const SurfaceProbe out = outward->probe(f + eps * radial, range);
    const SurfaceProbe in = outward->probe(f - eps * radial, range);
    EXPECT_NEAR(out.signed_distance, eps, 1e-3 * eps);  // the feature itself is nearest
    EXPECT_LT(in.signed_distance, 0);
    EXPECT_LT(angle_between(out.normal, radial), 3 * kPi / 180);
    EXPECT_NEAR(inward->probe(f + eps * radial, range).signed_distance, -out.signed_distance,
                1e-15);
    EXPECT_GT(inward->probe(f - eps * radial, range).signed_distance, 0);
    // Normals point to the front side, which for the flipped mesh is towards the centre.
    EXPECT_LT((inward->probe(f + eps * radial, range).normal + out.normal).norm(), 1e-9);
  }
}

// ---------------------------------------------------------------------------------------------
// Closed polyhedra with sharp features

// Exact signed distance and its gradient for the cube [-h, h]^3.
std::pair<double, Vec3> box_distance(const Vec3& p, double h) {
  const Vec3 q = p.cwiseAbs() - Vec3::Constant(h);
  const Vec3 sign = p.unaryExpr([](double v) { return v < 0 ? -1.0 : 1.0; });
  if ((q.array() > 0).any()) {
    const Vec3 outside = q.cwiseMax(0.0);
    return {outside.norm(), sign.cwiseProduct(outside).normalized()};
  }
  Eigen::Index axis;
  const double d = q.maxCoeff(&axis);
  return {d, sign[axis] * Vec3::Unit(axis)};
}

TEST(CollisionCube, MatchesExactBoxDistance) {
  const double h = 0.5, range = 0.4;
  const auto backend = make_fcl_backend({make_cube(h)});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.85, 0.85);
  int outside_at_edge_or_corner = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const auto [d, gradient] = box_distance(p, h);
    const SurfaceProbe probe = backend->probe(p, range);
    if (std::abs(d) > range) {
      EXPECT_EQ(probe.surface, -1);
      continue;
    }
    ASSERT_EQ(probe.surface, 0);
    EXPECT_NEAR(probe.signed_distance, d, 1e-14);
    // Inside, equidistant faces make the gradient ambiguous; only check where it is not.
    Vec3 q = p.cwiseAbs() - Vec3::Constant(h);
    std::sort(q.data(), q.data() + 3);
    if (d > 0 || q[2] - q[1] > 1e-9) {
      EXPECT_LT((probe.normal - gradient).norm(), 1e-9) << p.transpose();
    }
    if (d > 0 && ((p.cwiseAbs().array() > h).count() >= 2)) ++outside_at_edge_or_corner;
  }
  EXPECT_GT(outside_at_edge_or_corner, 100);
}

TEST(CollisionTetrahedron, SignNextToSharpEdgesAndVertices) {
  const TriangleMesh tet = make_tetrahedron(1.0);
  const auto backend = make_fcl_backend({tet});
  const double eps = 1e-3, range = 0.1;
  for (int t = 0; t < 4; ++t) {
    const Eigen::Vector3i& f = tet.triangles[t];
    const Vec3 n = face_normal(tet, t);
    for (int k = 0; k < 3; ++k) {
      const Vec3& a = tet.vertices[f[k]];
      const Vec3& b = tet.vertices[f[(k + 1) % 3]];
      // Just outside the edge, leaning towards this face's normal: the other face's normal
      // would call it inside.
      const Vec3 towards_centre = -((a + b) / 2).normalized();
      const Vec3 edge_point = (a + b) / 2 + eps * (n - 0.05 * towards_centre).normalized();
      const SurfaceProbe at_edge = backend->probe(edge_point, range);
      ASSERT_EQ(at_edge.surface, 0);
      EXPECT_NEAR(at_edge.signed_distance, eps, 1e-12);
      EXPECT_NEAR(backend->probe(a + eps * n, range).signed_distance, eps, 1e-12);  // at a vertex
      EXPECT_LT(backend->probe(0.999 * a, range).signed_distance, 0);
      EXPECT_LT(backend->probe(0.999 * (a + b) / 2, range).signed_distance, 0);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Several surfaces

TEST(CollisionSurfaces, NearestSurfaceIsReported) {
  const double range = 5e-3;
  std::vector<TriangleMesh> surfaces = {
      make_slope_plate(0, 0.1, 0.1, Vec3(0, 0, 0), 2),
      make_slope_plate(0, 0.1, 0.1, Vec3(0, 0, 4e-3), 2),
      make_icosphere(1e-3, 2, Vec3(0.02, 0, 2e-3)),
  };
  surfaces[1] = flipped(surfaces[1]);  // a ceiling faces down
  const auto backend = make_fcl_backend(surfaces);
  EXPECT_EQ(backend->surface_count(), 3u);

  SurfaceProbe p = backend->probe(Vec3(0, 0, 1e-3), range);
  EXPECT_EQ(p.surface, 0);
  EXPECT_NEAR(p.signed_distance, 1e-3, 1e-15);
  p = backend->probe(Vec3(0, 0, 3e-3), range);
  EXPECT_EQ(p.surface, 1);
  EXPECT_NEAR(p.signed_distance, 1e-3, 1e-15);
  EXPECT_LT((p.normal - Vec3(0, 0, -1)).norm(), 1e-12);
  p = backend->probe(Vec3(0.02, 0, 1.2e-3), range);
  EXPECT_EQ(p.surface, 2);
  EXPECT_LT(p.signed_distance, 0);
  // The floor is out of range here, the ceiling is not.
  p = backend->probe(Vec3(0, 0, 6e-3), 3e-3);
  EXPECT_EQ(p.surface, 1);
  EXPECT_NEAR(p.signed_distance, -2e-3, 1e-15);
  EXPECT_EQ(backend->probe(Vec3(0.2, 0, 0), range).surface, -1);
}

TEST(CollisionSurfaces, EmptyMeshIsRejected) {
  TriangleMesh empty;
  empty.name = "nothing";
  EXPECT_THROW(make_fcl_backend({make_cube(1), empty}), MeshError);
  TriangleMesh bad = make_cube(1);
  bad.triangles[3][1] = 8;
  EXPECT_THROW(make_fcl_backend({bad}), MeshError);
}

// ---------------------------------------------------------------------------------------------
// Threads

TEST(CollisionThreads, ConcurrentProbesMatchSerial) {
  const auto backend = make_fcl_backend({make_icosphere(1e-3, 4, Vec3(0, 0, 1e-3)),
                                         make_slope_plate(20, 0.01, 0.01, Vec3::Zero(), 8)});
  const double range = 2e-4;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-2.5e-3, 2.5e-3);
  std::vector<Vec3> points(10000);
  for (Vec3& p : points) p = Vec3(u(rng), u(rng), u(rng) + 1e-3);

  std::vector<SurfaceProbe> serial(points.size()), parallel(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) serial[i] = backend->probe(points[i], range);

  const unsigned n_threads = 4;
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < n_threads; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = t; i < points.size(); i += n_threads)
        parallel[i] = backend->probe(points[i], range);
    });
  for (std::thread& th : threads) th.join();

  int hits = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(parallel[i].surface, serial[i].surface) << i;
    ASSERT_EQ(parallel[i].signed_distance, serial[i].signed_distance) << i;
    ASSERT_EQ(parallel[i].normal, serial[i].normal) << i;
    hits += serial[i].surface >= 0;
  }
  EXPECT_GT(hits, 1000);
}

// ---------------------------------------------------------------------------------------------
// FCL and Bullet behind one interface. Both backends run the same exact closest-point and sign
// code on the triangles their broad phase finds, so they can only differ if a broad phase
// misses a triangle: their answers must agree to round-off on every point.

using Factory = std::unique_ptr<ContactBackend> (*)(std::vector<TriangleMesh>);

struct NamedFactory {
  const char* name;
  Factory make;
};

// For test names (gtest would print the bytes of the function pointer).
void PrintTo(const NamedFactory& f, std::ostream* os) { *os << f.name; }

const NamedFactory kBackends[] = {{"Fcl", &make_fcl_backend}, {"Bullet", &make_bullet_backend}};

// A bumpy, scratched plate: a height field over [-w/2, w/2]^2 with sinusoidal bumps, V-grooves
// narrower than a particle (with their edges and bottoms as grid lines, so they are sharp),
// random vertex jitter and a random diagonal in every cell. Front side up; open boundary.
TriangleMesh make_grooved_plate(double w, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-2e-5, 2e-5);
  const double groove_width = 2e-4, groove_depth = 3e-4, groove_pitch = 3e-3;
  std::vector<double> xs;
  for (int i = 0; i <= 40; ++i) xs.push_back(-w / 2 + w * i / 40);
  for (double x0 = -w / 2 + 1.7e-3; x0 < w / 2 - 1e-3; x0 += groove_pitch)
    for (double dx : {-groove_width / 2, 0.0, groove_width / 2}) xs.push_back(x0 + dx);
  std::sort(xs.begin(), xs.end());
  xs.erase(
      std::unique(xs.begin(), xs.end(), [](double a, double b) { return std::abs(a - b) < 2e-5; }),
      xs.end());
  const int ny = 40;
  const auto groove = [&](double x) {
    for (double x0 = -w / 2 + 1.7e-3; x0 < w / 2 - 1e-3; x0 += groove_pitch) {
      const double t = std::abs(x - x0) / (groove_width / 2);
      if (t < 1) return -groove_depth * (1 - t);
    }
    return 0.0;
  };
  TriangleMesh m;
  m.name = "grooved";
  for (double x : xs)
    for (int j = 0; j <= ny; ++j) {
      const double y = -w / 2 + w * j / ny;
      const double z = 4e-4 * std::sin(2 * kPi * x / 5e-3) * std::cos(2 * kPi * y / 7e-3) +
                       groove(x) + jitter(rng);
      m.vertices.emplace_back(x, y, z);
    }
  const auto at = [&](int i, int j) { return i * (ny + 1) + j; };
  std::bernoulli_distribution diagonal(0.5);
  for (int i = 0; i + 1 < int(xs.size()); ++i)
    for (int j = 0; j < ny; ++j) {
      const int a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      if (diagonal(rng)) {
        m.triangles.emplace_back(a, b, c);
        m.triangles.emplace_back(a, c, d);
      } else {
        m.triangles.emplace_back(a, b, d);
        m.triangles.emplace_back(b, c, d);
      }
    }
  return m;
}

struct ComparisonCase {
  std::string name;
  std::vector<TriangleMesh> surfaces;
  double radius;  // particle-like radius of the queries, m
};

std::vector<ComparisonCase> comparison_cases() {
  std::vector<ComparisonCase> cases;
  for (double slope : {0.0, 30.0, 60.0})
    cases.push_back({"plate" + std::to_string(int(slope)),
                     {make_slope_plate(slope, 0.08, 0.03, Vec3(0.01, -0.005, 0.002), 8)},
                     1.7e-4});
  cases.push_back({"icosphere", {make_icosphere(1e-3, 4, Vec3(0.01, -0.004, 0.002))}, 4e-5});
  cases.push_back(
      {"icosphere_inward", {flipped(make_icosphere(2e-3, 3, Vec3(-0.01, 0.004, 0.0)))}, 1e-4});
  cases.push_back({"grooved", {make_grooved_plate(0.02, 99)}, 1.65e-4});
  std::vector<TriangleMesh> several = {
      make_slope_plate(0, 0.01, 0.01, Vec3::Zero(), 8),
      flipped(make_slope_plate(0, 0.01, 0.01, Vec3(0, 0, 6e-4), 8)),
      make_icosphere(1e-3, 3, Vec3(0.002, 0, 1e-3)), make_cube(1e-3)};
  cases.push_back({"several", several, 1.65e-4});
  // The committed meshes of the example scenes, in metres: a closed CAD part with fillets and
  // sharp lip edges, and an open sheet with scratches and grooves narrower than a spacing.
  MeshImportOptions mm;
  mm.scale = 0.001;
  cases.push_back({"cad_part_stl",
                   {load_mesh(std::string(DROPLET_SOURCE_DIR) + "/meshes/cad_part.stl", mm)},
                   1.65e-4});
  cases.push_back({"grooved_plate_obj",
                   {load_mesh(std::string(DROPLET_SOURCE_DIR) + "/meshes/grooved_plate.obj", mm)},
                   1.65e-4});
  return cases;
}

// Points outside, touching and penetrating: a random spot on a random triangle, moved along a
// random direction near that triangle's normal by a signed distance of up to +-3 radius.
std::vector<Vec3> points_near(const std::vector<TriangleMesh>& surfaces, double radius, int n,
                              unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> points;
  for (int i = 0; i < n; ++i) {
    const TriangleMesh& m =
        surfaces[std::size_t(u(rng) * double(surfaces.size())) % surfaces.size()];
    const int t = int(u(rng) * double(m.triangles.size())) % int(m.triangles.size());
    double b1 = u(rng), b2 = u(rng);
    if (b1 + b2 > 1) b1 = 1 - b1, b2 = 1 - b2;
    const Eigen::Vector3i& f = m.triangles[t];
    const Vec3 spot = m.vertices[f[0]] + b1 * (m.vertices[f[1]] - m.vertices[f[0]]) +
                      b2 * (m.vertices[f[2]] - m.vertices[f[0]]);
    Vec3 dir = (face_normal(m, t) + 0.7 * random_direction(rng)).normalized();
    double h = 0;
    switch (i % 4) {
      case 0:
        h = radius * (1 + 2 * u(rng));
        break;  // outside, up to 3 radius
      case 1:   // touching: at radius (1 +- 1e-6) from it
        h = radius * (1 + 1e-6 * (2 * u(rng) - 1));
        dir = face_normal(m, t);
        break;
      case 2:
        h = radius * (2 * u(rng) - 1);
        break;  // penetrating, either side
      default:
        h = -radius * (1 + 2 * u(rng));
        break;  // behind the surface
    }
    points.push_back(spot + h * dir);
  }
  return points;
}

std::vector<std::pair<int, int>> sorted_pairs(const TriangleCandidates& c) {
  std::vector<std::pair<int, int>> pairs;
  for (int k = 0; k < c.count; ++k) pairs.emplace_back(c.surface[k], c.triangle[k]);
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

// The largest surface import and build_scene accept (kMaxSurfaceCoordinate): a triangle
// reaching +-1e6 m. Both broad phases find it under a mm-sized drop and give the same bits; a
// 1e30 m one (refused since) had Bullet let every particle through while FCL held them.
TEST(CollisionBackends, FclAndBulletAgreeOnTheLargestAllowedTriangle) {
  const double l = kMaxSurfaceCoordinate;
  TriangleMesh big;
  big.vertices = {Vec3(-l, -l, 0), Vec3(l, -l, 0), Vec3(0, l, 0)};
  big.triangles = {Eigen::Vector3i(0, 1, 2)};
  big.part = {0};
  EXPECT_NO_THROW(check_coordinate_range(big, "big"));
  const auto fcl = make_fcl_backend({big});
  const auto bullet = make_bullet_backend({big});
  for (int i = 0; i < 100; ++i) {
    const Vec3 point(1e-3 * (i % 10 - 5), 1e-3 * (i / 10 - 5), 1e-4 * (i % 7 - 3));
    const SurfaceProbe a = fcl->probe(point, 1e-3);
    const SurfaceProbe b = bullet->probe(point, 1e-3);
    ASSERT_EQ(a.surface, 0) << "point " << i;
    ASSERT_EQ(b.surface, 0) << "point " << i;
    EXPECT_EQ(a.signed_distance, b.signed_distance) << "point " << i;
    EXPECT_EQ(a.normal, b.normal) << "point " << i;
    EXPECT_NEAR(a.signed_distance, point.z(), 1e-9) << "point " << i;
  }
  TriangleMesh huge = big;
  huge.vertices[1].x() = 1e30;
  try {
    check_coordinate_range(huge, "huge.obj");
    ADD_FAILURE() << "a 1e30 m vertex was accepted";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("huge.obj: vertex 1 is at (1e+30, -1000000, 0) m, beyond "
                                         "+-1000000 m"),
              std::string::npos)
        << e.what();
  }
}

TEST(CollisionBackends, FclAndBulletAgreeOnProbes) {
  for (const ComparisonCase& c : comparison_cases()) {
    SCOPED_TRACE(c.name);
    const auto fcl = make_fcl_backend(c.surfaces);
    const auto bullet = make_bullet_backend(c.surfaces);
    ASSERT_EQ(bullet->surface_count(), c.surfaces.size());
    int hits = 0, negative = 0, same_distance = 0, same_normal = 0;
    const std::vector<Vec3> points = points_near(c.surfaces, c.radius, 4000, 17);
    for (std::size_t i = 0; i < points.size(); ++i) {
      for (const double range : {2.0 * c.radius, 5.0 * c.radius}) {
        const SurfaceProbe a = fcl->probe(points[i], range);
        const SurfaceProbe b = bullet->probe(points[i], range);
        ASSERT_EQ(a.surface, b.surface) << "point " << i << " range " << range;
        if (a.surface < 0) continue;
        ++hits;
        negative += a.signed_distance < 0;
        EXPECT_NEAR(a.signed_distance, b.signed_distance, 1e-12) << "point " << i;
        EXPECT_LT((a.normal - b.normal).norm(), 1e-12) << "point " << i;
        same_distance += a.signed_distance == b.signed_distance;
        same_normal += a.normal == b.normal;
      }
    }
    EXPECT_GT(hits, 3000);
    EXPECT_GT(negative, 1000);
    // Same code on the same triangle gives the same bits. Only an exact tie can pick another
    // triangle: a point nearest to a shared edge is at the same distance from both triangles,
    // whose closest points differ in the last bit, and the first one reported wins (the two
    // broad phases report in different orders). Seen: a few in 10^4, normals 1e-16 apart.
    EXPECT_GE(same_distance, hits - hits / 1000);
    EXPECT_GE(same_normal, hits - hits / 100);
  }
}

TEST(CollisionBackends, FclAndBulletFindTheSameCandidates) {
  for (const ComparisonCase& c : comparison_cases()) {
    SCOPED_TRACE(c.name);
    const auto fcl = make_fcl_backend(c.surfaces);
    const auto bullet = make_bullet_backend(c.surfaces);
    int compared = 0, non_empty = 0, overflowed = 0;
    const std::vector<Vec3> points = points_near(c.surfaces, c.radius, 3000, 23);
    for (std::size_t i = 0; i < points.size(); ++i) {
      for (const double radius : {c.radius, 2.0 * c.radius, 4.0 * c.radius}) {
        TriangleCandidates a, b;
        fcl->find_candidates(points[i], radius, a);
        bullet->find_candidates(points[i], radius, b);
        if (a.count < 0 || b.count < 0) {
          EXPECT_EQ(a.count, b.count) << "point " << i << " radius " << radius;
          ++overflowed;
          continue;
        }
        ASSERT_EQ(sorted_pairs(a), sorted_pairs(b)) << "point " << i << " radius " << radius;
        ++compared;
        non_empty += a.count > 0;
        // And the candidates answer as the full probe does, for both.
        const SurfaceProbe pa = fcl->probe_candidates(points[i], radius, a);
        const SurfaceProbe pb = bullet->probe_candidates(points[i], radius, b);
        const SurfaceProbe full = bullet->probe(points[i], radius);
        ASSERT_EQ(pa.surface, full.surface);
        ASSERT_EQ(pb.surface, full.surface);
        if (full.surface >= 0) {
          EXPECT_NEAR(pa.signed_distance, full.signed_distance, 1e-12);
          EXPECT_NEAR(pb.signed_distance, full.signed_distance, 1e-12);
        }
      }
    }
    EXPECT_GT(compared, 3000);
    EXPECT_GT(non_empty, 1000);
    RecordProperty(c.name + "_overflowed", overflowed);
  }
}

TEST(CollisionBackends, FclAndBulletFindTheSameCrossings) {
  // Steps of up to 3 radius from points near the surfaces, in random directions: both broad
  // phases feed the same exact test, so the first crossing is the same in every bit, and the
  // one found among a point's candidates (when they cover the step) is the same too.
  for (const ComparisonCase& c : comparison_cases()) {
    SCOPED_TRACE(c.name);
    const auto fcl = make_fcl_backend(c.surfaces);
    const auto bullet = make_bullet_backend(c.surfaces);
    std::mt19937 rng(31);
    std::uniform_real_distribution<double> u(0, 1);
    int crossings = 0, from_candidates = 0;
    const std::vector<Vec3> points = points_near(c.surfaces, c.radius, 3000, 29);
    for (const Vec3& from : points) {
      const Vec3 to = from + 3 * c.radius * u(rng) * random_direction(rng);
      const SegmentCrossing a = fcl->first_crossing(from, to);
      const SegmentCrossing b = bullet->first_crossing(from, to);
      ASSERT_EQ(a.surface, b.surface);
      ASSERT_EQ(a.triangle, b.triangle);
      ASSERT_EQ(a.fraction, b.fraction);
      ASSERT_EQ(a.normal, b.normal);
      crossings += a.surface >= 0;
      if (a.surface >= 0) {
        EXPECT_GT(a.fraction, 0.0);
        EXPECT_LE(a.fraction, 1.0);
        EXPECT_NEAR(a.normal.norm(), 1.0, 1e-15);
        EXPECT_GT((from - to).dot(a.normal), 0.0);  // towards the side the step came from
      }
      TriangleCandidates cand;
      bullet->find_candidates(from, 4 * c.radius, cand);
      if (cand.count >= 0) {
        const SegmentCrossing k = bullet->first_crossing_candidates(from, to, cand);
        ASSERT_EQ(k.surface, a.surface);
        ASSERT_EQ(k.triangle, a.triangle);
        ASSERT_EQ(k.fraction, a.fraction);
        ++from_candidates;
      }
    }
    // Only open surfaces are swept.
    const bool open = fcl->has_open_surfaces();
    EXPECT_EQ(open, bullet->has_open_surfaces());
    if (open) {
      EXPECT_GT(crossings, 100);
    } else {
      EXPECT_EQ(crossings, 0);
    }
    RecordProperty(c.name + "_covered_by_candidates", from_candidates);
  }
}

// Ericson's closest point in each of the seven Voronoi regions of a scalene triangle, with the
// region it reports (the sign test takes the pseudo-normal of exactly that part): the answers
// are the projections onto the vertex, the edge or the plane, worked out by hand.
TEST(ClosestPoint, EveryVoronoiRegionOfATriangle) {
  using detail::Feature;
  const Vec3 a(0, 0, 0), b(4, 0, 0), c(1, 3, 0);
  struct Case {
    Vec3 p, closest;
    Feature feature;
  };
  // Edge bc runs from (4, 0) to (1, 3): outward in-plane normal (1, 1)/sqrt 2.
  const std::vector<Case> cases = {
      {Vec3(-1, -0.5, 0.7), a, Feature::vertex_a},
      {Vec3(5, -1, -0.4), b, Feature::vertex_b},
      {Vec3(1, 4, 0.2), c, Feature::vertex_c},
      {Vec3(1.5, -2, 0.9), Vec3(1.5, 0, 0), Feature::edge_ab},
      {Vec3(3 + 0.8, 1 + 0.8, -0.5), Vec3(3, 1, 0), Feature::edge_bc},
      {Vec3(0.5 - 0.9, 1.5 + 0.3, 0.6), Vec3(0.5, 1.5, 0),
       Feature::edge_ca},  // ca outward: (-3, 1)/sqrt 10
      {Vec3(1.2, 0.7, -2.5), Vec3(1.2, 0.7, 0), Feature::face},
  };
  for (const Case& k : cases) {
    const detail::ClosestPoint cp = detail::closest_point_on_triangle(k.p, a, b, c);
    EXPECT_NEAR((cp.point - k.closest).norm(), 0.0, 1e-14) << k.p.transpose();
    EXPECT_EQ(cp.feature, k.feature) << k.p.transpose();
  }
}

// Two parallel sheets: a step through both crosses the first one along it, in either direction.
TEST(CollisionCrossing, FirstSheetAlongTheStepIsTheOneCrossed) {
  const auto backend = make_fcl_backend({make_slope_plate(0, 0.01, 0.01, Vec3::Zero(), 2),
                                         make_slope_plate(0, 0.01, 0.01, Vec3(0, 0, 1e-3), 2)});
  const Vec3 top(1e-3, 2e-3, 2e-3), bottom(1e-3, 2e-3, -2e-3);
  const SegmentCrossing down = backend->first_crossing(top, bottom);
  EXPECT_EQ(down.surface, 1);
  EXPECT_NEAR(down.fraction, 0.25, 1e-12);
  EXPECT_EQ(down.normal, Vec3(0, 0, 1));
  const SegmentCrossing up = backend->first_crossing(bottom, top);
  EXPECT_EQ(up.surface, 0);
  EXPECT_NEAR(up.fraction, 0.5, 1e-12);
  EXPECT_EQ(up.normal, Vec3(0, 0, -1));
}

TEST(CollisionCrossing, SegmentThroughAPlateAndItsSeams) {
  // A level plate of 8 x 8 cells (128 triangles): vertical steps through it at random spots,
  // through cell edges, diagonals and vertices all cross exactly once; steps that start on
  // the plate or stay on one side do not cross; a cube (closed) is never swept.
  const auto backend = make_bullet_backend({make_slope_plate(0, 0.08, 0.08, Vec3::Zero(), 8)});
  ASSERT_TRUE(backend->has_open_surfaces());
  std::vector<Vec3> spots = {Vec3(0, 0, 0),         Vec3(0.01, 0, 0),      Vec3(0.01, 0.01, 0),
                             Vec3(0.005, 0.005, 0), Vec3(0.015, 0.005, 0), Vec3(-0.03, 0.02, 0)};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.039, 0.039);
  for (int i = 0; i < 200; ++i) spots.emplace_back(u(rng), u(rng), 0);
  for (const Vec3& spot : spots) {
    const Vec3 above = spot + Vec3(0, 0, 1e-4), below = spot - Vec3(0, 0, 3e-4);
    const SegmentCrossing down = backend->first_crossing(above, below);
    ASSERT_EQ(down.surface, 0) << spot.transpose();
    EXPECT_NEAR(down.fraction, 0.25, 1e-12);
    EXPECT_EQ(down.normal, Vec3(0, 0, 1));
    const SegmentCrossing up = backend->first_crossing(below, above);
    ASSERT_EQ(up.surface, 0);
    EXPECT_EQ(up.normal, Vec3(0, 0, -1));
    EXPECT_EQ(backend->first_crossing(above, above + Vec3(1e-4, 0, 1e-4)).surface, -1);
    EXPECT_EQ(backend->first_crossing(spot, below).surface, -1);  // starts on the plate
    EXPECT_EQ(backend->first_crossing(above, spot).surface, 0);   // ends on it
  }
  // Beyond the rim there is nothing to cross.
  EXPECT_EQ(backend->first_crossing(Vec3(0.041, 0, 1e-4), Vec3(0.041, 0, -1e-4)).surface, -1);
  const auto cube = make_fcl_backend({make_cube(1e-3)});
  EXPECT_FALSE(cube->has_open_surfaces());
  EXPECT_EQ(cube->first_crossing(Vec3(0, 0, 2e-3), Vec3(0, 0, 0)).surface, -1);
}

TEST(CollisionBackends, BulletHandlesTinyAndFarMeshes) {
  // Bullet pads its tree by 1 unit and widens boxes thinner than 0.002 units; the backend
  // rescales each mesh so neither matters. A 10-micrometre sphere far from the origin:
  const Vec3 centre(123.0, -45.0, 6.0);
  const TriangleMesh tiny = make_icosphere(1e-5, 3, centre);
  const auto fcl = make_fcl_backend({tiny});
  const auto bullet = make_bullet_backend({tiny});
  const std::vector<Vec3> points = points_near({tiny}, 1e-6, 2000, 5);
  for (const Vec3& p : points) {
    const SurfaceProbe a = fcl->probe(p, 3e-6), b = bullet->probe(p, 3e-6);
    ASSERT_EQ(a.surface, b.surface);
    if (a.surface >= 0) {
      EXPECT_NEAR(a.signed_distance, b.signed_distance, 1e-17);
    }
    TriangleCandidates ca, cb;
    fcl->find_candidates(p, 1e-6, ca);
    bullet->find_candidates(p, 1e-6, cb);
    if (ca.count >= 0 && cb.count >= 0) {
      EXPECT_EQ(sorted_pairs(ca), sorted_pairs(cb));
    } else {
      EXPECT_EQ(ca.count, cb.count);
    }
  }
  EXPECT_EQ(bullet->probe(centre + Vec3(0, 0, 1), 0.5).surface, -1);
  EXPECT_EQ(bullet->probe(centre, 0).surface, -1);
}

// The analytic checks above, for each backend.
class CollisionEachBackend : public testing::TestWithParam<NamedFactory> {};

TEST_P(CollisionEachBackend, MatchesAnalyticPlane) {
  for (const double slope : {0.0, 30.0}) {
    const double a = slope * kPi / 180, length = 0.2, width = 0.1, range = 2e-3;
    const Vec3 centre(0.05, -0.02, 0.01);
    const auto backend = GetParam().make({make_slope_plate(slope, length, width, centre, 4)});
    const Eigen::Matrix3d tilt = Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix();
    const Vec3 normal(std::sin(a), 0, std::cos(a));
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (int i = 0; i < 40; ++i) {
      const Vec3 spot(0.9 * length * u(rng), 0.9 * width * u(rng), 0);
      for (double h : {1.5e-3, 1e-6, 0.0, -1e-6, -1e-3}) {
        const Vec3 p = centre + tilt * (spot + Vec3(0, 0, h));
        const SurfaceProbe probe = backend->probe(p, range);
        ASSERT_EQ(probe.surface, 0);
        EXPECT_NEAR(probe.signed_distance, (p - centre).dot(normal), 1e-12 * range);
        EXPECT_LT((probe.normal - normal).norm(), 1e-9);
      }
      EXPECT_EQ(backend->probe(centre + tilt * (spot + Vec3(0, 0, 2.5e-3)), range).surface, -1);
      EXPECT_EQ(backend->probe(centre + tilt * (spot - Vec3(0, 0, 2.5e-3)), range).surface, -1);
    }
    // Past the down-slope edge: the distance is to the boundary.
    const Vec3 p = centre + tilt * Vec3(length / 2 + 3e-4, 0.01, -4e-4);
    const Vec3 q = centre + tilt * Vec3(length / 2, 0.01, 0);
    EXPECT_NEAR(backend->probe(p, range).signed_distance, -(p - q).norm(), 1e-12 * (p - q).norm());
  }
}

TEST_P(CollisionEachBackend, MatchesSphereWithinFacetError) {
  const double r = 1e-3, range = 0.6e-3;
  const Vec3 centre(0.01, -0.004, 0.002);
  const TriangleMesh mesh = make_icosphere(r, 4, centre);
  const FacetError err = facet_error(mesh, centre, r);
  const auto backend = GetParam().make({mesh});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> radius(0.5 * r, 1.5 * r);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 dir = random_direction(rng);
    const double rp = radius(rng);
    const SurfaceProbe probe = backend->probe(centre + rp * dir, range);
    ASSERT_EQ(probe.surface, 0) << "r = " << rp;
    EXPECT_GE(probe.signed_distance, rp - r - 1e-15);
    EXPECT_LE(probe.signed_distance, rp - r + err.depth + 1e-15);
    const double tolerance =
        rp >= r ? err.theta : std::asin(std::min(1.0, r * std::sin(err.theta) / rp));
    EXPECT_LE(angle_between(probe.normal, dir), tolerance + 1e-9) << "r = " << rp;
  }
}

TEST_P(CollisionEachBackend, MatchesExactBoxDistance) {
  const double h = 0.5, range = 0.4;
  const auto backend = GetParam().make({make_cube(h)});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.85, 0.85);
  for (int i = 0; i < 5000; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const auto [d, gradient] = box_distance(p, h);
    const SurfaceProbe probe = backend->probe(p, range);
    if (std::abs(d) > range) {
      EXPECT_EQ(probe.surface, -1);
      continue;
    }
    ASSERT_EQ(probe.surface, 0);
    EXPECT_NEAR(probe.signed_distance, d, 1e-14);
    if (d > 0) {
      EXPECT_LT((probe.normal - gradient).norm(), 1e-9) << p.transpose();
    }
  }
}

TEST_P(CollisionEachBackend, SignNextToSharpEdgesOfATetrahedron) {
  const TriangleMesh tet = make_tetrahedron(1.0);
  const auto backend = GetParam().make({tet});
  const double eps = 1e-3, range = 0.1;
  for (int t = 0; t < 4; ++t) {
    const Eigen::Vector3i& f = tet.triangles[t];
    const Vec3 n = face_normal(tet, t);
    for (int k = 0; k < 3; ++k) {
      const Vec3& a = tet.vertices[f[k]];
      const Vec3& b = tet.vertices[f[(k + 1) % 3]];
      const Vec3 towards_centre = -((a + b) / 2).normalized();
      const Vec3 edge_point = (a + b) / 2 + eps * (n - 0.05 * towards_centre).normalized();
      EXPECT_NEAR(backend->probe(edge_point, range).signed_distance, eps, 1e-12);
      EXPECT_NEAR(backend->probe(a + eps * n, range).signed_distance, eps, 1e-12);
      EXPECT_LT(backend->probe(0.999 * a, range).signed_distance, 0);
      EXPECT_LT(backend->probe(0.999 * (a + b) / 2, range).signed_distance, 0);
    }
  }
}

TEST_P(CollisionEachBackend, BadMeshesAreRejected) {
  TriangleMesh empty;
  empty.name = "nothing";
  EXPECT_THROW(GetParam().make({make_cube(1), empty}), MeshError);
  TriangleMesh bad = make_cube(1);
  bad.triangles[3][1] = 8;
  EXPECT_THROW(GetParam().make({bad}), MeshError);
  TriangleMesh degenerate = make_cube(1);
  degenerate.triangles[0] = {0, 0, 1};
  EXPECT_THROW(GetParam().make({degenerate}), MeshError);
}

TEST_P(CollisionEachBackend, ConcurrentQueriesMatchSerial) {
  const auto backend = GetParam().make({make_icosphere(1e-3, 4, Vec3(0, 0, 1e-3)),
                                        make_slope_plate(20, 0.01, 0.01, Vec3::Zero(), 8)});
  const double range = 2e-4;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-2.5e-3, 2.5e-3);
  std::vector<Vec3> points(10000);
  for (Vec3& p : points) p = Vec3(u(rng), u(rng), u(rng) + 1e-3);
  struct Answer {
    SurfaceProbe probe;
    TriangleCandidates candidates;
  };
  const auto answer = [&](const Vec3& p) {
    Answer a;
    a.probe = backend->probe(p, range);
    backend->find_candidates(p, 0.5 * range, a.candidates);
    return a;
  };
  std::vector<Answer> serial(points.size()), parallel(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) serial[i] = answer(points[i]);
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = t; i < points.size(); i += 4) parallel[i] = answer(points[i]);
    });
  for (std::thread& th : threads) th.join();
  int hits = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(parallel[i].probe.surface, serial[i].probe.surface) << i;
    ASSERT_EQ(parallel[i].probe.signed_distance, serial[i].probe.signed_distance) << i;
    ASSERT_EQ(parallel[i].probe.normal, serial[i].probe.normal) << i;
    ASSERT_EQ(parallel[i].candidates.count, serial[i].candidates.count) << i;
    ASSERT_EQ(parallel[i].candidates.triangle, serial[i].candidates.triangle) << i;
    hits += serial[i].probe.surface >= 0;
  }
  EXPECT_GT(hits, 1000);
}

// probe_near as the engine calls it (candidates looked up within range + skin, again after a
// skin of travel) on points taking small random steps: every answer has the bits of the whole
// tree's probe, also when it came from a shortcut (an overflowed list that skipped the tree);
// and every fourth probe has the bits of the definition, the nearest of all triangles.
TEST_P(CollisionEachBackend, ProbeNearHasTheBitsOfTheProbe) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1);
  int overflowed = 0, shortcuts = 0, hits = 0;
  for (const ComparisonCase& c : comparison_cases()) {
    SCOPED_TRACE(c.name);
    const auto backend = GetParam().make(c.surfaces);
    std::vector<detail::SurfaceGeometry> geometry;
    for (const TriangleMesh& m : c.surfaces) geometry.push_back(detail::make_surface_geometry(m));
    const auto nearest_of_all = [&](const Vec3& p, double range) {
      detail::NearestTriangle nearest(geometry, p, range);
      for (std::size_t s = 0; s < geometry.size(); ++s)
        for (std::size_t t = 0; t < geometry[s].mesh.triangles.size(); ++t)
          nearest.offer(int(s), int(t));
      return nearest.result();
    };
    const double range = 3 * c.radius, skin = range;
    for (Vec3 p : points_near(c.surfaces, c.radius, 150, 31)) {
      TriangleCandidates candidates;
      Vec3 anchor = Vec3::Constant(std::numeric_limits<double>::max());
      for (int step = 0; step < 40; ++step) {
        p += 0.05 * c.radius * Vec3(g(rng), g(rng), g(rng));
        if ((p - anchor).norm() > skin) {
          backend->find_candidates(p, range + skin, candidates);
          anchor = p;
        }
        const SurfaceProbe full = backend->probe(p, range);
        const SurfaceProbe near = backend->probe_near(p, range, candidates, anchor);
        ASSERT_EQ(near.surface, full.surface) << "step " << step;
        ASSERT_EQ(near.signed_distance, full.signed_distance) << "step " << step;
        ASSERT_EQ(near.normal, full.normal) << "step " << step;
        ASSERT_EQ(near.open, full.open) << "step " << step;
        if (step % 4 == 0) {
          const SurfaceProbe all = nearest_of_all(p, range);
          ASSERT_EQ(full.surface, all.surface) << "step " << step;
          ASSERT_EQ(full.signed_distance, all.signed_distance) << "step " << step;
          ASSERT_EQ(full.normal, all.normal) << "step " << step;
        }
        overflowed += candidates.count < 0;
        shortcuts += candidates.count < 0 && anchor != p;
        hits += full.surface >= 0;
      }
    }
  }
  EXPECT_GT(overflowed, 2000);
  EXPECT_GT(shortcuts, 500);
  EXPECT_GT(hits, 10000);
}

INSTANTIATE_TEST_SUITE_P(Backends, CollisionEachBackend, testing::ValuesIn(kBackends),
                         [](const testing::TestParamInfo<NamedFactory>& p) {
                           return std::string(p.param.name);
                         });

}  // namespace
}  // namespace droplet::collision
