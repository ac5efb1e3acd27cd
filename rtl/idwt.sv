// Kernel `idwt`: the line engine of the inverse wavelet transform (docs/bitstream.md §5). It
// synthesises one odd-length line x[0..g-1] (g = 2m + 1) by integer lifting:
//   s[i] -= U(d, i) for i = 0..m, then d[i] += P(s, i) for i = 0..m-1,
// with the whole-sample symmetric extension of §5.2 and the datapath clamp of §5.3. A 2-D level
// is every column of the level grid through this engine, then every row (§5.4); the decoder core
// (or, today, the co-simulation harness) gathers the lines. Mirrors model/idwt.cpp.
//
// The line is buffered: load g samples, two lifting sweeps of about g/2 cycles each, emit g
// samples, so a line costs about 3g cycles (about 0.33 samples per clock). Overlapping the phases
// of consecutive lines is the next step towards one sample per clock.
module idwt #(
  parameter int unsigned DataWidth = 24,  // B + 8: the datapath of §5.3
  parameter int unsigned MaxHalf = 128,   // m <= MaxHalf, so lines up to 2 * MaxHalf + 1 samples
  parameter int unsigned LenBits = 13
) (
  input  logic                        clk_i,
  input  logic                        rst_ni,
  input  logic [1:0]                  filter_i,     // 0 LeGall 5/3, 1 DD 9/7, 2 DD 13/7
  input  logic [4:0]                  bit_depth_i,  // B: the clamp is [-2^(B+7), 2^(B+7) - 1]
  input  logic [LenBits-1:0]          len_i,        // g, odd, 3 <= g <= 2 * MaxHalf + 1
  input  logic                        in_valid_i,
  output logic                        in_ready_o,
  input  logic signed [DataWidth-1:0] in_data_i,
  output logic                        out_valid_o,
  input  logic                        out_ready_i,
  output logic signed [DataWidth-1:0] out_data_o
);

  localparam int unsigned SIdx = $clog2(MaxHalf + 1);  // index bits of s[0..MaxHalf]
  localparam int unsigned DIdx = $clog2(MaxHalf);      // index bits of d[0..MaxHalf-1]

  typedef enum logic [1:0] {LOAD, UPDATE, PREDICT, EMIT} state_e;
  state_e state_q;

  logic signed [DataWidth-1:0] s_q [MaxHalf + 1];
  logic signed [DataWidth-1:0] d_q [MaxHalf];
  logic [LenBits-1:0] pos_q;   // sample position within the line (LOAD, EMIT)
  logic [LenBits-1:0] i_q;     // lifting index (UPDATE, PREDICT)
  logic [LenBits-1:0] m;
  assign m = (len_i - 1'b1) >> 1;

  // Whole-sample mirror into s[0..m] and half-sample mirror into d[0..m-1] (§5.2), for the
  // offsets the filters use (-2..+3); two reflections cover every m >= 1.
  function automatic logic [LenBits-1:0] mirror_s(input logic signed [LenBits+1:0] j0,
                                                  input logic [LenBits-1:0] mm);
    logic signed [LenBits+1:0] j, top;
    j = j0;
    top = (LenBits+2)'(mm);
    for (int r = 0; r < 2; r++) begin
      if (j < 0) j = -j;
      if (j > top) j = 2 * top - j;
    end
    return LenBits'(j);
  endfunction
  function automatic logic [LenBits-1:0] mirror_d(input logic signed [LenBits+1:0] j0,
                                                  input logic [LenBits-1:0] mm);
    logic signed [LenBits+1:0] j, top;
    j = j0;
    top = (LenBits+2)'(mm);
    for (int r = 0; r < 2; r++) begin
      if (j < 0) j = -1 - j;
      if (j >= top) j = 2 * top - 1 - j;
    end
    return LenBits'(j);
  endfunction

  localparam int unsigned AccWidth = DataWidth + 6;
  logic signed [AccWidth-1:0] lim_hi, lim_lo;
  assign lim_hi = (AccWidth'(1) <<< (bit_depth_i + 5'd7)) - 1;
  assign lim_lo = -(AccWidth'(1) <<< (bit_depth_i + 5'd7));

  function automatic logic signed [DataWidth-1:0] fit(input logic signed [AccWidth-1:0] v,
                                                      input logic signed [AccWidth-1:0] lo,
                                                      input logic signed [AccWidth-1:0] hi);
    if (v < lo) return DataWidth'(lo);
    if (v > hi) return DataWidth'(hi);
    return DataWidth'(v);
  endfunction

  // The current lifting step's taps and result.
  logic signed [LenBits+1:0] ii;
  assign ii = (LenBits+2)'(i_q);
  logic signed [AccWidth-1:0] upd, prd;
  always_comb begin
    logic signed [AccWidth-1:0] dm2, dm1, d0, dp1, sm1, s0, sp1, sp2;
    dm2 = AccWidth'(d_q[DIdx'(mirror_d(ii - 2, m))]);
    dm1 = AccWidth'(d_q[DIdx'(mirror_d(ii - 1, m))]);
    d0  = AccWidth'(d_q[DIdx'(mirror_d(ii, m))]);
    dp1 = AccWidth'(d_q[DIdx'(mirror_d(ii + 1, m))]);
    sm1 = AccWidth'(s_q[SIdx'(mirror_s(ii - 1, m))]);
    s0  = AccWidth'(s_q[SIdx'(mirror_s(ii, m))]);
    sp1 = AccWidth'(s_q[SIdx'(mirror_s(ii + 1, m))]);
    sp2 = AccWidth'(s_q[SIdx'(mirror_s(ii + 2, m))]);
    unique case (filter_i)
      2'd2:    upd = (-dm2 + 9 * dm1 + 9 * d0 - dp1 + 16) >>> 5;
      default: upd = (dm1 + d0 + 2) >>> 2;
    endcase
    unique case (filter_i)
      2'd0:    prd = (s0 + sp1) >>> 1;
      default: prd = (-sm1 + 9 * s0 + 9 * sp1 - sp2 + 8) >>> 4;
    endcase
  end

  assign in_ready_o  = state_q == LOAD;
  assign out_valid_o = state_q == EMIT;
  assign out_data_o  = pos_q[0] ? d_q[DIdx'(pos_q >> 1)] : s_q[SIdx'(pos_q >> 1)];

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q <= LOAD;
      pos_q   <= '0;
      i_q     <= '0;
    end else begin
      unique case (state_q)
        LOAD: if (in_valid_i) begin
          if (pos_q == len_i - 1'b1) begin
            pos_q   <= '0;
            i_q     <= '0;
            state_q <= UPDATE;
          end else begin
            pos_q <= pos_q + 1'b1;
          end
        end
        UPDATE: begin
          if (i_q == m) begin
            i_q     <= '0;
            state_q <= PREDICT;
          end else begin
            i_q <= i_q + 1'b1;
          end
        end
        PREDICT: begin
          if (i_q == m - 1'b1) state_q <= EMIT;
          else i_q <= i_q + 1'b1;
        end
        EMIT: if (out_ready_i) begin
          if (pos_q == len_i - 1'b1) begin
            pos_q   <= '0;
            state_q <= LOAD;
          end else begin
            pos_q <= pos_q + 1'b1;
          end
        end
        default: state_q <= LOAD;
      endcase
    end
  end

  // Line buffers: written on load and by the lifting sweeps.
  always_ff @(posedge clk_i) begin
    unique case (state_q)
      LOAD: if (in_valid_i) begin
        if (pos_q[0]) d_q[DIdx'(pos_q >> 1)] <= in_data_i;
        else s_q[SIdx'(pos_q >> 1)] <= in_data_i;
      end
      UPDATE:  s_q[SIdx'(i_q)] <= fit(AccWidth'(s_q[SIdx'(i_q)]) - upd, lim_lo, lim_hi);
      PREDICT: d_q[DIdx'(i_q)] <= fit(AccWidth'(d_q[DIdx'(i_q)]) + prd, lim_lo, lim_hi);
      default: ;
    endcase
  end

endmodule
