// The pair loops of the density and force passes, written once for the lane type `Lanes` of the
// namespace that includes this file: engine/sph.cpp includes it once with Lanes2 (baseline
// x86-64) and once with Lanes4 (AVX2). A list is taken a group of kLanes entries at a time, as
// kVectors vectors of Lanes::width pairs: entry s + l goes to partial sum l (engine/pair_lanes.h).
// The last group of a list is padded to kLanes with pairs that add exactly zero.

constexpr std::size_t kVectors = kLanes / Lanes::width;

// Two vectors of pairs, a from one group and b from the next, whose terms are taken side by
// side: each operation on a, then the same on b, so that the square root and the division of
// the two groups overlap (the force pass waits on them, docs/performance.md). Each lane's
// operations are those of one vector, so the bits are the same.
struct Twice {
  Lanes a, b;
};
#define DROPLET_TWICE_OPERATOR(op)                                    \
  [[gnu::always_inline]] inline Twice operator op(Twice x, Twice y) { \
    return {x.a op y.a, x.b op y.b};                                  \
  }                                                                   \
  [[gnu::always_inline]] inline Twice operator op(Lanes x, Twice y) { \
    return {x op y.a, x op y.b};                                      \
  }                                                                   \
  [[gnu::always_inline]] inline Twice operator op(Twice x, Lanes y) { return {x.a op y, x.b op y}; }
DROPLET_TWICE_OPERATOR(+)
DROPLET_TWICE_OPERATOR(-)
DROPLET_TWICE_OPERATOR(*)
DROPLET_TWICE_OPERATOR(/)
#undef DROPLET_TWICE_OPERATOR
[[gnu::always_inline]] inline Twice sqrt(Twice x) { return {sqrt(x.a), sqrt(x.b)}; }
[[gnu::always_inline]] inline Twice max(Twice x, Lanes y) { return {max(x.a, y), max(x.b, y)}; }
[[gnu::always_inline]] inline Twice min(Twice x, Lanes y) { return {min(x.a, y), min(x.b, y)}; }
[[gnu::always_inline]] inline Twice positive_or(Twice x, Lanes y) {
  return {positive_or(x.a, y), positive_or(x.b, y)};
}

// DensityPass::finish's kernel sum: sum_j s_j W(r_ij), s_j = m_j / particle_mass.
template <bool kScaled>
void density(const DensityPass& pass, std::size_t i) {
  const CubicSplineKernel& kernel = pass.k.kernel;
  const Vec3 xi = pass.p.position[i];
  const NeighbourList list = pass.nl.of(i);
  const Lanes zero = Lanes::all(0.0), one = Lanes::all(1.0), two = Lanes::all(2.0);
  const Lanes quarter = Lanes::all(0.25), inv_h = Lanes::all(kernel.inv_h());
  const Lanes sigma = Lanes::all(kernel.sigma());
  const Lanes x_i = Lanes::all(xi[0]), y_i = Lanes::all(xi[1]), z_i = Lanes::all(xi[2]);
  Lanes w[kVectors];
  for (Lanes& partial : w) partial = zero;
  // s_j times CubicSplineKernel::value: sigma (t^3 / 4 - s^3), t = (2 - q)+, s = (1 - q)+.
  const auto add_kernel = [&](Lanes& partial, Lanes r2, Lanes scale_j) {
    const Lanes q = sqrt(r2) * inv_h;
    const Lanes t = max(two - q, zero), s = max(one - q, zero);
    const Lanes value = sigma * (quarter * t * t * t - s * s * s);
    if constexpr (kScaled) {
      partial = partial + scale_j * value;
    } else {
      partial = partial + value;
    }
  };
  const double* const mass_scale = pass.mass_scale;
  const std::size_t n = list.size();
  std::size_t s = 0;
  // The entries as stored (one test of their form per list, not per entry).
  const auto groups = [&](const auto* entries, std::uint32_t origin) {
    for (; s + kLanes <= n; s += kLanes) {
      std::uint32_t j[kLanes];
      for (std::size_t l = 0; l < kLanes; ++l)
        j[l] = origin + static_cast<std::uint32_t>(entries[s + l]);
      for (std::size_t g = 0; g < kVectors; ++g) {
        const std::uint32_t* const jg = j + g * Lanes::width;
        Lanes xj, yj, zj;
        Lanes::gather3(pass.position, jg, xj, yj, zj);
        const Lanes dx = x_i - xj, dy = y_i - yj, dz = z_i - zj;
        add_kernel(w[g], dx * dx + dy * dy + dz * dz,
                   kScaled ? Lanes::gather(mass_scale, jg) : one);
      }
    }
  };
  if (list.narrow_entries() != nullptr) {
    groups(list.narrow_entries(), list.origin());
  } else {
    groups(list.wide_entries(), list.origin());
  }
  if (s < n) {  // the last one to three pairs, padded with pairs at r = 4h, where W = 0
    double r2[kLanes], scale[kLanes];
    for (std::size_t l = 0; l < kLanes; ++l) {
      if (s + l < n) {
        const std::size_t j = list[s + l];
        const double* xj = pass.position + 3 * j;
        const double dx = xi[0] - xj[0], dy = xi[1] - xj[1], dz = xi[2] - xj[2];
        r2[l] = dx * dx + dy * dy + dz * dz;
        scale[l] = kScaled ? mass_scale[j] : 1.0;
      } else {
        r2[l] = pass.pad_r2;
        scale[l] = 1.0;
      }
    }
    for (std::size_t g = 0; g < kVectors; ++g)
      add_kernel(w[g], Lanes::load(r2 + g * Lanes::width), Lanes::load(scale + g * Lanes::width));
  }
  pass.finish(i, Lanes::sum(w), n);
}

