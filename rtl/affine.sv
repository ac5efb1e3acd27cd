// Kernel `affine`: the P-frame predictor, one channel-sample per clock (docs/bitstream.md §10).
//   y_k = sat((a_c0 * x0 + a_c1 * x1 + a_c2 * x2 + b_c) >>> frac)   per entry k (its patch's row)
//   out = global ? y_0 : (sum_k w_k * y_k + 128) >>> 8
// b_c is the per-patch constant of §10.2, -sum_j a_cj k_j + (k_c << F) + (d_c << (F - Ft)) + 2^(F-1),
// which the firmware folds once per frame from the decoded transform and centre (the same integer
// expression as gv::affine in model/affine.cpp).
//
// Stream: in_* carries one sample's three channels, the channel to produce and its four
// (patch, weight) entries; out_* one result. The pipe stalls while out_valid_o is held.
//
// Serial = 0: one channel-sample per clock, twelve products in parallel, the table in flip-flops.
// Serial = 1: the low-area form (patch_serial.sv): 4 clocks per weight entry used (4 for a
// global beat), three 16x16 multipliers, the table in one memory of 48-bit rows, which holds
// b_c exactly: |b_c| < 3 * 2^28 * 2^15 + 2^39 + 2^41 + 2^23 < 2^46 (|a| < 2^(F+4), |k| <= 2^15,
// |d| < 2^(B+1+Ft), §6.2), and so does the sum, < 2^46 + 3 * 2^43 < 2^47.
`include "gv_assert.svh"

module affine #(
  parameter int unsigned SampleWidth = 16,  // B
  parameter int unsigned PatchBits = 8,
  parameter int unsigned WeightBits = 9,
  parameter bit          Serial = 1'b0
) (
  input  logic                          clk_i,
  input  logic                          rst_ni,
  input  logic [4:0]                    frac_i,     // F, 8..24
  input  logic [4:0]                    bit_depth_i,  // B, 8..SampleWidth: outputs saturate to B bits
  input  logic                          global_i,
  // Coefficient write port: sel 0..2 = a_c0..a_c2 (32-bit), sel 3 = b_c (64-bit).
  input  logic                          coef_we_i,
  input  logic [PatchBits-1:0]          coef_patch_i,
  input  logic [1:0]                    coef_chan_i,
  input  logic [1:0]                    coef_sel_i,
  input  logic signed [63:0]            coef_data_i,
  input  logic                          in_valid_i,
  output logic                          in_ready_o,
  input  logic [1:0]                    in_chan_i,
  input  logic signed [SampleWidth-1:0] in_x0_i,
  input  logic signed [SampleWidth-1:0] in_x1_i,
  input  logic signed [SampleWidth-1:0] in_x2_i,
  input  logic [4*PatchBits-1:0]        in_patch_i,
  input  logic [4*WeightBits-1:0]       in_weight_i,
  output logic                          out_valid_o,
  input  logic                          out_ready_i,
  output logic signed [SampleWidth-1:0] out_data_o
);

  if (Serial) begin : g_serial
    logic       unused_x_re;
    logic [1:0] unused_x_term, unused_x_chan;
    patch_serial #(
      .SampleWidth(SampleWidth),
      .PatchBits  (PatchBits),
      .WeightBits (WeightBits),
      .Terms      (3),
      .CoefWidth  (48),
      .AccWidth   (48)
    ) u_serial (
      .clk_i,
      .rst_ni,
      .frac_i,
      .bit_depth_i,
      .terms_i     (2'd3),
      .global_i,
      .coef_we_i,
      .coef_patch_i,
      .coef_chan_i,
      .coef_sel_i,
      .coef_data_i (coef_data_i[47:0]),
      .in_valid_i,
      .in_ready_o,
      .in_chan_i,
      .in_x_i      ({in_x2_i, in_x1_i, in_x0_i}),
      .x_re_o      (unused_x_re),  // the operands come with the beat (XMem = 0)
      .x_term_o    (unused_x_term),
      .x_chan_o    (unused_x_chan),
      .x_i         ('0),
      .in_patch_i,
      .in_weight_i,
      .out_valid_o,
      .out_ready_i,
      .out_data_o
    );
    // b_c fits the 48-bit row (the bound above): the upper bits only extend its sign.
    `GV_ASSERT(BiasFits, !(coef_we_i && coef_sel_i == 2'd3) || coef_data_i[63:47] == '0 || coef_data_i[63:47] == '1)
  end else begin : g_fast
    localparam int unsigned NumPatches = 1 << PatchBits;
    localparam int unsigned ProdWidth = SampleWidth + 30;  // |a| < 2^28
    localparam int unsigned AccWidth = 64;

    logic signed [31:0] a_q [NumPatches][3][3];  // [patch][output channel][input channel]
    logic signed [63:0] b_q [NumPatches][3];

    always_ff @(posedge clk_i) begin
      if (coef_we_i && coef_chan_i != 2'd3) begin
        if (coef_sel_i == 2'd3) b_q[coef_patch_i][coef_chan_i] <= coef_data_i;
        else a_q[coef_patch_i][coef_chan_i][coef_sel_i] <= coef_data_i[31:0];
      end
    end

    logic advance;
    assign advance    = !out_valid_o || out_ready_i;
    assign in_ready_o = advance;

    // Stage 1: the three products of each entry.
    logic signed [ProdWidth-1:0] s1_p_q [4][3];
    logic signed [AccWidth-1:0]  s1_b_q [4];

    always_ff @(posedge clk_i) begin
      if (advance && in_valid_i) begin
        for (int k = 0; k < 4; k++) begin
          logic [PatchBits-1:0] p;
          p = global_i ? '0 : in_patch_i[k*PatchBits +: PatchBits];
          s1_p_q[k][0] <= ProdWidth'(a_q[p][in_chan_i][0]) * ProdWidth'(in_x0_i);
          s1_p_q[k][1] <= ProdWidth'(a_q[p][in_chan_i][1]) * ProdWidth'(in_x1_i);
          s1_p_q[k][2] <= ProdWidth'(a_q[p][in_chan_i][2]) * ProdWidth'(in_x2_i);
          s1_b_q[k] <= b_q[p][in_chan_i];
        end
      end
    end

    // Per entry the accumulator, then the mix of the patches (patch_mix.sv, which carries the
    // beat's weights alongside stage 1).
    logic [4*AccWidth-1:0]   acc;
    always_comb begin
      for (int k = 0; k < 4; k++) begin
        acc[k*AccWidth +: AccWidth] = AccWidth'(s1_p_q[k][0]) + AccWidth'(s1_p_q[k][1]) + AccWidth'(s1_p_q[k][2]) + s1_b_q[k];
      end
    end

    patch_mix #(
      .SampleWidth(SampleWidth),
      .WeightBits (WeightBits),
      .AccWidth   (AccWidth)
    ) u_mix (
      .clk_i,
      .rst_ni,
      .advance_i  (advance),
      .in_valid_i,
      .global_i,
      .in_weight_i,
      .acc_i      (acc),
      .frac_i,
      .bit_depth_i,
      .valid_o  (out_valid_o),
      .data_o   (out_data_o)
    );
  end

  // Port protocol (gv_assert.svh): a result is held, unchanged, until it is taken; the caller
  // holds its input likewise.
  `GV_HANDSHAKE(Out, out_valid_o, out_ready_i, out_data_o)
  `GV_HANDSHAKE(In, in_valid_i, in_ready_o, {in_chan_i, in_x0_i, in_x1_i, in_x2_i, in_patch_i, in_weight_i})

endmodule
