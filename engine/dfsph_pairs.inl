// The pair loops of the DFSPH passes, written once for the lane type `Lanes` of the namespace
// that includes this file: engine/dfsph.cpp includes it once with Lanes2 (baseline x86-64) and
// once with Lanes4 (AVX2). As engine/sph_pairs.inl: a group of kLanes entries at a time, as
// kVectors vectors of Lanes::width pairs, entry s + l into partial sum l; the last group padded
// with x_ij = 0, v_ij = 0 and g_ij = 0, which add nothing.

constexpr std::size_t kVectors = kLanes / Lanes::width;

// The density change D_i(v) = m sum_j g_ij (v_i - v_j) . x_ij (the wall term apart), and with
// `kFactors` also S_i = m sum_j g_ij x_ij and Q_i = m^2 sum_j |g_ij x_ij|^2 (and g_ij into the
// cache; without, g_ij from it).
template <bool kFactors>
RateSums rate(const Pass& f, std::size_t i) {
  const Vec3 xi = f.p.position[i];
  const double* own = f.velocity + 3 * i;
  const Vec3 vi(own[0], own[1], own[2]);
  const NeighbourList list = f.nl.of(i);
  float* const cache = f.gradient + f.nl.offset[i];
  const Lanes zero = Lanes::all(0.0), one = Lanes::all(1.0), two = Lanes::all(2.0);
  const Lanes three = Lanes::all(3.0), three_quarters = Lanes::all(0.75);
  const Lanes inv_h = Lanes::all(f.kernel.inv_h), h2 = Lanes::all(f.kernel.h2);
  const Lanes sigma_inv_h = Lanes::all(f.kernel.sigma_inv_h);
  const Lanes x_i = Lanes::all(xi[0]), y_i = Lanes::all(xi[1]), z_i = Lanes::all(xi[2]);
  const Lanes u_i = Lanes::all(vi[0]), v_i = Lanes::all(vi[1]), w_i = Lanes::all(vi[2]);
  Lanes d[kVectors], sx[kVectors], sy[kVectors], sz[kVectors], q[kVectors];
  for (std::size_t g = 0; g < kVectors; ++g) d[g] = sx[g] = sy[g] = sz[g] = q[g] = zero;
  const std::size_t n = list.size();
  // Entries s .. into partials g; dx.. are x_i - x_j, du.. v_i - v_j.
  const auto pairs = [&](std::size_t g, std::size_t s, Lanes dx, Lanes dy, Lanes dz, Lanes du,
                         Lanes dv, Lanes dw) {
    const Lanes u = du * dx + dv * dy + dw * dz;
    const std::size_t real = s < n ? n - s : 0;  // entries that are not padding
    float* const at = cache + std::min(s, n);    // (not past the list's end)
    if constexpr (kFactors) {
      const Lanes r2 = dx * dx + dy * dy + dz * dz;
      // PairKernel::gradient_over_r.
      const Lanes r = sqrt(positive_or(r2, h2));
      const Lanes qr = r * inv_h;
      const Lanes t = max(two - qr, zero), sr = max(one - qr, zero);
      const Lanes gr = sigma_inv_h * (three * sr * sr - three_quarters * t * t) / r;
      gr.store_floats(at, real);
      d[g] = d[g] + gr * u;
      sx[g] = sx[g] + gr * dx, sy[g] = sy[g] + gr * dy, sz[g] = sz[g] + gr * dz;
      q[g] = q[g] + gr * gr * r2;
    } else {
      d[g] = d[g] + Lanes::load_floats(at, real) * u;
    }
  };
  std::size_t s = 0;
  std::uint32_t chunk[NeighbourList::kChunk];
  for (; s + kLanes <= n; s += kLanes) {
    if (s % NeighbourList::kChunk == 0)
      list.copy_indices(s, std::min(NeighbourList::kChunk, n - s), chunk);
    for (std::size_t g = 0; g < kVectors; ++g) {
      const std::uint32_t* const j = chunk + s % NeighbourList::kChunk + g * Lanes::width;
      Lanes xj, yj, zj, uj, vj, wj;
      Lanes::gather3(f.position, j, xj, yj, zj);
      Lanes::gather3(f.velocity, j, uj, vj, wj);
      pairs(g, s + g * Lanes::width, x_i - xj, y_i - yj, z_i - zj, u_i - uj, v_i - vj, w_i - wj);
    }
  }
  if (s < n) {
    double c[6][kLanes];
    tail_differences(f.position, list, s, xi, c);
    tail_differences(f.velocity, list, s, vi, c + 3);
    for (std::size_t g = 0; g < kVectors; ++g) {
      const std::size_t o = g * Lanes::width;
      pairs(g, s + o, Lanes::load(c[0] + o), Lanes::load(c[1] + o), Lanes::load(c[2] + o),
            Lanes::load(c[3] + o), Lanes::load(c[4] + o), Lanes::load(c[5] + o));
    }
  }
  return {Lanes::sum(d), Vec3(Lanes::sum(sx), Lanes::sum(sy), Lanes::sum(sz)), Lanes::sum(q)};
}

