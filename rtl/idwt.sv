// Kernel `idwt`: the line engine of the inverse wavelet transform (docs/bitstream.md §5). It
// synthesises odd-length lines x[0..g-1] (g = 2m + 1) by integer lifting:
//   s[i] -= U(d, i) for i = 0..m, then d[i] += P(s, i) for i = 0..m-1,
// with the whole-sample symmetric extension of §5.2 and the datapath clamp of §5.3. A 2-D level
// is every column of the level grid through this engine, then every row (§5.4); the decoder core
// (or, today, the co-simulation harness) gathers the lines. Mirrors model/idwt.cpp.
//
// Three line slots rotate through load, lift and emit, so consecutive lines overlap and the
// engine streams one sample per clock once it is full. Each slot keeps its own line length, so
// lines of different levels may be in flight together.
module idwt #(
  parameter int unsigned DataWidth = 24,  // B + 8: the datapath of §5.3
  parameter int unsigned MaxHalf = 128,   // m <= MaxHalf: lines up to 2 * MaxHalf + 1 samples
  parameter int unsigned LenBits = 13
) (
  input  logic                        clk_i,
  input  logic                        rst_ni,
  input  logic [1:0]                  filter_i,     // 0 LeGall 5/3, 1 DD 9/7, 2 DD 13/7
  input  logic [4:0]                  bit_depth_i,  // B: the clamp is [-2^(B+7), 2^(B+7) - 1]
  input  logic [LenBits-1:0]          len_i,        // g of the line being loaded, odd, >= 3
  input  logic                        in_valid_i,
  output logic                        in_ready_o,
  input  logic signed [DataWidth-1:0] in_data_i,
  output logic                        out_valid_o,
  input  logic                        out_ready_i,
  output logic signed [DataWidth-1:0] out_data_o
);

  localparam int unsigned SIdx = $clog2(MaxHalf + 1);  // index bits of s[0..MaxHalf]
  localparam int unsigned DIdx = $clog2(MaxHalf);      // index bits of d[0..MaxHalf-1]
  localparam int unsigned AccWidth = DataWidth + 6;

  typedef enum logic [1:0] {FREE, LOADED, LIFTED} slot_e;

  logic signed [DataWidth-1:0] s_q [3][MaxHalf + 1];
  logic signed [DataWidth-1:0] d_q [3][MaxHalf];
  logic [LenBits-1:0]          len_q [3];
  slot_e                       slot_q [3];

  // Phase pointers (slot indices) and positions.
  logic [1:0]         lp_q, cp_q, ep_q;
  logic [LenBits-1:0] lpos_q, epos_q, i_q;
  logic               lifting_predict_q;  // lift phase: 0 update sweep, 1 predict sweep

  function automatic logic [1:0] next(input logic [1:0] p);
    next = p == 2'd2 ? 2'd0 : p + 2'd1;
  endfunction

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
    mirror_s = LenBits'(j);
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
    mirror_d = LenBits'(j);
  endfunction

  logic signed [AccWidth-1:0] lim_hi, lim_lo;
  assign lim_hi = (AccWidth'(1) <<< (bit_depth_i + 5'd7)) - 1;
  assign lim_lo = -(AccWidth'(1) <<< (bit_depth_i + 5'd7));

  function automatic logic signed [DataWidth-1:0] fit(input logic signed [AccWidth-1:0] v,
                                                      input logic signed [AccWidth-1:0] lo,
                                                      input logic signed [AccWidth-1:0] hi);
    if (v < lo) fit = DataWidth'(lo);
    else if (v > hi) fit = DataWidth'(hi);
    else fit = DataWidth'(v);
  endfunction

  // Lift phase: the taps of step i of the slot being lifted.
  logic [LenBits-1:0] cm;
  assign cm = (len_q[cp_q] - 1'b1) >> 1;
  logic signed [LenBits+1:0] ii;
  assign ii = (LenBits+2)'(i_q);
  logic signed [AccWidth-1:0] upd, prd;
  always_comb begin
    logic signed [AccWidth-1:0] dm2, dm1, d0, dp1, sm1, s0, sp1, sp2;
    dm2 = AccWidth'(d_q[cp_q][DIdx'(mirror_d(ii - 2, cm))]);
    dm1 = AccWidth'(d_q[cp_q][DIdx'(mirror_d(ii - 1, cm))]);
    d0  = AccWidth'(d_q[cp_q][DIdx'(mirror_d(ii, cm))]);
    dp1 = AccWidth'(d_q[cp_q][DIdx'(mirror_d(ii + 1, cm))]);
    sm1 = AccWidth'(s_q[cp_q][SIdx'(mirror_s(ii - 1, cm))]);
    s0  = AccWidth'(s_q[cp_q][SIdx'(mirror_s(ii, cm))]);
    sp1 = AccWidth'(s_q[cp_q][SIdx'(mirror_s(ii + 1, cm))]);
    sp2 = AccWidth'(s_q[cp_q][SIdx'(mirror_s(ii + 2, cm))]);
    unique case (filter_i)
      2'd2:    upd = (-dm2 + 9 * dm1 + 9 * d0 - dp1 + 16) >>> 5;
      default: upd = (dm1 + d0 + 2) >>> 2;
    endcase
    unique case (filter_i)
      2'd0:    prd = (s0 + sp1) >>> 1;
      default: prd = (-sm1 + 9 * s0 + 9 * sp1 - sp2 + 8) >>> 4;
    endcase
  end

  logic load_go, lift_go, emit_go;
  assign in_ready_o  = slot_q[lp_q] == FREE;
  assign load_go     = in_valid_i && in_ready_o;
  assign lift_go     = slot_q[cp_q] == LOADED;
  assign out_valid_o = slot_q[ep_q] == LIFTED;
  assign emit_go     = out_valid_o && out_ready_i;
  assign out_data_o  = epos_q[0] ? d_q[ep_q][DIdx'(epos_q >> 1)] : s_q[ep_q][SIdx'(epos_q >> 1)];

  logic load_done, lift_done, emit_done;
  assign load_done = load_go && lpos_q == len_i - 1'b1;
  assign lift_done = lift_go && lifting_predict_q && i_q == cm - 1'b1;
  assign emit_done = emit_go && epos_q == len_q[ep_q] - 1'b1;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      for (int k = 0; k < 3; k++) slot_q[k] <= FREE;
      lp_q <= '0;
      cp_q <= '0;
      ep_q <= '0;
      lpos_q <= '0;
      epos_q <= '0;
      i_q <= '0;
      lifting_predict_q <= 1'b0;
    end else begin
      // Load.
      if (load_go) begin
        if (lpos_q == '0) len_q[lp_q] <= len_i;
        if (load_done) begin
          slot_q[lp_q] <= LOADED;
          lp_q <= next(lp_q);
          lpos_q <= '0;
        end else begin
          lpos_q <= lpos_q + 1'b1;
        end
      end
      // Lift: the update sweep i = 0..m, then the predict sweep i = 0..m-1.
      if (lift_go) begin
        if (!lifting_predict_q) begin
          if (i_q == cm) begin
            i_q <= '0;
            lifting_predict_q <= 1'b1;
          end else begin
            i_q <= i_q + 1'b1;
          end
        end else if (lift_done) begin
          slot_q[cp_q] <= LIFTED;
          cp_q <= next(cp_q);
          i_q <= '0;
          lifting_predict_q <= 1'b0;
        end else begin
          i_q <= i_q + 1'b1;
        end
      end
      // Emit.
      if (emit_go) begin
        if (emit_done) begin
          slot_q[ep_q] <= FREE;
          ep_q <= next(ep_q);
          epos_q <= '0;
        end else begin
          epos_q <= epos_q + 1'b1;
        end
      end
    end
  end

  // Line buffers: the loading slot takes samples, the lifting slot its sweep results.
  always_ff @(posedge clk_i) begin
    if (load_go) begin
      if (lpos_q[0]) d_q[lp_q][DIdx'(lpos_q >> 1)] <= in_data_i;
      else s_q[lp_q][SIdx'(lpos_q >> 1)] <= in_data_i;
    end
    if (lift_go) begin
      if (!lifting_predict_q) s_q[cp_q][SIdx'(i_q)] <= fit(AccWidth'(s_q[cp_q][SIdx'(i_q)]) - upd, lim_lo, lim_hi);
      else d_q[cp_q][DIdx'(i_q)] <= fit(AccWidth'(d_q[cp_q][DIdx'(i_q)]) + prd, lim_lo, lim_hi);
    end
  end

endmodule
