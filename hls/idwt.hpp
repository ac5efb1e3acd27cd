// Kernel `idwt` for high-level synthesis: the one-dimensional synthesis of one line of §5.3, as
// rtl/idwt.sv computes it, in SystemC's synthesizable subset. The decoder streams every column
// and then every row of each level through it (tests/hls and the core do so).
//
// A line of g = 2m + 1 samples arrives in grid order s0 d0 s1 d1 ... s_m and leaves the same way,
//   s'_j = clamp(s_j - ((sum_o cu_o d[md(j + o)] + ru) >> su))    o = -2..1   (update)
//   d'_j = clamp(d_j + ((sum_o cp_o s'[ms(j + o)] + rp) >> sp))   o = -1..2   (predict)
// with the taps of model/idwt.cpp's kFilters written over four offsets (unused taps weigh 0),
// whole-sample mirroring of s and half-sample mirroring of d at the line's ends, and the clamp
// [-2^(B+7), 2^(B+7) - 1] after every step, so any input is safe.
//
// Structure: two line banks, ping-pong. While one bank loads a line, s'_{j-1} is updated as
// soon as d_j arrives (its last tap), and s'_{m-1}, s'_m at the end of the line (s'_m the clock
// after, when the next line's s0 needs no update); the other bank emits its line, computing
// d'_j as it goes. Each clock moves at most one sample in and one out, so with the output ready
// a stream of lines runs at one sample per clock after the first line (hls/README.md: the
// process loop is pipelined at II = 1, each bank's two arrays are dual-port memories read at
// four taps and so duplicated, or the banks' windows kept in registers).
#pragma once

#include "hls/common.hpp"

namespace gv::hls {

// The lifting taps over offsets {-2, -1, 0, 1} (update, reads d) and {-1, 0, 1, 2} (predict,
// reads s'), by filter: LeGall 5/3, Deslauriers-Dubuc 9/7, 13/7 (model/idwt.cpp, kFilters).
inline constexpr int kIdwtUpdate[kFilterCount][4] = {{0, 1, 1, 0}, {0, 1, 1, 0}, {-1, 9, 9, -1}};
inline constexpr int kIdwtUpdateRound[kFilterCount] = {2, 2, 16};
inline constexpr int kIdwtUpdateShift[kFilterCount] = {2, 2, 5};
inline constexpr int kIdwtPredict[kFilterCount][4] = {{0, 1, 1, 0}, {-1, 9, 9, -1}, {-1, 9, 9, -1}};
inline constexpr int kIdwtPredictRound[kFilterCount] = {0, 8, 8};
inline constexpr int kIdwtPredictShift[kFilterCount] = {1, 4, 4};
// A tap sum: four datapath words times coefficients of total magnitude <= 20 < 2^5, plus the
// rounding: |sum| < 20 * 2^23 + 16 < 2^28.
inline constexpr int kIdwtAccBits = kCoefBits + 5;  // 29

template <int MaxGrid = 257>
struct Idwt : sc_module {
  static_assert(MaxGrid >= kMinGrid && MaxGrid % 2 == 1, "lines are odd, at least 3 samples");
  static constexpr int kHalf = (MaxGrid - 1) / 2;     // the largest m
  static constexpr int kLenBits = bits_for(MaxGrid);  // as rtl/gv_core.sv: $clog2(MaxGrid + 1)
  using Word = sc_int<kCoefBits>;
  using Acc = sc_int<kIdwtAccBits>;

  sc_in_clk clk;
  sc_in<bool> rst_n;
  sc_in<sc_uint<2>> filter;     // 0 LeGall 5/3, 1 DD 9/7, 2 DD 13/7 (3 is taken as 2)
  sc_in<sc_uint<5>> bit_depth;  // B, 8..16 (taken into that range)
  sc_in<sc_uint<kLenBits>> len;  // g, odd, 3..MaxGrid, read with a line's first sample
  sc_in<bool> in_valid;
  sc_out<bool> in_ready;
  sc_in<Word> in_data;
  sc_out<bool> out_valid;
  sc_in<bool> out_ready;
  sc_out<Word> out_data;

  SC_HAS_PROCESS(Idwt);
  explicit Idwt(sc_module_name name) : sc_module(name) {
    SC_CTHREAD(run, clk.pos());
    reset_signal_is(rst_n, false);
  }