// What a pair adds to the partials of ForcePass::finish's two sums (below): of pressure_sum
// (px, py, pz) and of laminar_sum (lx, ly, lz), for Lanes or for Twice (two vectors side by
// side).
template <class L>
struct PairTerms {
  L px, py, pz, lx, ly, lz;
};

// The pair terms of particle i, with i's values and the constants as lanes.
struct ForceTerms {
  Lanes zero, one, two, three, three_quarters, eta2, inv_h, sigma_inv_h, viscosity;
  Lanes rho_i, pi_term, inv_rho_i;

  [[gnu::always_inline]] static inline ForceTerms at(const ForcePass& f, std::size_t i) {
    const CubicSplineKernel& kernel = f.k.kernel;
    return {Lanes::all(0.0),
            Lanes::all(1.0),
            Lanes::all(2.0),
            Lanes::all(3.0),
            Lanes::all(0.75),
            Lanes::all(f.eta2),
            Lanes::all(kernel.inv_h()),
            Lanes::all(kernel.sigma() * kernel.inv_h()),
            Lanes::all(f.viscosity_scale),
            Lanes::all(f.p.density[i]),
            Lanes::all(f.pressure_term[i]),
            Lanes::all(f.inv_density[i])};
  }

  // dx.. are x_i - x_j, dvx.. v_i - v_j.
  template <bool kScaled, class L>
  [[gnu::always_inline]] inline PairTerms<L> of(L dx, L dy, L dz, L dvx, L dvy, L dvz, L rho_j,
                                                L pressure_term_j, L inv_density_j,
                                                L scale_j) const {
    const L r2 = dx * dx + dy * dy + dz * dz;
    // Two particles at the same point (r = 0) exert nothing on each other: every term below
    // carries a factor x_ij or r^2, and r is taken positive to keep them finite.
    const L r = sqrt(positive_or(r2, eta2));
    const L rho_sum = rho_i + rho_j;
    // One division for the three quotients of a pair: 1/r, 1/(r^2 + eta^2), 1/(rho_i + rho_j).
    const L r2eta = r2 + eta2;
    const L inv_all = one / (r * r2eta * rho_sum);
    const L inv_r2eta_rho = inv_all * r;
    // CubicSplineKernel::derivative: sigma / h (3 s^2 - 0.75 t^2), t = (2 - q)+, s = (1 - q)+.
    const L q = r * inv_h;
    const L t = max(two - q, zero), s = max(one - q, zero);
    const L derivative = sigma_inv_h * (three * s * s - three_quarters * t * t);
    const L gradient_over_r = derivative * (inv_all * r2eta * rho_sum);
    // Monaghan's artificial viscosity on approaching pairs only (v.x < 0), without a branch.
    const L approach = min(dvx * dx + dvy * dy + dvz * dz, zero);
    L scalar = (pi_term + pressure_term_j + viscosity * approach * inv_r2eta_rho) * gradient_over_r;
    if constexpr (kScaled) scalar = scale_j * scalar;
    // Morris et al. (1997) with mu = rho nu: nu (rho_i + rho_j) / (rho_i rho_j).
    L laminar = (inv_rho_i + inv_density_j) * gradient_over_r * r2 * (inv_r2eta_rho * rho_sum);
    if constexpr (kScaled) laminar = scale_j * laminar;
    return {scalar * dx, scalar * dy, scalar * dz, laminar * dvx, laminar * dvy, laminar * dvz};
  }
};

