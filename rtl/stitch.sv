// Kernel `stitch`: the rounded average of a stitch group (docs/bitstream.md §9), one member
// sample per clock in, one average per group out:
//   avg = floor((sum + floor(n/2)) / n),  n = 2..16 members
// Pairs (nearly every group: complementary seam samples) take (a + b + 1) >>> 1 at full rate.
// Larger groups (cut-nodes, a handful per frame) divide exactly with a restoring divider, Radix
// quotient bits per clock, holding the input meanwhile: no multiplier. Mirrors
// gv::stitch.
//
// Stream in: member values; in_last_i marks a group's last member, with in_count_i = n.
// Stream out: the group's average and n (the write-back unit stores it at every member).
`include "gv_assert.svh"

module stitch #(
  parameter int unsigned SampleWidth = 16,
  // Quotient bits per clock of the divider, 1..4: 1 closes 24 MHz on the iCE40 UP5K with room
  // (a 16-member group then takes 26 clocks; 4 takes 7 clocks but only reaches 18 MHz there).
  parameter int unsigned Radix = 1
) (
  input  logic                          clk_i,
  input  logic                          rst_ni,
  input  logic                          in_valid_i,
  output logic                          in_ready_o,
  input  logic signed [SampleWidth-1:0] in_data_i,
  input  logic                          in_last_i,
  input  logic [4:0]                    in_count_i,
  output logic                          out_valid_o,
  input  logic                          out_ready_i,
  output logic signed [SampleWidth-1:0] out_data_o,
  output logic [4:0]                    out_count_o
);

  // |sum| < 16 * 2^(B-1) = 2^(B+3). The divider works on u = sum + floor(n/2) + n * 2^(B+4) >= 0,
  // so floor(u / n) - 2^(B+4) is the floored quotient.
  localparam int unsigned SumWidth = SampleWidth + 5;
  localparam int unsigned UWidth = SampleWidth + 10;
  localparam logic [UWidth-1:0] BIAS = UWidth'(1) << (SampleWidth + 4);
  localparam int unsigned QWidth = (UWidth + Radix - 1) / Radix * Radix;  // u padded to whole steps
  localparam int unsigned BitIdx = $clog2(QWidth);

  logic busy_q;                  // the divider is working on a group
  logic advance;
  assign advance    = (!out_valid_o || out_ready_i) && !busy_q;
  assign in_ready_o = advance;

  logic signed [SumWidth-1:0] acc_q;
  logic signed [SumWidth-1:0] sum_r;  // this group's sum + floor(n/2), on its last member
  assign sum_r = acc_q + SumWidth'(in_data_i) + SumWidth'($signed({1'b0, in_count_i[4:1]}));

  logic [QWidth-1:0] u_q, quo_q;
  logic [UWidth-1:0] u_new;             // sum_r + n * BIAS: the signed cast sign-extends
  assign u_new = UWidth'(sum_r) + UWidth'(in_count_i) * BIAS;
  logic [4:0]        rem_q;            // remainder < n <= 16
  logic [BitIdx-1:0] bit_q;
  logic [4:0]        n_q;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      acc_q       <= '0;
      busy_q      <= 1'b0;
      out_valid_o <= 1'b0;
      out_data_o  <= '0;
      out_count_o <= '0;
      u_q         <= '0;
      quo_q       <= '0;
      rem_q       <= '0;
      bit_q       <= '0;
      n_q         <= 5'd2;
    end else if (busy_q) begin
      // Four restoring steps: bring down bits bit_q .. bit_q - 3 of u.
      logic [5:0] r;
      logic [QWidth-1:0] q;
      logic [4:0] rem;
      q = quo_q;
      rem = rem_q;
      for (int j = 0; j < Radix; j++) begin
        logic [BitIdx-1:0] idx;
        idx = bit_q - BitIdx'(j);
        r = {rem, u_q[idx]};
        if (r >= {1'b0, n_q}) begin
          r = r - {1'b0, n_q};
          q[idx] = 1'b1;
        end
        rem = r[4:0];
      end
      rem_q <= rem;
      quo_q <= q;
      if (bit_q == BitIdx'(Radix - 1)) begin
        busy_q      <= 1'b0;
        out_valid_o <= 1'b1;
        out_data_o  <= SampleWidth'(q[UWidth-1:0] - BIAS);
        out_count_o <= n_q;
      end else begin
        bit_q <= bit_q - BitIdx'(Radix);
      end
    end else if (advance) begin
      out_valid_o <= 1'b0;
      if (in_valid_i) begin
        if (!in_last_i) begin
          acc_q <= acc_q + SumWidth'(in_data_i);
        end else begin
          acc_q <= '0;
          if (in_count_i == 5'd2) begin
            out_valid_o <= 1'b1;
            out_data_o  <= SampleWidth'(sum_r >>> 1);
            out_count_o <= in_count_i;
          end else begin
            busy_q <= 1'b1;
            u_q    <= {{(QWidth - UWidth){1'b0}}, u_new};
            quo_q  <= '0;
            rem_q  <= '0;
            bit_q  <= BitIdx'(QWidth - 1);
            n_q    <= in_count_i;
          end
        end
      end
    end
  end

  // Port protocol (gv_assert.svh): a result is held, unchanged, until it is taken; the caller
  // holds its input likewise.
  `GV_HANDSHAKE(Out, out_valid_o, out_ready_i, {out_data_o, out_count_o})
  `GV_HANDSHAKE(In, in_valid_i, in_ready_o, {in_data_i, in_last_i, in_count_i})
  // The divider owns the kernel while it runs: no member is taken then.
  `GV_ASSERT(NoMemberWhileDividing, !(busy_q && in_valid_i && in_ready_o))

endmodule
