// The fused attention algorithm, written once over a vector-traits type and compiled once per
// instruction set. No include guard: each kernel file includes it inside its own namespace, after
// `#pragma GCC target(...)` where it needs one, having defined before the include:
//   Vec                 vector traits: Reg, kWidth, zero, set1, load, store, fmadd, mul, sub, max,
//                       reduce_max, reduce_add, exp2 (2^x for x <= 0)
//   kQkRows, kQkVecs    register tile of the score product: rows x vectors of keys
//   kPvVecs             widest register tile of the value product, in vectors of channels
//   pv_rows(nv)         rows of the value-product tile that is nv vectors wide
//   kRowQuantum         multiple of kQkRows and of every pv_rows(nv); divides kTileRows
//   kTileRows           queries per task
//   kKeyBlock           keys per online-softmax block (multiple of kQkVecs * kWidth)
// The std/ATen headers it needs are included by the kernel file BEFORE the target pragma, so no
// inline function from them is compiled for the wider instruction set.
//
// Per (batch, head) the keys are packed once, transposed into panels [M/KW][dp][KW] (KW keys
// side by side, so the score tile is vectorised over keys), and the values into [M][dp]; the
// head dim is zero-padded to dp, a multiple of the vector width. Per task (batch, head, tile of
// kTileRows queries): the tile's queries are packed times scale*log2(e) (so the softmax is an
// exp2), then for each block of kKeyBlock keys: S = Q K^T (in L1/L2, never the N x M matrix),
// row max, P = 2^(S - max), running sums, O = alpha * O + P V; at the end out = O / sum.

inline int64_t round_up(int64_t x, int64_t m) { return (x + m - 1) / m * m; }

class AlignedFloats {
 public:
  explicit AlignedFloats(int64_t n) {
    const size_t bytes = static_cast<size_t>(round_up(n > 0 ? n : 1, 16)) * sizeof(float);
    data_ = static_cast<float*>(std::aligned_alloc(64, bytes));
    if (!data_) throw std::bad_alloc();
  }
  ~AlignedFloats() { std::free(data_); }
  AlignedFloats(const AlignedFloats&) = delete;
  AlignedFloats& operator=(const AlignedFloats&) = delete;
  float* get() const { return data_; }

 private:
  float* data_ = nullptr;
};

using Reg = typename Vec::Reg;
constexpr int W = Vec::kWidth;
constexpr int kKeyPanel = kQkVecs * W;  // keys per packed panel
static_assert(kKeyBlock % kKeyPanel == 0, "key block must hold whole panels");
static_assert(kTileRows % kRowQuantum == 0, "tile must hold whole row groups");
static_assert(kRowQuantum % kQkRows == 0, "row quantum must hold whole score tiles");

// S[r][0..KW) = Q[r][:] . Kt_panel[:][0..KW) for R rows.
template <int R>
inline void score_tile(const float* q, int64_t dp, const float* panel, float* s, int64_t s_stride) {
  Reg acc[R][kQkVecs];
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 4
    for (int v = 0; v < kQkVecs; ++v) acc[r][v] = Vec::zero();
  for (int64_t k = 0; k < dp; ++k) {
    Reg kv[kQkVecs];
#pragma GCC unroll 4
    for (int v = 0; v < kQkVecs; ++v) kv[v] = Vec::load(panel + k * kKeyPanel + v * W);
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
      const Reg b = Vec::set1(q[r * dp + k]);
#pragma GCC unroll 4
      for (int v = 0; v < kQkVecs; ++v) acc[r][v] = Vec::fmadd(b, kv[v], acc[r][v]);
    }
  }
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 4
    for (int v = 0; v < kQkVecs; ++v) Vec::store(s + r * s_stride + v * W, acc[r][v]);
}