 private:
  // The two banks: s (and then s') at even positions, d at odd ones; m of each bank's line.
  Word s_[2][kHalf + 1];
  Word d_[2][kHalf];
  sc_uint<kLenBits> m_[2];

  // Whole-sample mirror of an s index x in [-1, m + 1]; half-sample mirror of a d index x in
  // [-2, m + 1] (a line of 3 has the one d).
  static int ms(int x, int m) { return x < 0 ? -x : (x > m ? 2 * m - x : x); }
  static int md(int x, int m) { return m == 1 ? 0 : (x < 0 ? -x - 1 : (x >= m ? 2 * m - 1 - x : x)); }
  static Word clamp(const Acc& v, const Word& lo, const Word& hi) { return v < lo ? lo : (v > hi ? hi : Word(v)); }

  // s'_j of bank b: the update step.
  void update(int b, int j, int m, int f, const Word& lo, const Word& hi) {
    Acc acc = kIdwtUpdateRound[f];
    for (int o = 0; o < 4; ++o) acc += kIdwtUpdate[f][o] * d_[b][md(j + o - 2, m)];
    s_[b][j] = clamp(Acc(s_[b][j]) - (acc >> kIdwtUpdateShift[f]), lo, hi);
  }
  // d'_j of bank b: the predict step.
  Word predict(int b, int j, int m, int f, const Word& lo, const Word& hi) const {
    Acc acc = kIdwtPredictRound[f];
    for (int o = 0; o < 4; ++o) acc += kIdwtPredict[f][o] * s_[b][ms(j + o - 1, m)];
    return clamp(Acc(d_[b][j]) + (acc >> kIdwtPredictShift[f]), lo, hi);
  }

  void run() {
    OutQueue<Word> q;
    q.clear();
    bool full[2] = {false, false};  // a bank holds a whole line, s' done, to emit
    int lb = 0, eb = 0;             // the bank loading, the bank emitting
    int lpos = 0, epos = 0;         // positions in the line loading, the line emitting
    bool tail = false;              // s'_m of bank lb ^ 1 is due this clock
    bool ready = false;
    m_[0] = m_[1] = 1;
    in_ready.write(false);
    out_valid.write(false);
    out_data.write(0);
    wait();
    while (true) {
      const int f = filter.read() > 2 ? 2 : static_cast<int>(filter.read());
      const int b = bit_depth.read() < kMinBitDepth ? kMinBitDepth
                    : (bit_depth.read() > kMaxBitDepth ? kMaxBitDepth : static_cast<int>(bit_depth.read()));
      const Word hi = (Word(1) << (b + kDatapathHeadroom)) - 1, lo = -(Word(1) << (b + kDatapathHeadroom));
      const bool took = q.count > 0 && out_ready.read();
      const bool got = ready && in_valid.read();
      const bool emit = full[eb];  // as the bank stood before this edge
      if (took) q.pop();
      if (emit && q.has_room()) {
        const int m = m_[eb];
        q.push(epos % 2 == 0 ? s_[eb][epos / 2] : predict(eb, epos / 2, m, f, lo, hi));
        if (epos == 2 * m) {
          full[eb] = false;
          eb ^= 1;
          epos = 0;
        } else {
          ++epos;
        }
      }
      if (tail) {
        const int tb = lb ^ 1;
        update(tb, m_[tb], m_[tb], f, lo, hi);
        full[tb] = true;
        tail = false;
      }
      if (got) {
        if (lpos == 0) {
          const int g = static_cast<int>(len.read());
          const int m = (g - 1) / 2;
          m_[lb] = m < 1 ? 1 : (m > kHalf ? kHalf : m);
        }
        const int m = m_[lb], j = lpos / 2;
        if (lpos % 2 == 0) {
          s_[lb][j] = in_data.read();
        } else {
          d_[lb][j] = in_data.read();
          if (j >= 1) update(lb, j - 1, m, f, lo, hi);  // d_j is s'_{j-1}'s last tap
        }
        if (lpos == 2 * m) {
          update(lb, m - 1, m, f, lo, hi);
          tail = true;
          lb ^= 1;
          lpos = 0;
        } else {
          ++lpos;
        }
      }
      ready = !full[lb];  // the bank to load is free
      in_ready.write(ready);
      out_valid.write(q.count > 0);
      out_data.write(q.data[0]);
      wait();
    }
  }
};

}  // namespace gv::hls