// The pressure acceleration's pair sum: sum_j g_ij (pi_i + pi_j) x_ij, g from the cache.
Vec3 pressure(const Pass& f, const double* pi, std::size_t i) {
  const Vec3 xi = f.p.position[i];
  const NeighbourList list = f.nl.of(i);
  const float* const cache = f.gradient + f.nl.offset[i];
  const Lanes zero = Lanes::all(0.0);
  const Lanes x_i = Lanes::all(xi[0]), y_i = Lanes::all(xi[1]), z_i = Lanes::all(xi[2]);
  const Lanes pi_i = Lanes::all(pi[i]);
  Lanes ax[kVectors], ay[kVectors], az[kVectors];
  for (std::size_t g = 0; g < kVectors; ++g) ax[g] = ay[g] = az[g] = zero;
  const std::size_t n = list.size();
  const auto pairs = [&](std::size_t g, std::size_t s, Lanes dx, Lanes dy, Lanes dz, Lanes pi_j) {
    const Lanes g_ij = Lanes::load_floats(cache + std::min(s, n), s < n ? n - s : 0);
    const Lanes scalar = g_ij * (pi_i + pi_j);
    ax[g] = ax[g] + scalar * dx, ay[g] = ay[g] + scalar * dy, az[g] = az[g] + scalar * dz;
  };
  std::size_t s = 0;
  std::uint32_t chunk[NeighbourList::kChunk];
  for (; s + kLanes <= n; s += kLanes) {
    if (s % NeighbourList::kChunk == 0)
      list.copy_indices(s, std::min(NeighbourList::kChunk, n - s), chunk);
    for (std::size_t g = 0; g < kVectors; ++g) {
      const std::uint32_t* const j = chunk + s % NeighbourList::kChunk + g * Lanes::width;
      Lanes xj, yj, zj;
      Lanes::gather3(f.position, j, xj, yj, zj);
      pairs(g, s + g * Lanes::width, x_i - xj, y_i - yj, z_i - zj, Lanes::gather(pi, j));
    }
  }
  if (s < n) {
    double c[3][kLanes], pj[kLanes];  // padding: g = 0 and x_ij = 0, so pi_j = 0 adds nothing
    tail_differences(f.position, list, s, xi, c);
    for (std::size_t l = 0; l < kLanes; ++l) pj[l] = s + l < n ? pi[list[s + l]] : 0.0;
    for (std::size_t g = 0; g < kVectors; ++g) {
      const std::size_t o = g * Lanes::width;
      pairs(g, s + o, Lanes::load(c[0] + o), Lanes::load(c[1] + o), Lanes::load(c[2] + o),
            Lanes::load(pj + o));
    }
  }
  return Vec3(Lanes::sum(ax), Lanes::sum(ay), Lanes::sum(az));
}