// O[r][0..NV*W) = alpha[r] * O[r][..] + sum_j P[r][j] V[j][..] for R rows, j < keys.
template <int R, int NV>
inline void value_tile(const float* p, int64_t p_stride, const float* v, int64_t v_stride,
                       int64_t keys, float* o, int64_t o_stride, const float* alpha, bool first) {
  Reg acc[R][NV];
  if (first) {
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r)
#pragma GCC unroll 4
      for (int c = 0; c < NV; ++c) acc[r][c] = Vec::zero();
  } else {
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
      const Reg a = Vec::set1(alpha[r]);
#pragma GCC unroll 4
      for (int c = 0; c < NV; ++c) acc[r][c] = Vec::mul(Vec::load(o + r * o_stride + c * W), a);
    }
  }
  for (int64_t j = 0; j < keys; ++j) {
    Reg vv[NV];
#pragma GCC unroll 4
    for (int c = 0; c < NV; ++c) vv[c] = Vec::load(v + j * v_stride + c * W);
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
      const Reg b = Vec::set1(p[r * p_stride + j]);
#pragma GCC unroll 4
      for (int c = 0; c < NV; ++c) acc[r][c] = Vec::fmadd(b, vv[c], acc[r][c]);
    }
  }
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 4
    for (int c = 0; c < NV; ++c) Vec::store(o + r * o_stride + c * W, acc[r][c]);
}

template <int NV>
inline void value_rows(int64_t rows, const float* p, int64_t p_stride, const float* v,
                       int64_t v_stride, int64_t keys, float* o, int64_t o_stride,
                       const float* alpha, bool first) {
  constexpr int R = pv_rows(NV);
  for (int64_t r0 = 0; r0 < rows; r0 += R)
    value_tile<R, NV>(p + r0 * p_stride, p_stride, v, v_stride, keys, o + r0 * o_stride, o_stride,
                      alpha + r0, first);
}

// All channel chunks of the value product: kPvVecs vectors at a time, then the remainder.
inline void value_product(int64_t rows, int64_t dp, const float* p, int64_t p_stride,
                          const float* v, int64_t keys, float* o, const float* alpha, bool first) {
  int64_t c0 = 0;
  for (; c0 + kPvVecs * W <= dp; c0 += kPvVecs * W)
    value_rows<kPvVecs>(rows, p, p_stride, v + c0, dp, keys, o + c0, dp, alpha, first);
  const int64_t rest = (dp - c0) / W;
  if constexpr (kPvVecs > 1) {
    if (rest == 1) value_rows<1>(rows, p, p_stride, v + c0, dp, keys, o + c0, dp, alpha, first);
  }
  if constexpr (kPvVecs > 2) {
    if (rest == 2) value_rows<2>(rows, p, p_stride, v + c0, dp, keys, o + c0, dp, alpha, first);
  }
  if constexpr (kPvVecs > 3) {
    if (rest == 3) value_rows<3>(rows, p, p_stride, v + c0, dp, keys, o + c0, dp, alpha, first);
  }
}

// Packs the keys of (b, h) into panels [Mpad/KW][dp][KW] and the values into [M][dp].
inline void pack_head(const AttentionProblem& pr, int64_t b, int64_t h, int64_t dp, int64_t mpad,
                      float* kt, float* vp) {
  const int64_t d = pr.head_dim, m = pr.keys, c = pr.heads * d;
  const float* base = pr.kv + b * pr.kv_batch_stride + h * d;
  for (int64_t j0 = 0; j0 < mpad; j0 += kKeyPanel) {
    float* panel = kt + (j0 / kKeyPanel) * dp * kKeyPanel;
    for (int64_t jj = 0; jj < kKeyPanel; ++jj) {
      const int64_t j = j0 + jj;
      const float* row = base + j * pr.kv_row_stride;
      for (int64_t k = 0; k < dp; ++k)
        panel[k * kKeyPanel + jj] = (j < m && k < d) ? row[k] : 0.0f;
    }
  }
  for (int64_t j = 0; j < m; ++j) {
    const float* row = base + j * pr.kv_row_stride + c;
    float* dst = vp + j * dp;
    for (int64_t k = 0; k < d; ++k) dst[k] = row[k];
    for (int64_t k = d; k < dp; ++k) dst[k] = 0.0f;
  }
}

