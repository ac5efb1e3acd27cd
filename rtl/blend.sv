// Kernel `blend`: the B-frame predictor, one channel-sample per clock (docs/bitstream.md §11).
//   y_k   = sat((alpha * p0 + beta * p1 + b) >>> frac)  per entry k
//   out   = global ? y_0 : (sum_k w_k * y_k + 128) >>> 8
// with b the constant folded by the firmware, (gamma << (Fb - Fg)) + 2^(Fb-1) (gv::blend_bias),
// as affine takes its b_c. Mirrors gv::blend_rows in model/blend.cpp: same formula, same widths,
// same saturation.
//
// Stream: in_* carries one channel-sample with its four (patch, weight) entries; out_* one
// result. The whole pipe stalls while out_valid_o is held without out_ready_i.
//
// Serial = 0: one channel-sample per clock, eight products in parallel, the table in flip-flops.
// Serial = 1: the low-area form (patch_serial.sv): 3 clocks per weight entry used (3 for a
// global beat), three 16x16 multipliers, the table in one memory of AccWidth-bit rows.
`include "gv_assert.svh"

module blend #(
  parameter int unsigned SampleWidth = 16,  // B
  parameter int unsigned PatchBits = 8,     // up to 2^PatchBits patches
  parameter int unsigned WeightBits = 9,    // Q0.8 weights, 0..256
  parameter bit          Serial = 1'b0
) (
  input  logic                          clk_i,
  input  logic                          rst_ni,
  // Configuration, stable while samples stream.
  input  logic [4:0]                    frac_i,     // Fb, 6..16
  input  logic [4:0]                    bit_depth_i,  // B, 8..SampleWidth: outputs saturate to B bits
  input  logic                          global_i,   // one blend for the whole frame
  // Coefficient write port: coefficient sel (0 alpha, 1 beta, 2 the constant b) of channel chan,
  // patch, sign-extended to 64 bits (the table's words, docs/registers.md).
  input  logic                          coef_we_i,
  input  logic [PatchBits-1:0]          coef_patch_i,
  input  logic [1:0]                    coef_chan_i,
  input  logic [1:0]                    coef_sel_i,
  input  logic signed [63:0]            coef_data_i,
  // Input stream.
  input  logic                          in_valid_i,
  output logic                          in_ready_o,
  input  logic [1:0]                    in_chan_i,
  input  logic signed [SampleWidth-1:0] in_p0_i,
  input  logic signed [SampleWidth-1:0] in_p1_i,
  input  logic [4*PatchBits-1:0]        in_patch_i,
  input  logic [4*WeightBits-1:0]       in_weight_i,
  // Output stream.
  output logic                          out_valid_o,
  input  logic                          out_ready_i,
  output logic signed [SampleWidth-1:0] out_data_o
);

  localparam int unsigned AccWidth = SampleWidth + 24;   // the sum of two products and b

  // b fits AccWidth bits (the syntax bounds gamma, §6.2): the word's upper bits only extend its sign.
  `GV_ASSERT(BiasFits, !(coef_we_i && coef_sel_i == 2'd2) ||
                       coef_data_i[63:AccWidth-1] == '0 || coef_data_i[63:AccWidth-1] == '1)

  if (Serial) begin : g_serial
    logic       unused_x_re;
    logic [1:0] unused_x_term, unused_x_chan;
    patch_serial #(
      .SampleWidth(SampleWidth),
      .PatchBits  (PatchBits),
      .WeightBits (WeightBits),
      .Terms      (2),
      .CoefWidth  (AccWidth),
      .AccWidth   (AccWidth)
    ) u_serial (
      .clk_i,
      .rst_ni,
      .frac_i,
      .bit_depth_i,
      .terms_i     (2'd2),
      .global_i,
      .coef_we_i,
      .coef_patch_i,
      .coef_chan_i,
      .coef_sel_i,
      .coef_data_i (coef_data_i[AccWidth-1:0]),
      .in_valid_i,
      .in_ready_o,
      .in_chan_i,
      .in_x_i      ({in_p1_i, in_p0_i}),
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
  end else begin : g_fast
    localparam int unsigned NumPatches = 1 << PatchBits;
    localparam int unsigned ProdWidth = SampleWidth + 20;  // |alpha|, |beta| < 2^18: 19 bits + sign

    // Coefficients: alpha, beta, b per channel and patch.
    logic signed [31:0]         alpha_q [NumPatches][3];
    logic signed [31:0]         beta_q  [NumPatches][3];
    logic signed [AccWidth-1:0] bias_q  [NumPatches][3];

    always_ff @(posedge clk_i) begin
      if (coef_we_i && coef_chan_i != 2'd3) begin
        unique case (coef_sel_i)
          2'd0:    alpha_q[coef_patch_i][coef_chan_i] <= coef_data_i[31:0];
          2'd1:    beta_q[coef_patch_i][coef_chan_i]  <= coef_data_i[31:0];
          2'd2:    bias_q[coef_patch_i][coef_chan_i]  <= coef_data_i[AccWidth-1:0];
          default: ;
        endcase
      end
    end

    // One global stall: every stage advances when the output register can take a result.
    logic advance;
    assign advance    = !out_valid_o || out_ready_i;
    assign in_ready_o = advance;

    // Stage 1: products alpha * p0 and beta * p1 for the four entries.
    logic signed [ProdWidth-1:0]   s1_a_q [4];
    logic signed [ProdWidth-1:0]   s1_b_q [4];
    logic signed [AccWidth-1:0]    s1_g_q [4];

    always_ff @(posedge clk_i) begin
      if (advance && in_valid_i) begin
        for (int k = 0; k < 4; k++) begin
          logic [PatchBits-1:0] p;
          p = global_i ? '0 : in_patch_i[k*PatchBits +: PatchBits];
          s1_a_q[k] <= ProdWidth'(alpha_q[p][in_chan_i]) * ProdWidth'(in_p0_i);
          s1_b_q[k] <= ProdWidth'(beta_q[p][in_chan_i]) * ProdWidth'(in_p1_i);
          s1_g_q[k] <= bias_q[p][in_chan_i];
        end
      end
    end

    // Per entry the accumulator, then the mix of the patches (patch_mix.sv, which carries the
    // beat's weights alongside stage 1).
    logic [4*AccWidth-1:0]   acc;
    always_comb begin
      for (int k = 0; k < 4; k++) begin
        acc[k*AccWidth +: AccWidth] = AccWidth'(s1_a_q[k]) + AccWidth'(s1_b_q[k]) + s1_g_q[k];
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
  `GV_HANDSHAKE(In, in_valid_i, in_ready_o, {in_chan_i, in_p0_i, in_p1_i, in_patch_i, in_weight_i})

endmodule