// ForcePass::finish's two pair sums, mass and m nu factored out:
//   pressure_sum = sum s_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) grad_i W_ij
//   laminar_sum  = sum s_j (1/rho_i + 1/rho_j) x_ij.grad_i W_ij / (r^2 + eta^2) v_ij
// with s_j = m_j / particle_mass (1 for a particle of the seeded mass).
template <bool kScaled>
void forces(const ForcePass& f, std::size_t i) {
  const Particles& p = f.p;
  const Vec3 xi = p.position[i];
  const Vec3 vi = p.velocity[i];
  const double rhoi = p.density[i];
  const NeighbourList list = f.nl.of(i);
  const Lanes zero = Lanes::all(0.0), one = Lanes::all(1.0);
  const ForceTerms terms = ForceTerms::at(f, i);
  const Lanes x_i = Lanes::all(xi[0]), y_i = Lanes::all(xi[1]), z_i = Lanes::all(xi[2]);
  const Lanes vx_i = Lanes::all(vi[0]), vy_i = Lanes::all(vi[1]), vz_i = Lanes::all(vi[2]);
  struct Sums {
    Lanes px, py, pz, lx, ly, lz;
  } sums[kVectors];
  for (Sums& a : sums) a = {zero, zero, zero, zero, zero, zero};

  const auto add = [](Sums& a, const auto& t) {
    a.px = a.px + t.px, a.py = a.py + t.py, a.pz = a.pz + t.pz;
    a.lx = a.lx + t.lx, a.ly = a.ly + t.ly, a.lz = a.lz + t.lz;
  };
  // Pairs into partials a.
  const auto pairs = [&](Sums& a, Lanes dx, Lanes dy, Lanes dz, Lanes dvx, Lanes dvy, Lanes dvz,
                         Lanes rho_j, Lanes pressure_term_j, Lanes inv_density_j, Lanes scale_j) {
    add(a, terms.of<kScaled>(dx, dy, dz, dvx, dvy, dvz, rho_j, pressure_term_j, inv_density_j,
                             scale_j));
  };

  const std::size_t n = list.size();
  const double* const density = p.density.data();
  std::size_t s = 0;
  // The entries as stored (one test of their form per list, not per entry).
  const auto groups = [&](const auto* entries, std::uint32_t origin) {
    // Two groups at a time, side by side (Twice): vector g of each into partials g, the first
    // group's before the second's.
    for (; s + 2 * kLanes <= n; s += 2 * kLanes) {
      std::uint32_t j[2 * kLanes];
      for (std::size_t l = 0; l < 2 * kLanes; ++l)
        j[l] = origin + static_cast<std::uint32_t>(entries[s + l]);
      for (std::size_t g = 0; g < kVectors; ++g) {
        Twice x, y, z, vx, vy, vz, rho, pt, inv, scale;
        const auto fetch = [&](const std::uint32_t* jg, auto member) {
          Lanes xj, yj, zj, vxj, vyj, vzj;
          Lanes::gather3(f.position, jg, xj, yj, zj);
          Lanes::gather3(f.velocity, jg, vxj, vyj, vzj);
          x.*member = x_i - xj, y.*member = y_i - yj, z.*member = z_i - zj;
          vx.*member = vx_i - vxj, vy.*member = vy_i - vyj, vz.*member = vz_i - vzj;
          rho.*member = Lanes::gather(density, jg);
          pt.*member = Lanes::gather(f.pressure_term, jg);
          inv.*member = Lanes::gather(f.inv_density, jg);
          scale.*member = kScaled ? Lanes::gather(f.mass_scale, jg) : one;
        };
        fetch(j + g * Lanes::width, &Twice::a);
        fetch(j + kLanes + g * Lanes::width, &Twice::b);
        const auto t = terms.of<kScaled>(x, y, z, vx, vy, vz, rho, pt, inv, scale);
        for (Lanes Twice::*half : {&Twice::a, &Twice::b}) {
          Sums& a = sums[g];
          a.px = a.px + t.px.*half, a.py = a.py + t.py.*half, a.pz = a.pz + t.pz.*half;
          a.lx = a.lx + t.lx.*half, a.ly = a.ly + t.ly.*half, a.lz = a.lz + t.lz.*half;
        }
      }
    }
    for (; s + kLanes <= n; s += kLanes) {
      std::uint32_t j[kLanes];
      for (std::size_t l = 0; l < kLanes; ++l)
        j[l] = origin + static_cast<std::uint32_t>(entries[s + l]);
      for (std::size_t g = 0; g < kVectors; ++g) {
        const std::uint32_t* const jg = j + g * Lanes::width;
        Lanes xj, yj, zj, vxj, vyj, vzj;
        Lanes::gather3(f.position, jg, xj, yj, zj);
        Lanes::gather3(f.velocity, jg, vxj, vyj, vzj);
        pairs(sums[g], x_i - xj, y_i - yj, z_i - zj, vx_i - vxj, vy_i - vyj, vz_i - vzj,
              Lanes::gather(density, jg), Lanes::gather(f.pressure_term, jg),
              Lanes::gather(f.inv_density, jg), kScaled ? Lanes::gather(f.mass_scale, jg) : one);
      }
    }
  };
  if (list.narrow_entries() != nullptr) {
    groups(list.narrow_entries(), list.origin());
  } else {
    groups(list.wide_entries(), list.origin());
  }
  // The last one to three pairs, padded with pairs at r = 0 and v_ij = 0, which add exactly
  // zero (every term carries a factor x_ij or v_ij).
  if (s < n) {
    double d[10][kLanes];
    for (std::size_t l = 0; l < kLanes; ++l) {
      if (s + l < n) {
        const std::size_t j = list[s + l];
        const double* xj = f.position + 3 * j;
        const double* vj = f.velocity + 3 * j;
        d[0][l] = xi[0] - xj[0], d[1][l] = xi[1] - xj[1], d[2][l] = xi[2] - xj[2];
        d[3][l] = vi[0] - vj[0], d[4][l] = vi[1] - vj[1], d[5][l] = vi[2] - vj[2];
        d[6][l] = density[j], d[7][l] = f.pressure_term[j], d[8][l] = f.inv_density[j];
        d[9][l] = kScaled ? f.mass_scale[j] : 1.0;
      } else {
        for (int c = 0; c < 6; ++c) d[c][l] = 0.0;
        d[6][l] = rhoi, d[7][l] = 0.0, d[8][l] = 0.0, d[9][l] = 1.0;
      }
    }
    for (std::size_t g = 0; g < kVectors; ++g) {
      Lanes c[10];
      for (int k = 0; k < 10; ++k) c[k] = Lanes::load(d[k] + g * Lanes::width);
      pairs(sums[g], c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9]);
    }
  }
  const auto total = [&](Lanes Sums::*member) {
    Lanes partial[kVectors];
    for (std::size_t g = 0; g < kVectors; ++g) partial[g] = sums[g].*member;
    return Lanes::sum(partial);
  };
  f.finish(i, Vec3(total(&Sums::px), total(&Sums::py), total(&Sums::pz)),
           Vec3(total(&Sums::lx), total(&Sums::ly), total(&Sums::lz)));
}