inline void run_attention(const AttentionProblem& pr) {
  const int64_t d = pr.head_dim, n = pr.queries, m = pr.keys, heads = pr.heads;
  if (pr.batch == 0 || n == 0) return;
  const int64_t dp = round_up(d, W);
  const int64_t mpad = round_up(m, kKeyPanel);
  const int64_t key_block = std::min<int64_t>(kKeyBlock, mpad);
  const int64_t head_floats = mpad * dp * 2;
  const int64_t pairs = pr.batch * heads;
  AlignedFloats packed(pairs * head_floats);
  float* const packed_ptr = packed.get();
  parallel_tasks(pairs, [&](int64_t begin, int64_t end) {
    for (int64_t bh = begin; bh < end; ++bh) {
      float* kt = packed_ptr + bh * head_floats;
      pack_head(pr, bh / heads, bh % heads, dp, mpad, kt, kt + mpad * dp);
    }
  });

  const int64_t tiles = (n + kTileRows - 1) / kTileRows;
  // exp(x * scale) = 2^(x * scale * log2(e)): fold both factors into the queries.
  const float q_scale = static_cast<float>(static_cast<double>(pr.scale) * 1.4426950408889634);
  parallel_tasks(pairs * tiles, [&](int64_t begin, int64_t end) {
    AlignedFloats q_buf(kTileRows * dp), s_buf(kTileRows * key_block), o_buf(kTileRows * dp),
        stats(kTileRows * 3);
    float* const qs = q_buf.get();
    float* const s = s_buf.get();
    float* const o = o_buf.get();
    float* const row_max = stats.get();
    float* const row_sum = row_max + kTileRows;
    float* const alpha = row_sum + kTileRows;
    for (int64_t task = begin; task < end; ++task) {
      const int64_t bh = task / tiles, tile = task % tiles;
      const int64_t b = bh / heads, h = bh % heads;
      const float* kt = packed_ptr + bh * head_floats;
      const float* vp = kt + mpad * dp;
      const int64_t n0 = tile * kTileRows;
      const int64_t rows = std::min<int64_t>(kTileRows, n - n0);
      const int64_t rows_c = round_up(rows, kRowQuantum);  // rows computed (zero-padded)

      for (int64_t r = 0; r < rows_c; ++r) {
        float* dst = qs + r * dp;
        if (r < rows) {
          const float* src = pr.q + b * pr.q_batch_stride + (n0 + r) * pr.q_row_stride + h * d;
          for (int64_t k = 0; k < d; ++k) dst[k] = src[k] * q_scale;
          for (int64_t k = d; k < dp; ++k) dst[k] = 0.0f;
        } else {
          for (int64_t k = 0; k < dp; ++k) dst[k] = 0.0f;
        }
        row_max[r] = -std::numeric_limits<float>::infinity();
        row_sum[r] = 0.0f;
      }

      for (int64_t kb0 = 0; kb0 < m; kb0 += key_block) {
        const int64_t valid = std::min<int64_t>(key_block, m - kb0);
        const int64_t width = round_up(valid, kKeyPanel);
        // scores of this key block
        for (int64_t j0 = 0; j0 < width; j0 += kKeyPanel) {
          const float* panel = kt + ((kb0 + j0) / kKeyPanel) * dp * kKeyPanel;
          for (int64_t r0 = 0; r0 < rows_c; r0 += kQkRows)
            score_tile<kQkRows>(qs + r0 * dp, dp, panel, s + r0 * key_block + j0, key_block);
        }
        if (width > valid) {  // padded keys take no part in the softmax
          for (int64_t r = 0; r < rows_c; ++r)
            for (int64_t j = valid; j < width; ++j)
              s[r * key_block + j] = -std::numeric_limits<float>::infinity();
        }
        // online softmax: new max, rescale factor of the old sums, probabilities
        for (int64_t r = 0; r < rows_c; ++r) {
          float* srow = s + r * key_block;
          Reg mx = Vec::load(srow);
          for (int64_t j = W; j < width; j += W) mx = Vec::max(mx, Vec::load(srow + j));
          const float new_max = std::max(row_max[r], Vec::reduce_max(mx));
          alpha[r] = std::exp2(row_max[r] - new_max);  // 0 on the first block
          row_max[r] = new_max;
          const Reg sub = Vec::set1(new_max);
          Reg sum = Vec::zero();
          for (int64_t j = 0; j < width; j += W) {
            const Reg e = Vec::exp2(Vec::sub(Vec::load(srow + j), sub));
            Vec::store(srow + j, e);
            sum = Vec::add(sum, e);
          }
          row_sum[r] = row_sum[r] * alpha[r] + Vec::reduce_add(sum);
        }
        value_product(rows_c, dp, s, key_block, vp + kb0 * dp, valid, o, alpha, kb0 == 0);
      }

      for (int64_t r = 0; r < rows; ++r) {
        const float inv = 1.0f / row_sum[r];
        float* dst = pr.out + b * pr.out_batch_stride + (n0 + r) * pr.out_row_stride + h * d;
        const float* src = o + r * dp;
        for (int64_t k = 0; k < d; ++k) dst[k] = src[k] * inv;
      }
    }
  });
}
