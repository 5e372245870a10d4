// Fast full-atom kernels; see dsrsic/detail/atom_kernel.hpp.
#include "dsrsic/detail/atom_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "dsrsic/detail/multiversion.hpp"
#include "dsrsic/detail/openmp.hpp"
#include "dsrsic/detail/phasor.hpp"
#include "dsrsic/detail/simd4.hpp"

namespace dsrsic::detail {

namespace {

constexpr int kChunk = 256;  // time samples per chunk (fixed: determines the summation order)

struct Chunk {
  int j0, len;
};

inline int n_chunks(int n) { return (n + kChunk - 1) / kChunk; }

// A pass over the working data is ~1.6-3.5 ns per sample (benchmarks/bench_kernels.cpp, 2026-12-20). Inside a
// CPI's team (detail::run_team) a pass is cut into pieces of whole chunks (or block groups) from this many
// samples on (the Table-1 passes, M K' = 16000, are four chunks); a piece costs a claim and, for the
// pieces a member runs, its share of one task per member (~1-2 us in a team of 2, `bench_stages
// --threads 2`), and the caller never waits for a member that has not started (docs/algorithm.md section 7).
constexpr long long kParallelMinSamples = 1 << 12;
// Pieces of a pass over n_items chunks or block groups (DSRSIC_TEAM_PIECES): team_pieces(n_items) from
// kParallelMinSamples on, else one.
inline int pass_pieces(const TimeAxis& plan, int n_items) {
  const bool split = team_tasks() && static_cast<long long>(plan.n_sensors) * plan.n_work >= kParallelMinSamples;
  return split ? team_pieces(n_items) : 1;
}

// The two phasor sequences of the separable phase on samples [j0, j0 + len).
struct Phasors {
  alignas(64) double er[kChunk], ei[kChunk];  // E_j = exp(i psi_0(j))
  alignas(64) double pr[kChunk], pi[kChunk];  // P_j = exp(i phi(j))
};

// The separable phase on the samples n = 0 .. len-1 of chunk c, t = t0 + n dt, as two quadratics in n:
// common = psi_0 = k0 (v t + a t^2/2) and step = phi = k0 d (s0 + w t).
struct ChunkPhases {
  QuadPhase common, step;
};
inline ChunkPhases chunk_phases(const TimeAxis& plan, const Params& u, Chunk c) {
  const double k0 = plan.k0, d = plan.ula.spacing, t0 = plan.time(c.j0), dt = plan.dt;
  const double v = u[2], a = u[3], s0 = u[0], w = u[1];
  return {{k0 * (v * t0 + 0.5 * a * t0 * t0), k0 * dt * (v + a * t0), 0.5 * k0 * a * dt * dt},
          {k0 * d * (s0 + w * t0), k0 * d * w * dt, 0.0}};
}

void make_phasors(const TimeAxis& plan, const Params& u, Chunk c, Phasors& ph) {
  const auto [common, step] = chunk_phases(plan, u, c);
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

// Tiles of four time samples in lane order (dsrsic/detail/simd4.hpp). A chunk is processed tile by tile,
// and within a tile sensor by sensor with the phasor w = E P^m, the data and the accumulators in registers:
// one read (and for the updates one write) of each working sample per pass, no per-sensor arrays.
constexpr int kTile = simd::kLanes;

// The phasors E, P of a chunk in lane order; samples past the chunk's end (the last, partial tile) are 0,
// so that they contribute nothing (their data are read as 0 from a padded copy).
struct LanePhasors {
  int n_tiles = 0, tail = kTile;  // tiles; valid samples of the last tile
  alignas(64) double er[kChunk], ei[kChunk], pr[kChunk], pi[kChunk];
};

// exp(i psi_n) of a quadratic phase on the samples n = 4 t + kLaneSample[k] (k < 4, t < n_tiles) of a chunk,
// in lane order: a four-lane recurrence r_{n+4} = r_n q_n, q_{n+4} = q_n exp(32 i c2) (since
// psi_{n+4} - psi_n = 4 c1 + c2 (8 n + 16)), exactly re-seeded every kLaneResync tiles: each lane takes
// kLaneResync steps between seeds, the same count (and error bound) as the scalar recurrence's kResync.
constexpr int kLaneResync = kResync;
DSRSIC_ALWAYS_INLINE void lane_phasor(const QuadPhase& p, int n_tiles, double* re, double* im) {
  using simd::V4;
  const double s = 32.0 * p.c2;
  const V4 sr = simd::splat(std::cos(s)), si = simd::splat(std::sin(s));
  for (int t0 = 0; t0 < n_tiles; t0 += kLaneResync) {
    const int t1 = std::min(n_tiles, t0 + kLaneResync);
    alignas(32) double r0[kTile], i0[kTile], qr0[kTile], qi0[kTile];
    for (int k = 0; k < kTile; ++k) {
      const double n = kTile * t0 + simd::kLaneSample[k];
      const double ph = p.at(n), dq = 4.0 * p.c1 + p.c2 * (8.0 * n + 16.0);
      r0[k] = std::cos(ph);
      i0[k] = std::sin(ph);
      qr0[k] = std::cos(dq);
      qi0[k] = std::sin(dq);
    }
    V4 rr = simd::load(r0), ri = simd::load(i0), qr = simd::load(qr0), qi = simd::load(qi0);
    for (int t = t0; t < t1; ++t) {
      simd::store(re + kTile * t, rr);
      simd::store(im + kTile * t, ri);
      simd::phasor_step(rr, ri, qr, qi, sr, si);
    }
  }
}

// E and P of chunk c (make_phasors' sequences) in lane order, 0 past the chunk's end.
DSRSIC_ALWAYS_INLINE void make_lane_phasors(const TimeAxis& plan, const Params& u, Chunk c, LanePhasors& lp) {
  const auto [common, step] = chunk_phases(plan, u, c);
  lp.n_tiles = (c.len + kTile - 1) / kTile;
  lp.tail = c.len - (lp.n_tiles - 1) * kTile;
  lane_phasor(common, lp.n_tiles, lp.er, lp.ei);
  lane_phasor(step, lp.n_tiles, lp.pr, lp.pi);
  for (int k = 0; k < kTile; ++k)
    if (kTile * (lp.n_tiles - 1) + simd::kLaneSample[k] >= c.len) {
      const int i = kTile * (lp.n_tiles - 1) + k;
      lp.er[i] = lp.ei[i] = lp.pr[i] = lp.pi[i] = 0.0;
    }
}

// Zero-padded copy of the last, partial tile of every sensor (8 doubles per sensor), and its write-back.
struct TailTile {
  std::vector<double> buf;
  void load(const CMatrix& r, int j, int valid) {
    const int M = static_cast<int>(r.rows());
    buf.assign(static_cast<std::size_t>(M) * 2 * kTile, 0.0);
    for (int m = 0; m < M; ++m)
      std::memcpy(buf.data() + 2 * kTile * m, r.row(m).data() + j, sizeof(double) * 2 * valid);
  }
  void store(CMatrix& r, int j, int valid) const {
    for (int m = 0; m < static_cast<int>(r.rows()); ++m)
      std::memcpy(reinterpret_cast<double*>(r.row(m).data() + j), buf.data() + 2 * kTile * m,
                  sizeof(double) * 2 * valid);
  }
};

// The tile t of every sensor: rows(m) points at sensor m's four interleaved samples.
struct Rows {
  double* p0;
  std::ptrdiff_t stride;
  DSRSIC_ALWAYS_INLINE double* operator()(int m) const { return p0 + stride * m; }
};

// The tiles of chunk c: the data in place for the full tiles, a zero-padded copy for a partial last tile
// (written back by done() when the pass writes). Usage: for t < n_tiles { Rows x = at(t); ...; done(t); }.
class Tiles {
 public:
  DSRSIC_ALWAYS_INLINE Tiles(const CMatrix& r, Chunk c, const LanePhasors& lp, bool write)
      : r_(r), c_(c), lp_(lp), write_(write) {}
  DSRSIC_ALWAYS_INLINE bool partial(int t) const { return t + 1 == lp_.n_tiles && lp_.tail < kTile; }
  DSRSIC_ALWAYS_INLINE Rows at(int t) {
    if (partial(t)) {
      tail_.load(r_, c_.j0 + kTile * t, lp_.tail);
      return {tail_.buf.data(), 2 * kTile};
    }
    double* base = const_cast<double*>(reinterpret_cast<const double*>(r_.data()));
    return {base + 2 * static_cast<std::ptrdiff_t>(c_.j0 + kTile * t), 2 * static_cast<std::ptrdiff_t>(r_.cols())};
  }
  DSRSIC_ALWAYS_INLINE void done(int t) {
    if (write_ && partial(t)) tail_.store(const_cast<CMatrix&>(r_), c_.j0 + kTile * t, lp_.tail);
  }

 private:
  const CMatrix& r_;
  Chunk c_;
  const LanePhasors& lp_;
  bool write_;
  TailTile tail_;
};

// Complex products on split lane vectors.
DSRSIC_ALWAYS_INLINE void cmul(simd::V4 ar, simd::V4 ai, simd::V4 br, simd::V4 bi, simd::V4& cr, simd::V4& ci) {
  cr = ar * br - ai * bi;
  ci = ar * bi + ai * br;
}

// The sensor phasors w_m = E P^m of a tile as two interleaved chains, even and odd sensors, each stepped by
// P^2: half the latency of one chain w_{m+1} = w_m P per sensor.
// The same chains from any seed e and step p (w_m = e p^m): atom_add's update terms (update_chains).
struct SensorChains {
  simd::V4 er, ei, or_, oi, p2r, p2i;
  DSRSIC_ALWAYS_INLINE SensorChains(const LanePhasors& lp, int t)
      : SensorChains(simd::load(lp.er + kTile * t), simd::load(lp.ei + kTile * t), simd::load(lp.pr + kTile * t),
                     simd::load(lp.pi + kTile * t)) {}
  DSRSIC_ALWAYS_INLINE SensorChains(simd::V4 e_r, simd::V4 e_i, simd::V4 pr, simd::V4 pi) : er(e_r), ei(e_i) {
    cmul(er, ei, pr, pi, or_, oi);
    cmul(pr, pi, pr, pi, p2r, p2i);
  }
  DSRSIC_ALWAYS_INLINE void step() {
    simd::V4 r, i;
    cmul(er, ei, p2r, p2i, r, i);
    er = r;
    ei = i;
    cmul(or_, oi, p2r, p2i, r, i);
    or_ = r;
    oi = i;
  }
};

// z = x w for the interleaved tile at p (lane order out).
DSRSIC_ALWAYS_INLINE void tile_product(const double* p, simd::V4 wr, simd::V4 wi, simd::V4& zr, simd::V4& zi) {
  const simd::V4 a = simd::load(p), b = simd::load(p + kTile);
  cmul(simd::lo(a, b), simd::hi(a, b), wr, wi, zr, zi);
}

// Sensor-weighted sums of one tile, S_q = sum_m m^q z_m (q < NQ), z = R w, w = E P^m, in lane order.
// x(m) points at the tile of sensor m (interleaved complex). For NQ > 1 the weights come from running
// sums instead of products (adds instead of multiplies, which are the scarcer unit): after sensors
// 0 .. M-1, A = sum z_m, B = sum_k A_k = sum (M - m) z_m, C = sum_k B_k = sum (M - m)(M - m + 1)/2 z_m, so
//   S_1 = M A - B,  S_2 = M^2 A - 2 M B + 2 C - B
// (exact in exact arithmetic; the rounding is that of terms of size M^2 |z|, ~M^2 eps relative).
template <int NQ>
struct RunningSums {
  simd::V4 ar = simd::splat(0.0), ai = ar, br = ar, bi = ar, cr = ar, ci = ar;
  DSRSIC_ALWAYS_INLINE void take(simd::V4 zr, simd::V4 zi) {
    ar += zr;
    ai += zi;
    if constexpr (NQ > 1) {
      br += ar;
      bi += ai;
    }
    if constexpr (NQ > 2) {
      cr += br;
      ci += bi;
    }
  }
};

template <int NQ>
DSRSIC_ALWAYS_INLINE void tile_sums(int M, Rows x, const LanePhasors& lp, int t, simd::V4 (&sr)[3],
                                    simd::V4 (&si)[3]) {
  using simd::V4;
  SensorChains w(lp, t);
  RunningSums<NQ> rs;
  int m = 0;
  for (; m + 2 <= M; m += 2) {
    V4 zer, zei, zor, zoi;
    tile_product(x(m), w.er, w.ei, zer, zei);
    tile_product(x(m + 1), w.or_, w.oi, zor, zoi);
    rs.take(zer, zei);  // sensor by sensor, for every NQ: S_0 is summed in one order
    rs.take(zor, zoi);
    w.step();
  }
  if (m < M) {  // odd M: the last sensor is on the even chain
    V4 zr, zi;
    tile_product(x(m), w.er, w.ei, zr, zi);
    rs.take(zr, zi);
  }
  [[maybe_unused]] const V4 ar = rs.ar, ai = rs.ai, br = rs.br, bi = rs.bi, cr = rs.cr, ci = rs.ci;
  sr[0] = ar;
  si[0] = ai;
  [[maybe_unused]] const V4 fM = simd::splat(static_cast<double>(M));
  if constexpr (NQ > 1) {
    sr[1] = fM * ar - br;
    si[1] = fM * ai - bi;
  }
  if constexpr (NQ > 2) {
    const V4 two = simd::splat(2.0);
    sr[2] = fM * (fM * ar - two * br) + (two * cr - br);
    si[2] = fM * (fM * ai - two * bi) + (two * ci - bi);
  }
}

}  // namespace

DSRSIC_TARGET_CLONES
void atom_moments(const TimeAxis& plan, const CMatrix& r, const Params& u, std::complex<double> mu[3][5]) {
  using simd::V4;
  const int nc = n_chunks(plan.n_work), M = plan.n_sensors;
  std::vector<std::complex<double>> part(static_cast<std::size_t>(nc) * 15);
  const int width = pass_pieces(plan, nc);
  const auto piece = [&](int k) DSRSIC_INLINE_LAMBDA {
    for (int ic = piece_begin(k, width, nc); ic < piece_begin(k + 1, width, nc); ++ic) {
      const Chunk c{ic * kChunk, std::min(kChunk, plan.n_work - ic * kChunk)};
      LanePhasors lp;
      make_lane_phasors(plan, u, c, lp);
      const double* tp[5];  // t^l of the chunk in lane order (0 past the axis's end)
      for (int l = 0; l < 5; ++l) tp[l] = plan.t_pow_lanes.row(l).data() + c.j0;
      V4 ar[3][5], ai[3][5];
      for (int q = 0; q < 3; ++q)
        for (int l = 0; l < 5; ++l) ar[q][l] = ai[q][l] = simd::splat(0.0);
      Tiles tiles(r, c, lp, false);
      for (int t = 0; t < lp.n_tiles; ++t) {
        V4 sr[3], si[3];
        tile_sums<3>(M, tiles.at(t), lp, t, sr, si);
        for (int l = 0; l < 5; ++l) {  // the 12 moments the gradient and Hessian use
          const V4 tl = simd::load(tp[l] + kTile * t);
          for (int q = 0; q < 3 && q + l <= 4; ++q) {
            ar[q][l] += sr[q] * tl;
            ai[q][l] += si[q] * tl;
          }
        }
      }
      for (int q = 0; q < 3; ++q)
        for (int l = 0; l < 5; ++l)
          part[static_cast<std::size_t>(ic) * 15 + q * 5 + l] = {simd::sum(ar[q][l]), simd::sum(ai[q][l])};
      }
  };
  DSRSIC_TEAM_PIECES(width, piece);
  for (int q = 0; q < 3; ++q)
    for (int l = 0; l < 5; ++l) mu[q][l] = 0.0;
  for (int ic = 0; ic < nc; ++ic)
    for (int q = 0; q < 3; ++q)
      for (int l = 0; l + q <= 4; ++l) mu[q][l] += part[static_cast<std::size_t>(ic) * 15 + q * 5 + l];
}

DSRSIC_TARGET_CLONES
std::complex<double> atom_correlate(const TimeAxis& plan, const CMatrix& r, const Params& u) {
  using simd::V4;
  const int nc = n_chunks(plan.n_work), M = plan.n_sensors;
  std::vector<std::complex<double>> part(nc);
  const int width = pass_pieces(plan, nc);
  const auto piece = [&](int k) DSRSIC_INLINE_LAMBDA {
    for (int ic = piece_begin(k, width, nc); ic < piece_begin(k + 1, width, nc); ++ic) {
      const Chunk c{ic * kChunk, std::min(kChunk, plan.n_work - ic * kChunk)};
      LanePhasors lp;
      make_lane_phasors(plan, u, c, lp);
      V4 ar = simd::splat(0.0), ai = simd::splat(0.0);
      Tiles tiles(r, c, lp, false);
      for (int t = 0; t < lp.n_tiles; ++t) {
        V4 sr[3], si[3];
        tile_sums<1>(M, tiles.at(t), lp, t, sr, si);
        ar += sr[0];
        ai += si[0];
      }
      part[ic] = {simd::sum(ar), simd::sum(ai)};
      }
  };
  DSRSIC_TEAM_PIECES(width, piece);
  std::complex<double> acc = 0.0;
  for (const auto& p : part) acc += p;
  return acc;
}

namespace {

// The update terms y_m = alpha conj(w_m) = alpha conj(E) conj(P)^m of a tile as sensor chains seeded with
// alpha conj(E) and stepped by conj(P): one complex product per sensor (the chain step) instead of two (the
// step and the product with alpha).
DSRSIC_ALWAYS_INLINE SensorChains update_chains(const LanePhasors& lp, int t, simd::V4 alr, simd::V4 ali) {
  const simd::V4 zero = simd::splat(0.0);
  const simd::V4 cr = simd::load(lp.er + kTile * t), ci = zero - simd::load(lp.ei + kTile * t);
  simd::V4 yr, yi;
  cmul(alr, ali, cr, ci, yr, yi);
  return SensorChains(yr, yi, simd::load(lp.pr + kTile * t), zero - simd::load(lp.pi + kTile * t));
}

// x += y on one tile of one sensor (interleaved pair a, b written back), y in lane order.
DSRSIC_ALWAYS_INLINE void add_lanes(double* p, simd::V4 yr, simd::V4 yi, simd::V4& a, simd::V4& b) {
  a = simd::load(p) + simd::lo(yr, yi);
  b = simd::load(p + kTile) + simd::hi(yr, yi);
  simd::store(p, a);
  simd::store(p + kTile, b);
}

}  // namespace

DSRSIC_TARGET_CLONES
double atom_add(const TimeAxis& plan, CMatrix& r, const Params& u, std::complex<double> alpha) {
  using simd::V4;
  const int nc = n_chunks(plan.n_work), M = plan.n_sensors;
  std::vector<double> part(nc);
  const int width = pass_pieces(plan, nc);
  const auto piece = [&](int k) DSRSIC_INLINE_LAMBDA {
    for (int ic = piece_begin(k, width, nc); ic < piece_begin(k + 1, width, nc); ++ic) {
      // vectors are made inside the region: OpenMP's shared-data block does not keep their alignment
      const V4 alr = simd::splat(alpha.real()), ali = simd::splat(alpha.imag());
      const Chunk c{ic * kChunk, std::min(kChunk, plan.n_work - ic * kChunk)};
      LanePhasors lp;
      make_lane_phasors(plan, u, c, lp);
      V4 e = simd::splat(0.0);
      Tiles tiles(r, c, lp, true);
      for (int t = 0; t < lp.n_tiles; ++t) {
        const Rows x = tiles.at(t);
        SensorChains y = update_chains(lp, t, alr, ali);
        int m = 0;
        for (; m + 2 <= M; m += 2) {
          V4 a, b, c, d;
          add_lanes(x(m), y.er, y.ei, a, b);
          add_lanes(x(m + 1), y.or_, y.oi, c, d);
          e += (a * a + b * b) + (c * c + d * d);
          y.step();
        }
        if (m < M) {
          V4 a, b;
          add_lanes(x(m), y.er, y.ei, a, b);
          e += a * a + b * b;
        }
        tiles.done(t);
      }
      part[ic] = simd::sum(e);
      }
  };
  DSRSIC_TEAM_PIECES(width, piece);
  double e = 0.0;
  for (double p : part) e += p;
  return e;
}

namespace {

// One sensor of a compression tile: z = x w (lane order) into dst (added to the block accumulator there when
// kOne: the tile lies in one block), then, when kWrite, the add-back x += beta0 conj(w).
template <bool kOne, bool kWrite>
DSRSIC_ALWAYS_INLINE void compress_sensor(double* px, simd::V4 wr, simd::V4 wi, double* dst, simd::V4 blr,
                                          simd::V4 bli) {
  using simd::V4;
  const V4 va = simd::load(px), vb = simd::load(px + kTile);
  V4 zr, zi;
  cmul(simd::lo(va, vb), simd::hi(va, vb), wr, wi, zr, zi);
  if constexpr (kOne) {
    zr += simd::load(dst);
    zi += simd::load(dst + 4);
  }
  simd::store(dst, zr);
  simd::store(dst + 4, zi);
  if constexpr (kWrite) {
    const V4 yr = blr * wr + bli * wi, yi = bli * wr - blr * wi;
    simd::store(px, va + simd::lo(yr, yi));
    simd::store(px + kTile, vb + simd::hi(yr, yi));
  }
}

// Every sensor of one compression tile, the two phasor chains (even, odd sensors) stepped per pair; dst holds
// 8 doubles per sensor. The branches on the tile's kind are taken once per tile, not per sensor.
template <bool kOne, bool kWrite>
DSRSIC_ALWAYS_INLINE void compress_tile(int M, Rows x, SensorChains w, double* dst, simd::V4 blr, simd::V4 bli) {
  int m = 0;
  for (; m + 2 <= M; m += 2) {
    compress_sensor<kOne, kWrite>(x(m), w.er, w.ei, dst + 8 * m, blr, bli);
    compress_sensor<kOne, kWrite>(x(m + 1), w.or_, w.oi, dst + 8 * (m + 1), blr, bli);
    w.step();
  }
  if (m < M) compress_sensor<kOne, kWrite>(x(m), w.er, w.ei, dst + 8 * m, blr, bli);  // odd M: the even chain
}

// out(m, b) += the lane sums of sensor m's block accumulator (8 doubles per sensor), which is cleared.
DSRSIC_ALWAYS_INLINE void flush_block(double* acc, int M, int b, CMatrix& out) {
  for (int m = 0; m < M; ++m) {
    out(m, b) += std::complex<double>(simd::sum(simd::load(acc + 8 * m)), simd::sum(simd::load(acc + 8 * m + 4)));
    std::fill(acc + 8 * m, acc + 8 * m + 8, 0.0);
  }
}

}  // namespace

DSRSIC_TARGET_CLONES
std::complex<double> atom_compress(const TimeAxis& plan, CMatrix& r, const Params& u0, std::complex<double> beta0,
                                   int block, const TimeAxis& compressed, CMatrix& out,
                                   std::complex<double>* sensor_sums) {
  const int M = plan.n_sensors, nb = plan.n_work / block;
  const bool write_back = beta0 != std::complex<double>(0.0);
  const double br = beta0.real(), bi = beta0.imag();
  out.setZero(M, nb);
  // Groups of whole blocks (at least one block, up to kChunk samples), so that no block straddles two
  // groups: each group writes only its own blocks, and sums in a fixed order. A group length that is a
  // multiple of the tile is preferred (no partial tiles inside the data). The grouping depends on the
  // sizes alone (the Table-1 K' = 1000, D_c = 25: five groups of 200 samples, the pieces of a team).
  int blocks_per_group = std::max(1, kChunk / block);
  for (int g = blocks_per_group; g >= 1; --g)
    if (g * block % kTile == 0) {
      blocks_per_group = g;
      break;
    }
  const int n_groups = (nb + blocks_per_group - 1) / blocks_per_group;
  using simd::V4;
  const int width = pass_pieces(plan, n_groups);
  const auto piece = [&](int k) DSRSIC_INLINE_LAMBDA {
    const int Ms = M, bs = block;  // locals: not re-read through the lambda's references in the tile loop
    for (int ig = piece_begin(k, width, n_groups); ig < piece_begin(k + 1, width, n_groups); ++ig) {
      // vectors are made inside the region: OpenMP's shared-data block does not keep their alignment
      const V4 blr = simd::splat(br), bli = simd::splat(bi);
      const int b_end = std::min(nb, (ig + 1) * blocks_per_group);
      const int j_end = b_end * bs;
      // per sensor: the running sum of the current block and the tile's products z, (re, im) lanes of 4; on
      // the stack up to kStackSensors sensors (no allocation per group: 5 groups per Table-1 pass)
      constexpr int kStackSensors = 32;
      alignas(32) double stack_buf[2 * 8 * kStackSensors];
      std::vector<double> heap_buf(Ms > kStackSensors ? 16 * static_cast<std::size_t>(Ms) : 0);
      double* const ap = Ms > kStackSensors ? heap_buf.data() : stack_buf;
      double* const zp = ap + 8 * static_cast<std::ptrdiff_t>(Ms);
      std::fill(ap, ap + 8 * static_cast<std::ptrdiff_t>(Ms), 0.0);
      // the block of the current tile's first sample and the sample where the next block starts, advanced
      // tile by tile (no division per tile)
      int b_cur = ig * blocks_per_group, next_edge = (b_cur + 1) * bs;
      for (int j0 = ig * blocks_per_group * bs; j0 < j_end; j0 += kChunk) {
        const Chunk c{j0, std::min(kChunk, j_end - j0)};
        LanePhasors lp;
        make_lane_phasors(plan, u0, c, lp);
        Tiles tiles(r, c, lp, write_back);
        for (int t = 0; t < lp.n_tiles; ++t) {
          const Rows x = tiles.at(t);
          // the tile's samples j .. j + valid - 1 fall into blocks b_first .. b_last; `edge` is where the
          // block after b_last starts
          const int j = c.j0 + kTile * t, valid = t + 1 == lp.n_tiles ? lp.tail : kTile;
          while (j >= next_edge) {
            ++b_cur;
            next_edge += bs;
          }
          const int b_first = b_cur;
          int b_last = b_first, edge = next_edge;
          while (j + valid > edge) {
            ++b_last;
            edge += bs;
          }
          const bool one_block = b_first == b_last;
          // z = R w before the write-back R += beta0 conj(w): into the block sums directly when the tile lies
          // in one block, else kept for the per-block masks below
          const SensorChains w(lp, t);
          if (one_block) {
            if (write_back) compress_tile<true, true>(Ms, x, w, ap, blr, bli);
            else compress_tile<true, false>(Ms, x, w, ap, blr, bli);
          } else {
            if (write_back) compress_tile<false, true>(Ms, x, w, zp, blr, bli);
            else compress_tile<false, false>(Ms, x, w, zp, blr, bli);
            int lane_edge = b_first * bs;  // first sample of block bk
            for (int bk = b_first; bk <= b_last; ++bk, lane_edge += bs) {
              alignas(32) double mk[kTile];
              for (int q = 0; q < kTile; ++q) {
                const int n = simd::kLaneSample[q];
                mk[q] = n < valid && j + n >= lane_edge && j + n < lane_edge + bs ? 1.0 : 0.0;
              }
              const V4 mask = simd::load(mk);
              for (int i = 0; i < 2 * Ms; ++i)
                simd::store(ap + 4 * i, simd::load(ap + 4 * i) + simd::load(zp + 4 * i) * mask);
              if (bk < b_last) flush_block(ap, Ms, bk, out);
            }
          }
          if (j + valid == edge) flush_block(ap, Ms, b_last, out);
          tiles.done(t);
        }
      }
    }
  };
  DSRSIC_TEAM_PIECES(width, piece);
  // Back to the absolute frame on the block centres: out *= exp(-i psi_m(tau_b; u0)), after adding beta0
  // per sample of the block (the added atom in the de-rotated frame).
  const std::complex<double> added = beta0 * static_cast<double>(block);
  std::complex<double> c_start = 0.0;  // in the de-rotated frame, sensor by sensor, block by block
  for (int m = 0; m < M; ++m) {
    std::complex<double> row = 0.0;
    for (int b = 0; b < nb; ++b) {
      c_start += out(m, b) + added;
      row += out(m, b) + added;
    }
    if (sensor_sums) sensor_sums[m] = row;
  }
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
