// Sparse symmetric indefinite LDLᵀ with dynamic minimum-degree threshold pivoting (see
// kkt_ldl.hpp), and its MA27 entry points for Ipopt.
#include "participants/lib/ldl/kkt_ldl.hpp"

#include <HSLLoader.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <mutex>

namespace vlrr::ldl {

namespace {

constexpr int kMagic = 0x4c444c31;  // "LDL1"
constexpr int kHeader = 8;          // iw: magic, n, nz (dense offset in a), steps, records begin, end
// A pivot is zero when |pivot| <= kZeroRel × the largest entry of its row in the input
// (cancellation noise); not relative to the whole matrix: interior-point barrier terms make
// some rows 1e10 larger than others.
constexpr double kZeroRel = 1e-15;

using Word = std::uint64_t;

// Scratch of one factorisation (reused per thread: no allocation after the first call of a size).
struct Scratch {
  std::vector<Word> adj;  // n × words bitsets of the current off-diagonal pattern
  std::vector<int> degree, done, list, list2;
  std::vector<double> col_p, col_q, scale;
  std::vector<Word> union_row;
  // Candidate 1×1 pivots by current degree (doubly linked buckets); nodes with a zero
  // diagonal are kept out until an update makes it nonzero.
  std::vector<int> head, next, prev, in_bucket, parked;
  int min_degree = 0;
  void insert(int i, int d) {
    next[i] = head[d];
    prev[i] = -1;
    if (head[d] >= 0) prev[head[d]] = i;
    head[d] = i;
    in_bucket[i] = d;
    min_degree = std::min(min_degree, d);
  }
  void erase(int i) {
    const int d = in_bucket[i];
    if (d < 0) return;
    if (prev[i] >= 0) next[prev[i]] = next[i];
    else head[d] = next[i];
    if (next[i] >= 0) prev[next[i]] = prev[i];
    in_bucket[i] = -1;
  }
};

inline void set_bit(Word* row, int j) { row[j >> 6] |= Word{1} << (j & 63); }
inline void clear_bit(Word* row, int j) { row[j >> 6] &= ~(Word{1} << (j & 63)); }

// Portable bit count (without -mpopcnt, __builtin_popcountll is a library call).
inline int popcount(const Word* row, int words) {
  int c = 0;
  for (int w = 0; w < words; ++w) {
    Word v = row[w];
    v = v - ((v >> 1) & 0x5555555555555555ULL);
    v = (v & 0x3333333333333333ULL) + ((v >> 2) & 0x3333333333333333ULL);
    v = (v + (v >> 4)) & 0x0f0f0f0f0f0f0f0fULL;
    c += static_cast<int>((v * 0x0101010101010101ULL) >> 56);
  }
  return c;
}

// Indices of the set bits of row (ascending) into out; returns the count.
inline int bits(const Word* row, int words, int* out) {
  int c = 0;
  for (int w = 0; w < words; ++w) {
    Word v = row[w];
    while (v) {
      out[c++] = (w << 6) + __builtin_ctzll(v);
      v &= v - 1;
    }
  }
  return c;
}

// One factorisation, step by step: assemble the dense matrix and its pattern, then pick and
// eliminate pivots (1×1 by least degree, else 2×2) until none is left or the rest is zero.
// Each elimination appends a record to iw (kind, p, q, the pattern's size and indices) and
// the pivot block's inverse to dinv.
class Factorization {
 public:
  Factorization(int n, Scratch& s, double* M, double* dinv, int* rec, double u)
      : n_(n), words_((n + 63) / 64), s_(s), M_(M), dinv_(dinv), rec_(rec), u_(u), remaining_(n) {}

