// Fast full-atom kernels; see dsrsic/detail/atom_kernel.hpp.
#include "dsrsic/detail/atom_kernel.hpp"

#include <algorithm>
#include <vector>

#include "dsrsic/detail/multiversion.hpp"
#include "dsrsic/detail/phasor.hpp"

namespace dsrsic::detail {

namespace {

constexpr int kChunk = 256;  // time samples per chunk (fixed: determines the summation order)

struct Chunk {
  int j0, len;
};

inline int n_chunks(int n) { return (n + kChunk - 1) / kChunk; }

// A pass over the working data is ~2-4 ns per sample: below this many samples an OpenMP region costs more
// than it saves, and a spinning team suffers badly when another process holds a core (measured on the
// shared 2-core machine with the Table-1 passes, M K' = 16000, in parallel: one CPI on 2 threads took a
// median 232 ms against 2.9 ms on 1 thread; idle, the fastest 2-thread CPI was 1.3 x faster).
constexpr long long kParallelMinSamples = 1 << 17;
inline bool worth_threads(const TimeAxis& plan) {
  return plan.n_threads > 1 && static_cast<long long>(plan.n_sensors) * plan.n_work >= kParallelMinSamples;
}

// The two phasor sequences of the separable phase on samples [j0, j0 + len).
struct Phasors {
  alignas(64) double er[kChunk], ei[kChunk];  // E_j = exp(i psi_0(j))
  alignas(64) double pr[kChunk], pi[kChunk];  // P_j = exp(i phi(j))
};

void make_phasors(const TimeAxis& plan, const Params& u, Chunk c, Phasors& ph) {
  const double k0 = plan.k0, d = plan.ula.spacing, t0 = plan.time(c.j0), dt = plan.dt;
  const double v = u[2], a = u[3], s0 = u[0], w = u[1];
  // psi_0 = k0 (v t + a t^2/2) with t = t0 + n dt, n = 0 .. len-1
  const QuadPhase common{k0 * (v * t0 + 0.5 * a * t0 * t0), k0 * dt * (v + a * t0), 0.5 * k0 * a * dt * dt};
  const QuadPhase step{k0 * d * (s0 + w * t0), k0 * d * w * dt, 0.0};
  std::complex<double> buf[kChunk];
  quad_phasor(common, c.len, buf);
  for (int n = 0; n < c.len; ++n) {
    ph.er[n] = buf[n].real();
    ph.ei[n] = buf[n].imag();
  }
  quad_phasor(step, c.len, buf);
  for (int n = 0; n < c.len; ++n) {
    ph.pr[n] = buf[n].real();
    ph.pi[n] = buf[n].imag();
  }
}

// w <- E (the sensor-0 phasor of the chunk).
DSRSIC_ALWAYS_INLINE void first_sensor(const Phasors& ph, int len, double* wr, double* wi) {
  for (int n = 0; n < len; ++n) {
    wr[n] = ph.er[n];
    wi[n] = ph.ei[n];
  }
}

// w <- w P (the phasor of the next sensor).
DSRSIC_ALWAYS_INLINE void next_sensor(const Phasors& ph, int len, double* wr, double* wi) {
  for (int n = 0; n < len; ++n) {
    const double a = wr[n] * ph.pr[n] - wi[n] * ph.pi[n];
    const double b = wr[n] * ph.pi[n] + wi[n] * ph.pr[n];
    wr[n] = a;
    wi[n] = b;
  }
}

// Per-chunk sensor sums S_i[n] = sum_m m^i z_mn (i < NQ <= 3) with z = R e^{i psi}; atom_correlate needs
// only S_0 (NQ = 1), the moments all three.
struct SensorSums {
  alignas(64) double r[3][kChunk], i[3][kChunk];
};

// The sensor sums of chunk ic of the atom at u; returns the chunk.
template <int NQ>
DSRSIC_ALWAYS_INLINE Chunk sensor_sums(const TimeAxis& plan, const CMatrix& r, const Params& u, int ic, SensorSums& s) {
  static_assert(NQ >= 1 && NQ <= 3, "sensor_sums: 1 to 3 sensor moments");
  const Chunk c{ic * kChunk, std::min(kChunk, plan.n_work - ic * kChunk)};
  Phasors ph;
  make_phasors(plan, u, c, ph);
  alignas(64) double wr[kChunk], wi[kChunk];
  const int len = c.len;
  for (int n = 0; n < len; ++n) {
    wr[n] = ph.er[n];
    wi[n] = ph.ei[n];
    for (int q = 0; q < NQ; ++q) s.r[q][n] = s.i[q][n] = 0.0;
  }
  for (int m = 0; m < plan.n_sensors; ++m) {
    const double* x = reinterpret_cast<const double*>(r.row(m).data() + c.j0);
    [[maybe_unused]] const double fm = m, fm2 = static_cast<double>(m) * m;
    if (m > 0) {
      next_sensor(ph, len, wr, wi);
    }
    for (int n = 0; n < len; ++n) {
      const double xr = x[2 * n], xi = x[2 * n + 1];
      const double zr = xr * wr[n] - xi * wi[n];
      const double zi = xr * wi[n] + xi * wr[n];
      s.r[0][n] += zr;
      s.i[0][n] += zi;
      if constexpr (NQ > 1) {
        s.r[1][n] += fm * zr;
        s.i[1][n] += fm * zi;
      }
      if constexpr (NQ > 2) {
        s.r[2][n] += fm2 * zr;
        s.i[2][n] += fm2 * zi;
      }
    }
  }
  return c;
}

}  // namespace

DSRSIC_TARGET_CLONES
void atom_moments(const TimeAxis& plan, const CMatrix& r, const Params& u, std::complex<double> mu[3][5]) {
  const int nc = n_chunks(plan.n_work);
  std::vector<std::complex<double>> part(static_cast<std::size_t>(nc) * 15);
#pragma omp parallel for schedule(static) num_threads(plan.n_threads) if (worth_threads(plan))
  for (int ic = 0; ic < nc; ++ic) {
    SensorSums s;
    const Chunk c = sensor_sums<3>(plan, r, u, ic, s);
    for (int q = 0; q < 3; ++q)
      for (int l = 0; l <= 4 - q; ++l) {  // the 12 moments the gradient and Hessian use
        const double* tp = plan.t_pow.row(l).data() + c.j0;
        // four interleaved partial sums: vectorisable, and a fixed summation order
        double ar[4] = {0, 0, 0, 0}, ai[4] = {0, 0, 0, 0};
        int n = 0;
        for (; n + 4 <= c.len; n += 4)
          for (int k = 0; k < 4; ++k) {
            ar[k] += s.r[q][n + k] * tp[n + k];
            ai[k] += s.i[q][n + k] * tp[n + k];
          }
        for (; n < c.len; ++n) {
          ar[0] += s.r[q][n] * tp[n];
          ai[0] += s.i[q][n] * tp[n];
        }
        part[static_cast<std::size_t>(ic) * 15 + q * 5 + l] = {(ar[0] + ar[1]) + (ar[2] + ar[3]),
                                                              (ai[0] + ai[1]) + (ai[2] + ai[3])};
      }
  }
  for (int q = 0; q < 3; ++q)
    for (int l = 0; l < 5; ++l) mu[q][l] = 0.0;
  for (int ic = 0; ic < nc; ++ic)
    for (int q = 0; q < 3; ++q)
      for (int l = 0; l < 5; ++l) mu[q][l] += part[static_cast<std::size_t>(ic) * 15 + q * 5 + l];
}

DSRSIC_TARGET_CLONES
std::complex<double> atom_correlate(const TimeAxis& plan, const CMatrix& r, const Params& u) {
  const int nc = n_chunks(plan.n_work);
  std::vector<std::complex<double>> part(nc);
#pragma omp parallel for schedule(static) num_threads(plan.n_threads) if (worth_threads(plan))
  for (int ic = 0; ic < nc; ++ic) {
    SensorSums s;
    const Chunk c = sensor_sums<1>(plan, r, u, ic, s);
    double ar = 0, ai = 0;
    for (int n = 0; n < c.len; ++n) {
      ar += s.r[0][n];
      ai += s.i[0][n];
    }
    part[ic] = {ar, ai};
  }
  std::complex<double> acc = 0.0;
  for (const auto& p : part) acc += p;
  return acc;
}

DSRSIC_TARGET_CLONES
double atom_add(const TimeAxis& plan, CMatrix& r, const Params& u, std::complex<double> alpha) {
  const int nc = n_chunks(plan.n_work);
  std::vector<double> part(nc);
  const double ar = alpha.real(), ai = alpha.imag();
#pragma omp parallel for schedule(static) num_threads(plan.n_threads) if (worth_threads(plan))
  for (int ic = 0; ic < nc; ++ic) {
    const Chunk c{ic * kChunk, std::min(kChunk, plan.n_work - ic * kChunk)};
    Phasors ph;
    make_phasors(plan, u, c, ph);
    alignas(64) double wr[kChunk], wi[kChunk];
    first_sensor(ph, c.len, wr, wi);
    double e = 0.0;
    for (int m = 0; m < plan.n_sensors; ++m) {
      double* x = reinterpret_cast<double*>(r.row(m).data() + c.j0);
      if (m > 0) {
        next_sensor(ph, c.len, wr, wi);
      }
      for (int n = 0; n < c.len; ++n) {
        // x += alpha * conj(w)
        const double nr = x[2 * n] + ar * wr[n] + ai * wi[n];
        const double ni = x[2 * n + 1] + ai * wr[n] - ar * wi[n];
        x[2 * n] = nr;
        x[2 * n + 1] = ni;
        e += nr * nr + ni * ni;
      }
    }
    part[ic] = e;
  }
  double e = 0.0;
  for (double p : part) e += p;
  return e;
}

DSRSIC_TARGET_CLONES
std::complex<double> atom_compress(const TimeAxis& plan, CMatrix& r, const Params& u0, std::complex<double> beta0,
                                   int block, const TimeAxis& compressed, CMatrix& out) {
  const int M = plan.n_sensors, nb = plan.n_work / block;
  const bool write_back = beta0 != std::complex<double>(0.0);
  const double br = beta0.real(), bi = beta0.imag();
  out.setZero(M, nb);
  // Groups of whole blocks (at least one block, about kChunk samples), so that no block straddles two
  // groups: each group writes only its own blocks, and sums in a fixed order (sub-chunks of <= kChunk).
  const int blocks_per_group = std::max(1, kChunk / block);
  const int n_groups = (nb + blocks_per_group - 1) / blocks_per_group;
#pragma omp parallel for schedule(static) num_threads(plan.n_threads) if (worth_threads(plan))
  for (int ig = 0; ig < n_groups; ++ig) {
    const int b_end = std::min(nb, (ig + 1) * blocks_per_group);
    const int j_end = b_end * block;
    for (int j0 = ig * blocks_per_group * block; j0 < j_end; j0 += kChunk) {
      const Chunk c{j0, std::min(kChunk, j_end - j0)};
      Phasors ph;
      make_phasors(plan, u0, c, ph);
      alignas(64) double wr[kChunk], wi[kChunk], zr[kChunk], zi[kChunk];
      first_sensor(ph, c.len, wr, wi);
      for (int m = 0; m < M; ++m) {
        double* x = reinterpret_cast<double*>(r.row(m).data() + c.j0);
        if (m > 0) {
          next_sensor(ph, c.len, wr, wi);
        }
        for (int n = 0; n < c.len; ++n) {  // z = R w (before the write-back), vectorisable
          const double xr = x[2 * n], xi = x[2 * n + 1];
          zr[n] = xr * wr[n] - xi * wi[n];
          zi[n] = xr * wi[n] + xi * wr[n];
        }
        if (write_back) {
          for (int n = 0; n < c.len; ++n) {  // R += beta0 conj(w): target added back
            x[2 * n] += br * wr[n] + bi * wi[n];
            x[2 * n + 1] += bi * wr[n] - br * wi[n];
          }
        }
        // block segments of the chunk: [n, end) lies in block (j0 + n) / block; four interleaved partial
        // sums (a fixed order) instead of one latency-bound chain
        for (int n = 0; n < c.len;) {
          const int b = (c.j0 + n) / block;
          const int end = std::min(c.len, (b + 1) * block - c.j0);
          double sr[4] = {0, 0, 0, 0}, si[4] = {0, 0, 0, 0};
          for (; n + 4 <= end; n += 4)
            for (int k = 0; k < 4; ++k) {
              sr[k] += zr[n + k];
              si[k] += zi[n + k];
            }
          for (; n < end; ++n) {
            sr[0] += zr[n];
            si[0] += zi[n];
          }
          out(m, b) += std::complex<double>((sr[0] + sr[1]) + (sr[2] + sr[3]), (si[0] + si[1]) + (si[2] + si[3]));
        }
      }
    }
  }
  // Back to the absolute frame on the block centres: out *= exp(-i psi_m(tau_b; u0)), after adding beta0
  // per sample of the block (the added atom in the de-rotated frame).
  const std::complex<double> added = beta0 * static_cast<double>(block);
  std::complex<double> c_start = 0.0;  // in the de-rotated frame, sensor by sensor, block by block
  for (int m = 0; m < M; ++m)
    for (int b = 0; b < nb; ++b) c_start += out(m, b) + added;
  for (int b0 = 0; b0 < nb; b0 += kChunk) {
    const Chunk c{b0, std::min(kChunk, nb - b0)};
    Phasors ph;
    make_phasors(compressed, u0, c, ph);
    alignas(64) double wr[kChunk], wi[kChunk];
    first_sensor(ph, c.len, wr, wi);
    for (int m = 0; m < M; ++m) {
      if (m > 0) {
        next_sensor(ph, c.len, wr, wi);
      }
      for (int n = 0; n < c.len; ++n) {
        const std::complex<double> z = out(m, c.j0 + n) + added;
        out(m, c.j0 + n) = {z.real() * wr[n] + z.imag() * wi[n], z.imag() * wr[n] - z.real() * wi[n]};
      }
    }
  }
  return c_start;
}

}  // namespace dsrsic::detail
