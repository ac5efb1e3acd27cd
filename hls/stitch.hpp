// Kernel `stitch` for high-level synthesis: the rounded average of a stitch group (§9), as
// rtl/stitch.sv computes it, in SystemC's synthesizable subset. One member sample per clock in,
// one average per group out:
//   avg = floor((sum + floor(n/2)) / n),  n = 2..16 members
// In: member values, in_last marking a group's last member with in_count = n. Out: the average
// and n (the write-back stores it at every member). The division is by a 5-bit divisor
// (hls/README.md: a pair is a shift, larger groups, a handful a frame, may take a multicycle
// divider as the RTL's does).
#pragma once

#include "hls/common.hpp"

namespace gv::hls {

inline constexpr int kCountBits = bits_for(kMaxGroupSize);  // 5: n = 2..16
// The sum of up to 16 B-bit members and the rounding: kSampleBits + 4 bits and the sign.
inline constexpr int kStitchSumBits = kSampleBits + kCountBits;  // 21

struct StitchOut {
  sc_int<kSampleBits> avg;
  sc_uint<kCountBits> count;
};

struct Stitch : sc_module {
  using Sample = sc_int<kSampleBits>;

  sc_in_clk clk;
  sc_in<bool> rst_n;
  sc_in<bool> in_valid;
  sc_out<bool> in_ready;
  sc_in<Sample> in_data;
  sc_in<bool> in_last;
  sc_in<sc_uint<kCountBits>> in_count;  // n, read with the last member; 0 is taken as 1
  sc_out<bool> out_valid;
  sc_in<bool> out_ready;
  sc_out<Sample> out_data;
  sc_out<sc_uint<kCountBits>> out_count;

  SC_HAS_PROCESS(Stitch);
  explicit Stitch(sc_module_name name) : sc_module(name) {
    SC_CTHREAD(run, clk.pos());
    reset_signal_is(rst_n, false);
  }

 private:
  static Sample average(const sc_int<kStitchSumBits>& sum, int n) {
    const sc_int<kStitchSumBits> t = sum + n / 2;
    if (n == 2) return Sample(t >> 1);    // a pair (nearly every group): floor((a + b + 1) / 2)
    sc_int<kStitchSumBits> quot = t / n;  // truncates toward zero; floor below
    if (quot * n != t && t < 0) quot = quot - 1;
    return Sample(quot);
  }

  void run() {
    OutQueue<StitchOut> q;
    q.clear();
    sc_int<kStitchSumBits> sum = 0;
    bool ready = false;
    in_ready.write(false);
    out_valid.write(false);
    out_data.write(0);
    out_count.write(0);
    wait();
    while (true) {
      const bool took = q.count > 0 && out_ready.read();
      const bool got = ready && in_valid.read();
      if (took) q.pop();
      if (got) {
        const sc_int<kStitchSumBits> s = sum + in_data.read();
        if (in_last.read()) {
          const int n = in_count.read() == 0 ? 1 : static_cast<int>(in_count.read());
          StitchOut o;
          o.avg = average(s, n);
          o.count = n;
          q.push(o);
          sum = 0;
        } else {
          sum = s;
        }
      }
      ready = q.count < 2;
      in_ready.write(ready);
      out_valid.write(q.count > 0);
      out_data.write(q.data[0].avg);
      out_count.write(q.data[0].count);
      wait();
    }
  }
};

}  // namespace gv::hls