  // The dense symmetric matrix behind the input values, its off-diagonal pattern, the
  // degrees and the zero threshold of every row.
  void assemble(int nz, const int* irn, const int* jcn, const double* a) {
    // Only entries in the current pattern are ever read, so only those are cleared: the
    // input positions here, fill positions when the pattern grows.
    for (int i = 0; i < n_; ++i) at(i, i) = 0.0;
    for (int e = 0; e < nz; ++e) {
      const int i = irn[e] - 1, j = jcn[e] - 1;
      at(i, j) = 0.0;
      at(j, i) = 0.0;
    }
    for (int e = 0; e < nz; ++e) {
      const int i = irn[e] - 1, j = jcn[e] - 1;
      const double v = a[e];
      if (i == j) {
        at(i, i) += v;
      } else {
        at(i, j) += v;
        at(j, i) += v;
        if (v != 0.0) {
          set_bit(row(i), j);
          set_bit(row(j), i);
        }
      }
    }
    for (int i = 0; i < n_; ++i) {
      s_.degree[static_cast<std::size_t>(i)] = popcount(row(i), words_);
      const int c = bits(row(i), words_, s_.list.data());
      double m = std::abs(at(i, i));
      for (int k = 0; k < c; ++k) m = std::max(m, std::abs(at(i, s_.list[static_cast<std::size_t>(k)])));
      s_.scale[static_cast<std::size_t>(i)] = std::max(kZeroRel * m, 1e-300);
    }
  }

  // Every row with a nonzero diagonal in its degree's bucket.
  void init_buckets() {
    s_.head.assign(static_cast<std::size_t>(n_) + 1, -1);
    s_.next.assign(static_cast<std::size_t>(n_), -1);
    s_.prev.assign(static_cast<std::size_t>(n_), -1);
    s_.in_bucket.assign(static_cast<std::size_t>(n_), -1);
    s_.parked.clear();
    s_.min_degree = n_;
    for (int i = n_ - 1; i >= 0; --i)
      if (!is_zero(i, at(i, i))) s_.insert(i, s_.degree[static_cast<std::size_t>(i)]);
  }

  // Eliminates until done; the result's status is 3 when the rest was numerically zero.
  LdlResult run() {
    while (remaining_ > 0) {
      const int p = pick_1x1();
      if (p >= 0) {
        eliminate_1x1(p);
        continue;
      }
      int q = -1, pp = -1;
      double inv[3] = {0, 0, 0};
      if (!pick_2x2(pp, q, inv)) {
        record_rest_as_zero();
        res_.status = 3;
        break;
      }
      eliminate_2x2(pp, q, inv);
    }
    return res_;
  }

  int steps() const { return steps_; }
  int* end() const { return rec_; }

 private:
  double& at(int i, int j) { return M_[static_cast<std::size_t>(i) * n_ + j]; }
  Word* row(int i) { return s_.adj.data() + static_cast<std::size_t>(i) * words_; }
  bool is_zero(int i, double v) const { return std::abs(v) <= s_.scale[static_cast<std::size_t>(i)]; }

  // The largest |entry| of column p off the diagonal, row `skip` aside.
  double colmax(int p, int skip) {
    double m = 0.0;
    const int c = bits(row(p), words_, s_.list2.data());
    for (int k = 0; k < c; ++k) {
      const int i = s_.list2[static_cast<std::size_t>(k)];
      if (i != skip) m = std::max(m, std::abs(at(i, p)));
    }
    return m;
  }

  // After an elimination: the neighbours' degrees and diagonals changed.
  void refresh(const int* L, int c, bool count) {
    for (int k = 0; k < c; ++k) {
      const int i = L[k];
      s_.erase(i);
      if (count) s_.degree[static_cast<std::size_t>(i)] = popcount(row(i), words_);
      if (!is_zero(i, at(i, i))) s_.insert(i, s_.degree[static_cast<std::size_t>(i)]);
    }
    for (int i : s_.parked)
      if (!s_.done[static_cast<std::size_t>(i)] && s_.in_bucket[static_cast<std::size_t>(i)] < 0 && !is_zero(i, at(i, i)))
        s_.insert(i, s_.degree[static_cast<std::size_t>(i)]);
    s_.parked.clear();
  }

  // One record: kind (0 zero, 1 1×1, 2 2×2), p, q, and the pattern L[0..c).
  void record(int kind, int p, int q, const int* L, int c) {
    rec_[0] = kind;
    rec_[1] = p;
    rec_[2] = q;
    rec_[3] = c;
    if (c > 0) std::memcpy(rec_ + 4, L, sizeof(int) * static_cast<std::size_t>(c));
    rec_ += 4 + c;
  }

  // 1×1: the acceptable pivot of least current degree (-1: none).
  int pick_1x1() {
    for (;;) {
      while (s_.min_degree <= n_ && s_.head[static_cast<std::size_t>(s_.min_degree)] < 0) ++s_.min_degree;
      if (s_.min_degree > n_) return -1;
      const int best = s_.head[static_cast<std::size_t>(s_.min_degree)];
      s_.erase(best);
      if (std::abs(at(best, best)) >= u_ * colmax(best, -1)) return best;
      s_.parked.push_back(best);  // fails the threshold now; back in after the next pivot
    }
  }

  void eliminate_1x1(int p) {
    const double dp = at(p, p);
    const double di = 1.0 / dp;
    int* L = s_.list.data();
    const int c = bits(row(p), words_, L);
    for (int k = 0; k < c; ++k) s_.col_p[static_cast<std::size_t>(k)] = at(L[k], p);
    // Pattern: row i gains p's pattern (new entries start at 0) and loses p.
    const Word* rp = row(p);
    for (int k = 0; k < c; ++k) {
      const int i = L[k];
      Word* ri = row(i);
      double* Mi = M_ + static_cast<std::size_t>(i) * n_;
      int added = 0;
      for (int w = 0; w < words_; ++w) {
        Word v = rp[w] & ~ri[w];
        if (w == (i >> 6)) v &= ~(Word{1} << (i & 63));
        ri[w] |= v;
        while (v) {
          Mi[(w << 6) + __builtin_ctzll(v)] = 0.0;
          ++added;
          v &= v - 1;
        }
      }
      clear_bit(ri, p);
      s_.degree[static_cast<std::size_t>(i)] += added - 1;
    }
    for (int k = 0; k < c; ++k) {
      const int i = L[k];
      const double li = s_.col_p[static_cast<std::size_t>(k)] * di;
      double* Mi = M_ + static_cast<std::size_t>(i) * n_;
      for (int l = 0; l < c; ++l) Mi[L[l]] -= li * s_.col_p[static_cast<std::size_t>(l)];
      at(p, i) = li;  // L stored in row p
    }
    refresh(L, c, false);
    record(1, p, -1, L, c);
    dinv_[3 * steps_] = di;
    ++steps_;
    s_.done[static_cast<std::size_t>(p)] = 1;
    --remaining_;
    if (dp < 0) ++res_.negative;
    ++res_.rank;
  }

  // 2×2 (p, q), q the largest entry of p's column, bounded inverse; least degree first.
  // False when no pair qualifies.
  bool pick_2x2(int& bp, int& bq, double b_inv[3]) {
    bp = -1;
    bq = -1;
    int best_deg = 2 * n_ + 2;
    for (int p = 0; p < n_; ++p) {
      if (s_.done[static_cast<std::size_t>(p)]) continue;
      const int c = bits(row(p), words_, s_.list2.data());
      int q = -1;
      double aq = 0.0;
      for (int k = 0; k < c; ++k) {
        const int i = s_.list2[static_cast<std::size_t>(k)];
        if (std::abs(at(i, p)) > aq) {
          aq = std::abs(at(i, p));
          q = i;
        }
      }
      if (q < 0) continue;
      const int deg = s_.degree[static_cast<std::size_t>(p)] + s_.degree[static_cast<std::size_t>(q)];
      if (deg >= best_deg) continue;
      const double app = at(p, p), aqq = at(q, q), apq = at(p, q);
      const double det = app * aqq - apq * apq;
      const double dscale = std::max(std::abs(app * aqq), apq * apq);
      if (!(std::abs(det) > kZeroRel * dscale) || !std::isfinite(det) || (is_zero(p, apq) && is_zero(q, apq))) continue;
      const double i00 = aqq / det, i01 = -apq / det, i11 = app / det;
      const double mp = colmax(p, q), mq = colmax(q, p);
      if (u_ > 0.0 &&
          (std::abs(i00) * mp + std::abs(i01) * mq > 1.0 / u_ || std::abs(i01) * mp + std::abs(i11) * mq > 1.0 / u_))
        continue;
      bp = p;
      bq = q;
      best_deg = deg;
      b_inv[0] = i00;
      b_inv[1] = i01;
      b_inv[2] = i11;
    }
    return bp >= 0;
  }

  void eliminate_2x2(int p, int q, const double b_inv[3]) {
    const double app = at(p, p), aqq = at(q, q), apq = at(p, q);
    // Union of both patterns without p and q.
    Word* rp = row(p);
    Word* rq = row(q);
    auto has = [](const Word* r, int j) { return (r[j >> 6] >> (j & 63)) & 1; };
    int* L = s_.list.data();
    {
      // Column values where each pattern has them (the rest of the union is zero).
      for (int w = 0; w < words_; ++w) s_.union_row[static_cast<std::size_t>(w)] = rp[w] | rq[w];
      clear_bit(s_.union_row.data(), p);
      clear_bit(s_.union_row.data(), q);
      const int c0 = bits(s_.union_row.data(), words_, L);
      for (int k = 0; k < c0; ++k) {
        s_.col_p[static_cast<std::size_t>(k)] = has(rp, L[k]) ? at(L[k], p) : 0.0;
        s_.col_q[static_cast<std::size_t>(k)] = has(rq, L[k]) ? at(L[k], q) : 0.0;
      }
      for (int w = 0; w < words_; ++w) rp[w] = s_.union_row[static_cast<std::size_t>(w)];
    }
    const int c = bits(rp, words_, L);
    for (int k = 0; k < c; ++k) {
      Word* ri = row(L[k]);
      double* Mi = M_ + static_cast<std::size_t>(L[k]) * n_;
      for (int w = 0; w < words_; ++w) {
        Word v = rp[w] & ~ri[w];
        ri[w] |= v;
        while (v) {
          Mi[(w << 6) + __builtin_ctzll(v)] = 0.0;
          v &= v - 1;
        }
      }
      clear_bit(ri, L[k]);
      clear_bit(ri, p);
      clear_bit(ri, q);
    }
    for (int k = 0; k < c; ++k) {
      const int i = L[k];
      const double ap = s_.col_p[static_cast<std::size_t>(k)], aq = s_.col_q[static_cast<std::size_t>(k)];
      const double lp = ap * b_inv[0] + aq * b_inv[1], lq = ap * b_inv[1] + aq * b_inv[2];
      double* Mi = M_ + static_cast<std::size_t>(i) * n_;
      for (int l = 0; l < c; ++l)
        Mi[L[l]] -= lp * s_.col_p[static_cast<std::size_t>(l)] + lq * s_.col_q[static_cast<std::size_t>(l)];
      at(p, i) = lp;
      at(q, i) = lq;
    }
    s_.erase(p);
    s_.erase(q);
    s_.done[static_cast<std::size_t>(p)] = s_.done[static_cast<std::size_t>(q)] = 1;
    refresh(L, c, true);
    record(2, p, q, L, c);
    dinv_[3 * steps_] = b_inv[0];
    dinv_[3 * steps_ + 1] = b_inv[1];
    dinv_[3 * steps_ + 2] = b_inv[2];
    ++steps_;
    remaining_ -= 2;
    const double det = app * aqq - apq * apq;
    res_.negative += det < 0 ? 1 : (app + aqq < 0 ? 2 : 0);
    res_.rank += 2;
  }

  // What is left is numerically zero: rank deficient (the solve sets those components to 0).
  void record_rest_as_zero() {
    for (int i = 0; i < n_; ++i) {
      if (s_.done[static_cast<std::size_t>(i)]) continue;
      record(0, i, -1, nullptr, 0);
      dinv_[3 * steps_] = 0.0;
      ++steps_;
      s_.done[static_cast<std::size_t>(i)] = 1;
    }
  }

  const int n_, words_;
  Scratch& s_;
  double* const M_;
  double* const dinv_;
  int* rec_;
  const double u_;
  int steps_ = 0, remaining_;
  LdlResult res_;
};

}  // namespace

long ldl_a_size(int n, int nz) { return static_cast<long>(nz) + static_cast<long>(n) * n + 3L * n; }
long ldl_iw_size(int n) { return kHeader + 5L * n + static_cast<long>(n) * (n - 1) / 2; }

LdlResult ldl_factor(int n, int nz, const int* irn, const int* jcn, double* a, long la, int* iw, long liw,
                     double pivtol) {
  LdlResult res;
  if (la < ldl_a_size(n, nz)) {
    res.status = -4;
    res.needed = static_cast<int>(ldl_a_size(n, nz));
    return res;
  }
  if (liw < ldl_iw_size(n)) {
    res.status = -3;
    res.needed = static_cast<int>(ldl_iw_size(n));
    return res;
  }
  const int words = (n + 63) / 64;
  static thread_local Scratch s;
  s.adj.assign(static_cast<std::size_t>(n) * words, 0);
  s.degree.assign(static_cast<std::size_t>(n), 0);
  s.done.assign(static_cast<std::size_t>(n), 0);
  s.list.resize(static_cast<std::size_t>(n));
  s.list2.resize(static_cast<std::size_t>(n));
  s.col_p.resize(static_cast<std::size_t>(n));
  s.col_q.resize(static_cast<std::size_t>(n));
  s.scale.assign(static_cast<std::size_t>(n), 0.0);
  s.union_row.assign(static_cast<std::size_t>(words), 0);

  // a: the input values, then the dense matrix (L overwrites it), then the pivots' inverses.
  double* M = a + nz;
  double* dinv = M + static_cast<std::size_t>(n) * n;
  iw[0] = kMagic;
  iw[1] = n;
  iw[2] = nz;
  Factorization f(n, s, M, dinv, iw + kHeader, std::clamp(pivtol, 0.0, 0.5));
  f.assemble(nz, irn, jcn, a);
  f.init_buckets();
  res = f.run();
  iw[3] = f.steps();
  iw[4] = kHeader;
  iw[5] = static_cast<int>(f.end() - iw);
  return res;
}

void ldl_solve(const double* a, const int* iw, double* b) {
  const int n = iw[1];
  const double* M = a + iw[2];
  const double* dinv = M + static_cast<std::size_t>(n) * n;
  const int steps = iw[3];
  auto Lrow = [&](int p) { return M + static_cast<std::size_t>(p) * n; };
  // Forward: b_i -= l_ip b_p in pivot order; records are read front to back.
  const int* rec = iw + iw[4];
  for (int st = 0; st < steps; ++st) {
    const int kind = rec[0], p = rec[1], q = rec[2], c = rec[3];
    const int* L = rec + 4;
    const double* lp = Lrow(p);
    if (kind == 1) {
      const double bp = b[p];
      for (int k = 0; k < c; ++k) b[L[k]] -= lp[L[k]] * bp;
    } else if (kind == 2) {
      const double* lq = Lrow(q);
      const double bp = b[p], bq = b[q];
      for (int k = 0; k < c; ++k) b[L[k]] -= lp[L[k]] * bp + lq[L[k]] * bq;
    }
    rec += 4 + c;
  }
  // Diagonal.
  rec = iw + iw[4];
  for (int st = 0; st < steps; ++st) {
    const int kind = rec[0], p = rec[1], q = rec[2], c = rec[3];
    const double* d = dinv + 3 * st;
    if (kind == 2) {
      const double bp = b[p], bq = b[q];
      b[p] = d[0] * bp + d[1] * bq;
      b[q] = d[1] * bp + d[2] * bq;
    } else {
      b[p] *= d[0];  // 0 for a zero pivot
    }
    rec += 4 + c;
  }
  // Backward: records in reverse; each record's start is found from a forward pass of offsets.
  static thread_local std::vector<int> starts;
  starts.resize(static_cast<std::size_t>(steps));
  rec = iw + iw[4];
  for (int st = 0; st < steps; ++st) {
    starts[static_cast<std::size_t>(st)] = static_cast<int>(rec - iw);
    rec += 4 + rec[3];
  }
  for (int st = steps - 1; st >= 0; --st) {
    const int* r = iw + starts[static_cast<std::size_t>(st)];
    const int kind = r[0], p = r[1], q = r[2], c = r[3];
    const int* L = r + 4;
    if (kind == 0) continue;
    const double* lp = Lrow(p);
    double sp = 0.0;
    for (int k = 0; k < c; ++k) sp += lp[L[k]] * b[L[k]];
    b[p] -= sp;
    if (kind == 2) {
      const double* lq = Lrow(q);
      double sq = 0.0;
      for (int k = 0; k < c; ++k) sq += lq[L[k]] * b[L[k]];
      b[q] -= sq;
    }
  }
}

namespace {

// The MA27 entry points (signatures of HSLLoader.h).
void ma27id(ipfint* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  cntl[0] = 0.1;  // pivot tolerance (Ipopt sets its own)
}

void ma27ad(ipfint* N, ipfint* NZ, const ipfint* irn, const ipfint* jcn, ipfint*, ipfint*, ipfint*, ipfint*,
            ipfint* nsteps, ipfint*, ipfint*, double*, ipfint* info, double* ops) {
  std::fill(info, info + 20, 0);
  const int n = *N, nz = *NZ;
  for (int e = 0; e < nz; ++e)
    if (irn[e] < 1 || irn[e] > n || jcn[e] < 1 || jcn[e] > n) {
      info[0] = 1;  // index out of range
      info[1] = e + 1;
      return;
    }
  info[4] = static_cast<ipfint>(ldl_a_size(n, nz));
  info[5] = static_cast<ipfint>(ldl_iw_size(n));
  *nsteps = 1;
  *ops = 0.0;
}

void ma27bd(ipfint* N, ipfint* NZ, const ipfint* irn, const ipfint* jcn, double* a, ipfint* la, ipfint* iw, ipfint* liw,
            ipfint*, ipfint*, ipfint* maxfrt, ipfint*, ipfint*, double* cntl, ipfint* info) {
  std::fill(info, info + 20, 0);
  const LdlResult r = ldl_factor(*N, *NZ, irn, jcn, a, *la, iw, *liw, cntl[0]);
  info[0] = r.status;
  info[1] = r.status == 3 ? r.rank : r.needed;
  info[14] = r.negative;
  *maxfrt = 1;
}

void ma27cd(ipfint*, double* a, ipfint*, ipfint* iw, ipfint*, double*, ipfint*, double* rhs, ipfint*, ipfint*, ipfint*,
            double*) {
  ldl_solve(a, iw, rhs);
}

}  // namespace

void register_ldl_as_ipopt_ma27() {
  static std::once_flag once;
  std::call_once(once, [] { LSL_setMA27(&ma27ad, &ma27bd, &ma27cd, &ma27id); });
}

}  // namespace vlrr::ldl
